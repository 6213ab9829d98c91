//! The `glance` supervisor over real processes: restart after SIGKILL, clean stop on SIGINT
//! with no orphan, failure of a required process, completion of jobs, stale shared memory
//! cleaned at the next start, and config errors.

use std::path::PathBuf;
use std::process::{Child, Command, Output, Stdio};
use std::time::Duration;

use glance_runtime::cleanup::count_nodes;
use glance_runtime::{Instance, ProcessContext, env};
use glance_tests::{binary, unique_instance, wait_for};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use serde_json::Value;
use shared_types::{ContactSet, Stage, topics};

const TIMEOUT: Duration = Duration::from_secs(15);

/// A pipeline config in a temporary folder, with a run folder beside it.
struct Setup {
    dir: tempfile::TempDir,
    instance: glance_tests::TestInstance,
}

impl Setup {
    fn new(tag: &str, processes: &str) -> Setup {
        let dir = tempfile::tempdir().unwrap();
        let text = format!("[pipeline]\nname = \"{tag}\"\nstop_timeout_ms = 1000\n{processes}");
        std::fs::write(dir.path().join("pipeline.toml"), text).unwrap();
        Setup {
            dir,
            instance: unique_instance(tag),
        }
    }

    fn config(&self) -> PathBuf {
        self.dir.path().join("pipeline.toml")
    }

    fn run_dir(&self) -> PathBuf {
        self.dir.path().join("run")
    }

    fn glance(&self) -> Command {
        self.glance_into(&self.run_dir())
    }

    /// `glance run` of the config into `out`.
    fn glance_into(&self, out: &std::path::Path) -> Command {
        let mut cmd = Command::new(binary("glance"));
        cmd.arg("run")
            .arg(self.config())
            .arg("--out")
            .arg(out)
            .arg("--instance")
            .arg(&self.instance)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        cmd
    }

    fn spawn(&self) -> Child {
        self.glance().spawn().unwrap()
    }

    /// The supervisor's view of process `name`, from processes.json.
    fn status(&self, name: &str) -> Option<Value> {
        let text = std::fs::read_to_string(self.run_dir().join("processes.json")).ok()?;
        let all: Value = serde_json::from_str(&text).ok()?;
        all.as_array()?.iter().find(|p| p["name"] == name).cloned()
    }

    /// Waits until `name` is running (ready) and returns its pid.
    fn running_pid(&self, name: &str, other_than: Option<u64>) -> u64 {
        wait_for(TIMEOUT, || {
            let s = self.status(name)?;
            let pid = s["pid"].as_u64()?;
            (s["state"] == "running" && Some(pid) != other_than).then_some(pid)
        })
        .unwrap_or_else(|| {
            panic!(
                "{name} did not become running; status: {:?}",
                self.status(name)
            )
        })
    }
}

fn fixture(name: &str, args: &str, extra: &str) -> String {
    format!(
        "[[process]]\nname = \"{name}\"\nexec = \"{}\"\nargs = [{args}]\n{extra}\n",
        binary("glance-fixture").display()
    )
}

/// An echo service and a job after it that exits 0 after `ms` milliseconds.
fn echo_then_job(ms: u32) -> String {
    [
        fixture("echo", "\"echo\"", ""),
        fixture(
            "job",
            &format!("\"exit\", \"--after-ms\", \"{ms}\""),
            "role = \"job\"\nafter = [\"echo\"]",
        ),
    ]
    .concat()
}

/// An echo process of `instance`, ready, then SIGKILLed: nothing releases its resources.
fn kill_an_echo(instance: &str, dir: &std::path::Path) {
    let ready = dir.join("ready");
    let mut echo = Command::new(binary("glance-fixture"))
        .arg("echo")
        .env(env::INSTANCE, instance)
        .env(env::READY_FILE, &ready)
        .spawn()
        .unwrap();
    wait_for(TIMEOUT, || ready.exists().then_some(())).expect("fixture not ready");
    echo.kill().unwrap();
    echo.wait().unwrap();
}

fn alive(pid: u64) -> bool {
    // A reaped child is gone; a zombie would still answer kill(0), so look at /proc too.
    let proc = PathBuf::from(format!("/proc/{pid}/stat"));
    match std::fs::read_to_string(proc) {
        Ok(stat) => !stat.contains(") Z "),
        Err(_) => false,
    }
}

fn finish(child: Child) -> Output {
    let mut child = child;
    let done = wait_for(TIMEOUT, || child.try_wait().unwrap());
    if done.is_none() {
        let _ = child.kill();
        panic!("glance did not exit in time");
    }
    child.wait_with_output().unwrap()
}

fn interrupt(child: &Child) {
    kill(Pid::from_raw(child.id() as i32), Signal::SIGINT).unwrap();
}

/// Sends a tactile frame with one pressed taxel and waits for its contact set.
fn round_trip(ctx: &ProcessContext, seq: u64) -> bool {
    let frames = ctx.publisher(&topics::TACTILE_FRAME).unwrap();
    let contacts = ctx.subscriber(&topics::TACTILE_CONTACTS).unwrap();
    let mut got: Vec<ContactSet> = Vec::new();
    wait_for(TIMEOUT, || {
        frames
            .publish(|f| {
                f.header.seq = seq;
                f.set_standard_pads();
                for pad in &mut f.pads {
                    pad.taxels[0] = 100;
                }
            })
            .unwrap();
        std::thread::sleep(Duration::from_millis(20));
        contacts.drain(|m| got.push(*m.payload)).unwrap();
        got.iter().any(|c| c.header.seq == seq).then_some(())
    })
    .is_some()
}

#[test]
fn a_killed_child_is_restarted_and_the_pipeline_goes_on() {
    let setup = Setup::new(
        "restart",
        &fixture(
            "echo",
            "\"echo\"",
            "[process.restart]\npolicy = \"on-failure\"\nmax_restarts = 3\nbackoff_ms = 50",
        ),
    );
    let glance = setup.spawn();
    let first = setup.running_pid("echo", None);
    let ctx = ProcessContext::new(
        "test",
        Stage::Probe,
        Instance::new(&setup.instance).unwrap(),
    )
    .unwrap();
    assert!(round_trip(&ctx, 1), "no round trip before the kill");

    kill(Pid::from_raw(first as i32), Signal::SIGKILL).unwrap();
    let second = setup.running_pid("echo", Some(first));
    assert_ne!(first, second);
    assert_eq!(setup.status("echo").unwrap()["restarts"], 1);
    assert!(round_trip(&ctx, 2), "no round trip after the restart");

    interrupt(&glance);
    let out = finish(glance);
    assert_eq!(
        out.status.code(),
        Some(130),
        "SIGINT ends the run with 128 + 2"
    );
    assert!(
        !alive(second),
        "the restarted child outlived the supervisor"
    );
}

#[test]
fn sigint_stops_every_child_and_leaves_no_orphan() {
    let processes = [
        fixture("echo", "\"echo\"", ""),
        fixture("stubborn", "\"stubborn\"", "after = [\"echo\"]"),
        fixture(
            "sleeper",
            "\"exit\", \"--after-ms\", \"600000\"",
            "after = [\"echo\"]",
        ),
    ]
    .concat();
    let setup = Setup::new("sigint", &processes);
    let glance = setup.spawn();
    let pids: Vec<u64> = ["echo", "stubborn", "sleeper"]
        .iter()
        .map(|n| setup.running_pid(n, None))
        .collect();
    interrupt(&glance);
    let out = finish(glance);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{stderr}");
    for pid in &pids {
        assert!(!alive(*pid), "pid {pid} survived the stop\n{stderr}");
    }
    assert!(
        stderr.contains("sending SIGKILL"),
        "the stubborn child needed SIGKILL:\n{stderr}"
    );
    let (alive_nodes, _) = count_nodes(&Instance::new(&setup.instance).unwrap()).unwrap();
    assert_eq!(alive_nodes, 0);
}

#[test]
fn a_required_process_that_keeps_failing_fails_the_run() {
    let setup = Setup::new(
        "failing",
        &fixture(
            "bad",
            "\"exit\", \"--code\", \"3\"",
            "[process.restart]\nmax_restarts = 2\nbackoff_ms = 10",
        ),
    );
    let out = finish(setup.spawn());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("required process 'bad' failed"), "{stderr}");
    let status = setup.status("bad").unwrap();
    assert_eq!(status["starts"], 3, "one start and two restarts");
    assert_eq!(status["state"], "failed");
}

#[test]
fn the_run_completes_when_its_jobs_finish() {
    let processes = echo_then_job(100);
    let setup = Setup::new("jobs", &processes);
    let out = finish(setup.spawn());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for file in [
        "latency.csv",
        "latency.json",
        "run.json",
        "processes.json",
        "logs/echo.log",
    ] {
        assert!(
            setup.run_dir().join(file).exists(),
            "{file} missing from the run folder"
        );
    }
    assert_eq!(setup.status("job").unwrap()["state"], "finished");
}

/// Shared-memory segments of the instance's services (data, dynamic state, events). The one
/// `*.global_mgmt` segment is iceoryx2's registry of the instance, kept while it is in use
/// and not tied to any node, so it is not counted.
fn shm_files(prefix: &str) -> usize {
    std::fs::read_dir("/dev/shm")
        .map(|d| {
            d.filter_map(Result::ok)
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|name| name.starts_with(prefix) && !name.ends_with(".global_mgmt"))
                .count()
        })
        .unwrap_or(0)
}

#[test]
fn stale_shared_memory_is_cleaned_at_the_next_start() {
    let setup = Setup::new("stale", &fixture("job", "\"exit\"", "role = \"job\""));
    let instance = Instance::new(&setup.instance).unwrap();
    let prefix = format!("glance_{}_", setup.instance);
    kill_an_echo(&setup.instance, setup.dir.path());
    let (_, dead) = count_nodes(&instance).unwrap();
    assert_eq!(dead, 1, "the killed process left a dead node behind");
    assert!(
        shm_files(&prefix) > 0,
        "the killed process left shared memory behind"
    );

    let out = finish(setup.spawn());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        count_nodes(&instance).unwrap(),
        (0, 0),
        "dead nodes remain after the next start"
    );
    assert_eq!(
        shm_files(&prefix),
        0,
        "shared memory of the dead process remains"
    );
}

fn glance_output(args: &[&str]) -> Output {
    Command::new(binary("glance")).args(args).output().unwrap()
}

#[test]
fn bad_configs_are_refused_with_file_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.toml");
    std::fs::write(
        &path,
        "[pipeline]\nname = \"x\"\n[[process]]\nname = \"a\"\nexec = \"/bin/true\"\nretsart = 1\n",
    )
    .unwrap();
    let out = glance_output(&["check", path.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("bad.toml") && stderr.contains("retsart"),
        "{stderr}"
    );

    let out = glance_output(&["run", "/nonexistent/pipeline.toml"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("/nonexistent/pipeline.toml"), "{stderr}");
}

#[test]
fn help_explains_every_subcommand() {
    let out = glance_output(&["--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    for word in [
        "run",
        "experiment",
        "report",
        "bench",
        "check",
        "clean",
        "iceoryx2",
    ] {
        assert!(
            text.contains(word),
            "--help does not mention {word}:\n{text}"
        );
    }
    let out = glance_output(&["run", "--help"]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("--instance"));
    let out = glance_output(&["experiment", "--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    for flag in [
        "--objects",
        "--trials",
        "--attempts",
        "--lanes",
        "--cap",
        "--out",
        "--shard",
        "merge",
    ] {
        assert!(
            text.contains(flag),
            "experiment --help lacks {flag}:\n{text}"
        );
    }
}

#[test]
fn of_two_supervisors_started_together_on_one_instance_exactly_one_runs() {
    for round in 0..4 {
        let setup = Setup::new("twins", &fixture("echo", "\"echo\"", ""));
        // The second uses its own run folder, so the two never share files: only the instance.
        let mut second = setup.glance_into(&setup.dir.path().join("run-2"));
        let (a, b) = (setup.spawn(), second.spawn().unwrap());
        // The refused one exits at once; the other runs until interrupted.
        let mut children = [Some(a), Some(b)];
        let refused = wait_for(TIMEOUT, || {
            children
                .iter_mut()
                .position(|c| c.as_mut().unwrap().try_wait().unwrap().is_some())
        })
        .unwrap_or_else(|| panic!("round {round}: both supervisors run"));
        let out = finish(children[refused].take().unwrap());
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "round {round}: {stderr}");
        assert!(
            stderr.contains("is in use by pid") && stderr.contains("pipeline.toml"),
            "round {round}: the refusal names the holder: {stderr}"
        );
        let running = children.into_iter().flatten().next().unwrap();
        std::thread::sleep(Duration::from_millis(300));
        let mut running = running;
        assert!(
            running.try_wait().unwrap().is_none(),
            "round {round}: the other one runs"
        );
        interrupt(&running);
        assert_eq!(finish(running).status.code(), Some(130));
    }
}

#[test]
fn old_restarts_leave_the_restart_window() {
    // Fails 150 ms after each start; one restart allowed within 100 ms: never exhausted.
    let setup = Setup::new(
        "window",
        &fixture(
            "flaky",
            "\"exit\", \"--code\", \"3\", \"--after-ms\", \"150\"",
            "[process.restart]\nmax_restarts = 1\nwindow_ms = 100\nbackoff_ms = 10",
        ),
    );
    let glance = setup.spawn();
    wait_for(TIMEOUT, || {
        let starts = setup.status("flaky")?["starts"].as_u64()?;
        (starts >= 4).then_some(())
    })
    .expect("the process is restarted past max_restarts, one window at a time");
    interrupt(&glance);
    assert_eq!(finish(glance).status.code(), Some(130));
}

#[test]
fn an_instance_keeps_its_files_owner_only_and_leaves_none_when_it_ends() {
    use std::os::unix::fs::PermissionsExt;
    let processes = echo_then_job(300);
    let setup = Setup::new("files", &processes);
    let instance = Instance::new(&setup.instance).unwrap();
    let glance = setup.spawn();
    setup.running_pid("echo", None);
    let files = glance_runtime::files_of(&instance);
    assert!(!files.is_empty(), "the running instance has files");
    for f in &files {
        let mode = std::fs::metadata(f).unwrap().permissions().mode();
        assert_eq!(
            mode & 0o077,
            0,
            "{} is open to others: {mode:o}",
            f.display()
        );
    }
    let out = finish(glance);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let left = glance_runtime::files_of(&instance);
    assert!(left.is_empty(), "left behind: {left:?}");
}

#[test]
fn glance_clean_removes_every_file_a_killed_instance_left() {
    let instance = unique_instance("clean");
    let dir = tempfile::tempdir().unwrap();
    kill_an_echo(&instance, dir.path());
    let id = Instance::new(&instance).unwrap();
    assert!(
        !glance_runtime::files_of(&id).is_empty(),
        "the kill left files"
    );
    let out = glance_output(&["clean", "--instance", &instance]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    assert!(stdout.contains("removed 1 dead node(s)"), "{stdout}");
    let left = glance_runtime::files_of(&id);
    assert!(left.is_empty(), "left behind: {left:?}");
}
