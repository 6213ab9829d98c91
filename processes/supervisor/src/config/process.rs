//! A `[[process]]` table of the pipeline config: how one process is started, when it counts
//! as ready, what it is for, and how it is restarted, with the defaults of each key.

use std::collections::BTreeMap;

use serde::Deserialize;

/// When a process counts as ready.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Readiness {
    /// As soon as it has been spawned.
    Started,
    /// When it creates the file named by `GLANCE_READY_FILE` (after opening all its ports).
    Notify,
}

/// What a process is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Role {
    /// Runs as long as the pipeline does.
    Service,
    /// Finishes: when every job has exited successfully, the run is complete.
    Job,
}

/// When a process that exited is started again.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RestartPolicy {
    /// Never again.
    Never,
    /// After a non-zero exit or a death by signal.
    OnFailure,
    /// After any exit (a job's successful exit still completes it).
    Always,
}

/// The `[process.restart]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Restart {
    /// When to restart.
    #[serde(default = "default_policy")]
    pub policy: RestartPolicy,
    /// Restarts allowed within `window_ms`; one more failure within it is final (systemd's
    /// StartLimitBurst). Older restarts are forgotten, so a long run does not die of faults
    /// long past.
    #[serde(default = "default_max_restarts")]
    pub max_restarts: u32,
    /// The window of `max_restarts`, milliseconds (systemd's StartLimitIntervalSec).
    #[serde(default = "default_window_ms")]
    pub window_ms: u64,
    /// Wait before the first restart, milliseconds; doubled after each restart.
    #[serde(default = "default_backoff_ms")]
    pub backoff_ms: u64,
    /// Longest wait between restarts, milliseconds.
    #[serde(default = "default_backoff_max_ms")]
    pub backoff_max_ms: u64,
}

fn default_policy() -> RestartPolicy {
    RestartPolicy::OnFailure
}
fn default_max_restarts() -> u32 {
    3
}
fn default_window_ms() -> u64 {
    60_000
}
fn default_backoff_ms() -> u64 {
    100
}
fn default_backoff_max_ms() -> u64 {
    5000
}

impl Default for Restart {
    fn default() -> Self {
        Self {
            policy: default_policy(),
            max_restarts: default_max_restarts(),
            window_ms: default_window_ms(),
            backoff_ms: default_backoff_ms(),
            backoff_max_ms: default_backoff_max_ms(),
        }
    }
}

impl Restart {
    /// Back-off before restart number `n` (1-based): doubling from `backoff_ms`, capped.
    pub fn backoff(&self, n: u32) -> std::time::Duration {
        let factor = 1u64 << n.saturating_sub(1).min(20);
        std::time::Duration::from_millis(
            self.backoff_ms
                .saturating_mul(factor)
                .min(self.backoff_max_ms),
        )
    }
}

/// One `[[process]]` entry as written; checked into a [`ProcessSpec`].
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProcessEntry {
    pub(super) name: String,
    pub(super) exec: String,
    #[serde(default)]
    pub(super) args: Vec<String>,
    #[serde(default)]
    pub(super) env: BTreeMap<String, String>,
    #[serde(default)]
    pub(super) after: Vec<String>,
    #[serde(default = "default_readiness")]
    pub(super) ready: Readiness,
    #[serde(default = "default_ready_timeout_ms")]
    pub(super) ready_timeout_ms: u64,
    #[serde(default = "default_role")]
    pub(super) role: Role,
    #[serde(default = "default_required")]
    pub(super) required: bool,
    #[serde(default)]
    pub(super) restart: Restart,
    #[serde(default)]
    pub(super) slice_us: Option<u64>,
}

impl ProcessEntry {
    /// A service named `name` running `exec args`, with every other key at its default (the
    /// processes a command line adds: the recorder, a replay in the driver's place).
    pub fn new(name: &str, exec: &str, args: Vec<String>) -> Self {
        Self {
            name: name.to_owned(),
            exec: exec.to_owned(),
            args,
            env: BTreeMap::new(),
            after: Vec::new(),
            ready: default_readiness(),
            ready_timeout_ms: default_ready_timeout_ms(),
            role: default_role(),
            required: default_required(),
            restart: Restart::default(),
            slice_us: None,
        }
    }

    /// Runs `exec args` in this entry's place, its name, dependencies, readiness and restarts
    /// kept (a replay in the driver's place); its own environment is dropped with its program.
    pub fn run_instead(&mut self, exec: &str, args: Vec<String>) {
        self.exec = exec.to_owned();
        self.args = args;
        self.env.clear();
    }

    /// The process's name.
    pub fn name(&self) -> &str {
        &self.name
    }
}

fn default_readiness() -> Readiness {
    Readiness::Notify
}
fn default_ready_timeout_ms() -> u64 {
    10_000
}
fn default_role() -> Role {
    Role::Service
}
fn default_required() -> bool {
    true
}
