# Glance: `make run` (set-up, build, the main job) and `make test` (set-up, lint, all tests).

CARGO ?= cargo
RELEASE_BIN := target/release
DEBUG_BIN := target/debug

.PHONY: run test bench setup build lint help

help:
	@echo "make run    set up, build (release) and explore the softball by touch (glance run)"
	@echo "make test   set up, check formatting and clippy, build and run every test"
	@echo "make bench  criterion micro-benchmarks, the cross-process latency and reflex benchmarks, the pipeline's throughput, the recorder's cost"
	@echo "make setup  install what the build needs when it is missing (libclang, fontconfig, freetype)"

# iceoryx2 (bindgen) and qhull need libclang; the plots (plotters) need fontconfig and
# freetype, found with pkg-config, and one font for their labels. Install what is missing with apt-get, or say exactly what to
# install.
setup:
	@command -v $(CARGO) >/dev/null || { echo "error: cargo not found; install the Rust toolchain (https://rustup.rs)"; exit 1; }
	@missing=""; \
	ldconfig -p 2>/dev/null | grep -Eq 'libclang(-[0-9.]+)?\.so' || missing="$$missing libclang-dev"; \
	command -v pkg-config >/dev/null || missing="$$missing pkg-config"; \
	pkg-config --exists fontconfig 2>/dev/null || missing="$$missing libfontconfig1-dev"; \
	pkg-config --exists freetype2 2>/dev/null || missing="$$missing libfreetype-dev"; \
	fc-list 2>/dev/null | grep -q . || missing="$$missing fontconfig fonts-dejavu-core"; \
	if [ -z "$$missing" ]; then :; \
	elif command -v apt-get >/dev/null && [ "$$(id -u)" = 0 ]; then \
		echo "installing$$missing with apt-get"; \
		apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; \
	elif command -v apt-get >/dev/null && command -v sudo >/dev/null; then \
		echo "installing$$missing with sudo apt-get"; \
		sudo apt-get update -qq && sudo DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $$missing >/dev/null; \
	else \
		echo "error: missing$$missing. Install them (Debian/Ubuntu: apt-get install$$missing; Fedora: dnf install clang-devel fontconfig-devel freetype-devel pkgconf)"; exit 1; \
	fi

build: setup
	$(CARGO) build --release --workspace --bins

run: build
	$(RELEASE_BIN)/glance run

lint: setup
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets -- -D warnings

# The tests' instances are named t<pid>-... and rt<pid>-...: whatever they leave in shared
# memory or iceoryx2's folder after the suite is a leak, and fails it.
TEST_FILES := ls /dev/shm /tmp/iceoryx2 /tmp/iceoryx2/nodes /tmp/iceoryx2/services 2>/dev/null | grep -E '^glance_r?t[0-9]+-'

test: lint
	$(CARGO) build --workspace --bins
	@$(TEST_FILES) | sort > target/.ipc-files-before || true
	$(CARGO) test --workspace
	@$(TEST_FILES) | sort > target/.ipc-files-after || true; \
	left=$$(comm -13 target/.ipc-files-before target/.ipc-files-after | wc -l); \
	if [ "$$left" -gt 0 ]; then \
		echo "error: the tests left $$left file(s) in /dev/shm or /tmp/iceoryx2:"; \
		comm -13 target/.ipc-files-before target/.ipc-files-after | head -20; exit 1; \
	fi; echo "shared memory: the tests left nothing behind"

# The pipeline's throughput: the built-in exploration (softball, seed 1) prints attempts per
# second and the budget of one attempt under its latency table.
bench: build
	$(CARGO) bench -p glance-benches
	$(RELEASE_BIN)/glance bench
	$(RELEASE_BIN)/glance run configs/reflex.toml
	rm -rf target/bench-exploration
	$(RELEASE_BIN)/glance run --out target/bench-exploration
	rm -rf target/bench-recording
	$(RELEASE_BIN)/glance run --record --attempts 15 --out target/bench-recording
	$(RELEASE_BIN)/glance-record-bench target/bench-recording/recording.mcap
