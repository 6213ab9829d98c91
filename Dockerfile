# The Glance image for running experiments on a cluster (deploy/kubernetes, deploy/slurm):
#   docker build -t glance:latest .
#   docker run --rm --shm-size=1g -v "$PWD/experiments:/experiments" glance:latest \
#       glance experiment /opt/glance/configs/paper.toml --shard 1/8 --out /experiments/paper/shard-1
# iceoryx2 keeps its payloads in /dev/shm: give the container room there (--shm-size, or a
# memory-backed emptyDir on Kubernetes).

FROM rust:1.89-bookworm AS build
# bindgen (iceoryx2) and the qhull build need libclang; the plots need fontconfig and freetype.
RUN apt-get update -qq \
    && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
       libclang-dev clang pkg-config libfontconfig1-dev libfreetype-dev \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY . .
RUN cargo build --release --locked --workspace --bins \
    && mkdir /out \
    && cp target/release/glance target/release/glance-sim target/release/glance-tactile \
          target/release/glance-gpis target/release/glance-planner /out/

FROM debian:bookworm-slim
RUN apt-get update -qq \
    && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
       libfontconfig1 libfreetype6 fonts-dejavu-core \
    && rm -rf /var/lib/apt/lists/*
COPY --from=build /out/ /usr/local/bin/
# The configs carry the objects' meshes; paths in them resolve against their own folder.
COPY configs /opt/glance/configs
WORKDIR /experiments
CMD ["glance", "experiment", "/opt/glance/configs/paper.toml", "--out", "/experiments/paper"]
