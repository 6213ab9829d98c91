//! Helpers for the cross-process tests: finding the built binaries, unique instances, and
//! waiting for conditions with a deadline.

#![warn(missing_docs)]

use std::path::PathBuf;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use shared_types::{PointCloud, QoS, Topic};

/// Where the fixture republishes the clouds it receives, unchanged but for its stamps.
pub const CLOUD_ECHO: Topic<PointCloud> = Topic::new(
    "fixture/cloud-echo",
    QoS {
        max_publishers: 2,
        max_subscribers: 4,
        buffer: 2,
        max_buffer: 2,
        history: 0,
    },
);

/// A built binary of the workspace, next to the running test's profile directory.
pub fn binary(name: &str) -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/<test> -> target/<profile>/<name>
    let dir = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("profile directory");
    let path = dir.join(name);
    assert!(
        path.exists(),
        "{} is not built: run `cargo build --workspace --bins` first (`make test` does)",
        path.display()
    );
    path
}

/// An instance no other test (or test run) uses; when dropped (after everything of the test
/// that used it), it removes what the instance left in shared memory, so `make test` leaves
/// `/dev/shm` as it found it.
#[derive(Debug)]
pub struct TestInstance(String);

impl std::ops::Deref for TestInstance {
    type Target = str;
    fn deref(&self) -> &str {
        &self.0
    }
}

impl AsRef<std::ffi::OsStr> for TestInstance {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.as_ref()
    }
}

impl std::fmt::Display for TestInstance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl Drop for TestInstance {
    fn drop(&mut self) {
        if let Ok(instance) = glance_runtime::Instance::new(&self.0) {
            let _ = glance_runtime::remove_instance_files(&instance);
        }
    }
}

/// A fresh [`TestInstance`] named after `tag`.
pub fn unique_instance(tag: &str) -> TestInstance {
    static NEXT: AtomicU32 = AtomicU32::new(0);
    TestInstance(format!(
        "t{}-{}-{}",
        std::process::id(),
        tag,
        NEXT.fetch_add(1, Ordering::Relaxed)
    ))
}

/// Polls `check` every 10 ms until it returns Some or `timeout` passes.
pub fn wait_for<T>(timeout: Duration, mut check: impl FnMut() -> Option<T>) -> Option<T> {
    let end = Instant::now() + timeout;
    loop {
        if let Some(v) = check() {
            return Some(v);
        }
        if Instant::now() >= end {
            return None;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// A `glance run` of a pipeline written from `processes` (the `[[process]]` tables) into a
/// temporary folder; on drop it stops the group with SIGINT and, if the test is failing,
/// prints the logs of `logs`.
pub struct Pipeline {
    glance: std::process::Child,
    dir: tempfile::TempDir,
    instance: String,
    logs: Vec<String>,
}

/// `glance run DIR/pipeline.toml --out DIR/run`, its output appended to `DIR/glance.out` and
/// `DIR/glance.err`.
fn spawn_glance(dir: &std::path::Path, instance: &str) -> std::process::Child {
    let log = |name: &str| {
        std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(dir.join(name))
            .expect("log file")
    };
    std::process::Command::new(binary("glance"))
        .arg("run")
        .arg(dir.join("pipeline.toml"))
        .args(["--instance", instance, "--out"])
        .arg(dir.join("run"))
        .stdout(log("glance.out"))
        .stderr(log("glance.err"))
        .spawn()
        .expect("glance starts")
}

impl Pipeline {
    /// Writes `[pipeline] name` and `processes` as `DIR/pipeline.toml` and starts `glance run` on it; `logs` are the processes whose logs a failure shows.
    pub fn start(instance: &str, name: &str, processes: &str, logs: &[&str]) -> Pipeline {
        let dir = tempfile::tempdir().expect("temporary folder");
        let config = dir.path().join("pipeline.toml");
        std::fs::write(
            &config,
            format!("[pipeline]\nname = \"{name}\"\n{processes}"),
        )
        .expect("pipeline config written");
        let glance = spawn_glance(dir.path(), instance);
        Pipeline {
            glance,
            dir,
            instance: instance.to_owned(),
            logs: logs.iter().map(|s| s.to_string()).collect(),
        }
    }

    /// Starts `glance run` again into the same run folder, once the running one has exited.
    pub fn rerun(&mut self, timeout: Duration) {
        self.wait_exit(timeout);
        self.glance = spawn_glance(self.dir.path(), &self.instance);
    }

    /// Sends SIGINT to the supervisor (Ctrl-C).
    pub fn interrupt(&self) {
        let pid = nix::unistd::Pid::from_raw(self.glance.id() as i32);
        nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGINT).expect("glance is alive");
    }

    /// What the supervisors printed on standard error so far (every start of this pipeline).
    pub fn stderr(&self) -> String {
        std::fs::read_to_string(self.dir.path().join("glance.err")).unwrap_or_default()
    }

    /// The run folder (`--out`).
    pub fn run_dir(&self) -> PathBuf {
        self.dir.path().join("run")
    }

    /// Waits for `glance` to exit on its own; panics after `timeout`.
    pub fn wait_exit(&mut self, timeout: Duration) -> std::process::ExitStatus {
        wait_for(timeout, || {
            self.glance.try_wait().expect("glance can be waited for")
        })
        .expect("glance did not finish in time")
    }

    /// Attempt records in the run's `results.jsonl` so far.
    pub fn attempts_written(&self) -> usize {
        std::fs::read_to_string(self.run_dir().join("results.jsonl"))
            .map(|t| {
                t.lines()
                    .filter(|l| l.contains("\"kind\":\"attempt\""))
                    .count()
            })
            .unwrap_or(0)
    }

    /// The pid of process `name` while it runs (from `processes.json`).
    pub fn pid_of(&self, name: &str) -> Option<i32> {
        let text = std::fs::read_to_string(self.run_dir().join("processes.json")).ok()?;
        let all: serde_json::Value = serde_json::from_str(&text).ok()?;
        let p = all.as_array()?.iter().find(|p| p["name"] == name)?;
        (p["state"] == "running")
            .then(|| p["pid"].as_i64())?
            .map(|pid| pid as i32)
    }

    /// Waits until `count` attempts are in the results, then SIGKILLs process `name`.
    pub fn kill_after(&self, count: usize, name: &str, timeout: Duration) {
        wait_for(timeout, || (self.attempts_written() >= count).then_some(()))
            .unwrap_or_else(|| panic!("{count} attempts never came"));
        let pid = self.pid_of(name).expect("the process runs");
        nix::sys::signal::kill(
            nix::unistd::Pid::from_raw(pid),
            nix::sys::signal::Signal::SIGKILL,
        )
        .unwrap();
    }

    /// The supervisor's pid.
    pub fn glance_pid(&self) -> i32 {
        self.glance.id() as i32
    }

    /// How often process `name` was restarted (from `processes.json`).
    pub fn restarts_of(&self, name: &str) -> u64 {
        let text = std::fs::read_to_string(self.run_dir().join("processes.json")).unwrap();
        let all: serde_json::Value = serde_json::from_str(&text).unwrap();
        let p = all.as_array().unwrap().iter().find(|p| p["name"] == name);
        p.and_then(|p| p["restarts"].as_u64()).unwrap_or(0)
    }

    /// Waits until `count` processes run (their ready files are written, so their ports
    /// exist); panics after `timeout`.
    pub fn wait_running(&self, count: usize, timeout: Duration) {
        let path = self.run_dir().join("processes.json");
        wait_for(timeout, || {
            let text = std::fs::read_to_string(&path).ok()?;
            let all: serde_json::Value = serde_json::from_str(&text).ok()?;
            let list = all.as_array()?;
            (list.len() == count && list.iter().all(|p| p["state"] == "running")).then_some(())
        })
        .expect("the pipeline did not start");
    }
}

impl Drop for Pipeline {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("--- glance stderr ---\n{}", self.stderr());
            for name in &self.logs {
                let path = self.run_dir().join(format!("logs/{name}.log"));
                let log = std::fs::read_to_string(path).unwrap_or_default();
                eprintln!("--- {name} log ---\n{log}");
            }
        }
        let pid = nix::unistd::Pid::from_raw(self.glance.id() as i32);
        let _ = nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGINT);
        let _ = self.glance.wait();
    }
}

/// The config of the whole exploration over the built binaries (tactile, sim, gpis, planner)
/// with `trials` as its `[trials]` table. The planner's prior stops after 2 grasps so tests
/// stay short; its settings file is written into `dir`. Restarts back off 50 ms.
pub fn exploration_config(dir: &std::path::Path, trials: &str) -> String {
    processes_and_trials("", &short_prior(dir, false), trials)
}

/// Like [`exploration_config`], with the hand on the shipped iiwa (`configs/sim-arm.toml`)
/// and the planner keeping to the arm's reach (`[reach] restrict = "arm"`).
pub fn arm_exploration_config(dir: &std::path::Path, trials: &str) -> String {
    let sim = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/sim-arm.toml");
    let planner = short_prior(dir, true);
    processes_and_trials(&format!("\"--config\", \"{sim}\""), &planner, trials)
}

/// The planner's arguments for its shipped settings with a prior of 2 grasps, written into
/// `dir`; with `arm`, its queries kept to the arm's reach.
fn short_prior(dir: &std::path::Path, arm: bool) -> String {
    let planner_config = dir.join("planner.toml");
    let shipped = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/planner.toml"
    ))
    .expect("configs/planner.toml");
    let mut text = shipped.replace("max_attempts = 30", "max_attempts = 2");
    if arm {
        text = text.replace("restrict = \"any\"", "restrict = \"arm\"");
    }
    std::fs::write(&planner_config, text).expect("planner settings written");
    format!("\"--config\", \"{}\"", planner_config.display())
}

/// Like [`exploration_config`], with the planner's shipped settings (the full prior, as
/// `glance run` has it).
pub fn shipped_exploration_config(trials: &str) -> String {
    processes_and_trials("", "", trials)
}

fn processes_and_trials(sim_args: &str, planner_args: &str, trials: &str) -> String {
    let process = |name: &str, bin: &str, after: &str, args: &str| {
        format!(
            "[[process]]\nname = \"{name}\"\nexec = \"{}\"\nafter = [{after}]\nargs = [{args}]\n[process.restart]\nbackoff_ms = 50\n",
            binary(bin).display()
        )
    };
    [
        process("tactile", "glance-tactile", "", ""),
        process("sim", "glance-sim", "\"tactile\"", sim_args),
        process("gpis", "glance-gpis", "", ""),
        process(
            "planner",
            "glance-planner",
            "\"sim\", \"gpis\"",
            planner_args,
        ),
        format!("[trials]\n{trials}\n"),
    ]
    .concat()
}
