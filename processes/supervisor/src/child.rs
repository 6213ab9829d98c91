//! Spawning one child process: its environment, its log file, its own process group (so the
//! terminal's Ctrl-C reaches only the supervisor, which forwards it), and a parent-death
//! signal so a child never outlives a supervisor that was killed.

use std::fs::OpenOptions;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};

use glance_runtime::{RunFolder, env};
use nix::sys::signal::{Signal, killpg};
use nix::unistd::Pid;

use crate::config::ProcessSpec;

/// What every child of one run shares.
#[derive(Debug, Clone)]
pub struct RunPaths {
    /// The iceoryx2 instance every child joins.
    pub instance: String,
    /// The run folder (absolute).
    pub folder: RunFolder,
    /// This session's metrics folder.
    pub metrics_dir: PathBuf,
}

impl RunPaths {
    /// Creates the run's sub-folders; the metrics of this session go to a folder of their
    /// own (`metrics/session-<k>`), so a run resumed in the same folder never mixes in the
    /// histograms of the processes before.
    pub fn create(run_dir: &Path, instance: &str) -> std::io::Result<Self> {
        // Children run in the config's folder: every path they are given is absolute.
        let folder = RunFolder::new(std::path::absolute(run_dir)?);
        let sessions = session_dirs(&folder).len();
        let paths = Self {
            instance: instance.to_owned(),
            metrics_dir: folder.metrics_session(sessions + 1),
            folder,
        };
        for dir in [
            &paths.metrics_dir,
            &paths.folder.ready(),
            &paths.folder.logs(),
        ] {
            std::fs::create_dir_all(dir)?;
        }
        Ok(paths)
    }

    /// The run folder's path.
    pub fn run_dir(&self) -> &Path {
        self.folder.dir()
    }

    /// The log file of process `name`.
    pub fn log_file(&self, name: &str) -> PathBuf {
        self.folder.log(name)
    }

    /// The readiness file of start number `start` of process `name`.
    pub fn ready_file(&self, name: &str, start: u32) -> PathBuf {
        self.folder.ready().join(format!("{name}.{start}"))
    }
}

/// The metrics folders of a run folder's sessions, in order.
fn session_dirs(folder: &RunFolder) -> Vec<PathBuf> {
    let mut dirs: Vec<(u32, PathBuf)> = std::fs::read_dir(folder.metrics())
        .into_iter()
        .flatten()
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().into_string().ok()?;
            let k = name.strip_prefix("session-")?.parse().ok()?;
            Some((k, e.path()))
        })
        .collect();
    dirs.sort();
    dirs.into_iter().map(|(_, d)| d).collect()
}

/// The metrics of a run folder's last session.
pub fn latest_metrics_dir(folder: &RunFolder) -> PathBuf {
    session_dirs(folder)
        .pop()
        .unwrap_or_else(|| folder.metrics())
}

/// A running child and the readiness file it will create.
#[derive(Debug)]
pub struct RunningChild {
    /// The process.
    pub child: Child,
    /// The file whose existence says it is ready.
    pub ready_file: PathBuf,
}

impl RunningChild {
    /// Spawns start number `start` of `spec` in the folder `cwd` (the pipeline config's),
    /// appending its output to its log file.
    pub fn spawn(
        spec: &ProcessSpec,
        paths: &RunPaths,
        start: u32,
        cwd: &Path,
    ) -> std::io::Result<Self> {
        let ready_file = paths.ready_file(&spec.name, start);
        let _ = std::fs::remove_file(&ready_file);
        let log = OpenOptions::new()
            .create(true)
            .append(true)
            .open(paths.log_file(&spec.name))?;
        let mut cmd = Command::new(&spec.exec);
        cmd.args(&spec.args)
            .envs(&spec.env)
            .env(env::INSTANCE, &paths.instance)
            .env(env::PROCESS, &spec.name)
            .env(env::READY_FILE, &ready_file)
            .env(env::METRICS_DIR, &paths.metrics_dir)
            .env(env::RUN_DIR, paths.run_dir())
            .current_dir(cwd)
            .stdin(Stdio::null())
            .stdout(log.try_clone()?)
            .stderr(log)
            .process_group(0);
        let supervisor = nix::unistd::getpid();
        // SAFETY: the closure runs between fork and exec and only makes async-signal-safe
        // system calls (prctl, getppid).
        unsafe {
            cmd.pre_exec(move || {
                nix::sys::prctl::set_pdeathsig(Signal::SIGTERM)?;
                // The supervisor may have died before prctl took effect.
                if nix::unistd::getppid() != supervisor {
                    return Err(std::io::Error::other("supervisor exited during spawn"));
                }
                Ok(())
            });
        }
        let child = cmd.spawn()?;
        Ok(Self { child, ready_file })
    }

    /// Its process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Whether it has said it is ready.
    pub fn is_ready(&self) -> bool {
        self.ready_file.exists()
    }

    /// Sends `signal` to the child's whole process group.
    pub fn signal(&self, signal: Signal) {
        // The group may already be gone; that is what we want.
        let _ = killpg(Pid::from_raw(self.child.id() as i32), signal);
    }

    /// Its exit status, once it has exited.
    pub fn try_wait(&mut self) -> Option<ExitStatus> {
        self.child.try_wait().ok().flatten()
    }
}

/// The last `lines` lines of a log file, for error messages.
pub fn log_tail(path: &Path, lines: usize) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let all: Vec<&str> = text.lines().collect();
    all[all.len().saturating_sub(lines)..].join("\n")
}
