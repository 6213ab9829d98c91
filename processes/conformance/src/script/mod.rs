//! The checks, in the order a trial meets them: the driver starts and says it is ready, shows
//! the camera a trial's object, closes on it (tactile frames in lock-step with their
//! contacts), squeezes, lifts and shakes the grasp, answers a repeated command from its
//! record, moves and opens the hand, answers `lost` for a grasp it did not make, ignores a trial it has not started,
//! publishes nothing invalid, and stops cleanly on SIGTERM.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Duration;

use glance_kinematics::HandModel;
use glance_runtime::{Instance, RuntimeError};
use glance_supervisor::child::{RunPaths, RunningChild};
use glance_supervisor::config::{ProcessSpec, Readiness, Restart, Role};
use nix::sys::signal::Signal;
use shared_types::{HandCommand, HandState};

use crate::counterpart::Counterpart;
use crate::verdict::{Report, Verdict};

mod grasp;
mod lifecycle;
mod rules;

/// The trial the checks run (a second, never started, checks that it is ignored).
const TRIAL: u32 = 1;

/// Pinches tried before the close check gives up on a completed close.
const CLOSE_TRIES: u32 = 5;

/// How long a command of a trial not started may go unanswered to pass.
const IGNORED_FOR: Duration = Duration::from_secs(1);

/// The driver executable and its arguments.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DriverUnderTest {
    /// The executable.
    pub exec: PathBuf,
    /// Its arguments (e.g. `--config FILE`).
    pub args: Vec<String>,
}

/// What the checks ask of the driver and how long they wait.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckSettings {
    /// The object of the checked trial.
    pub object: String,
    /// The trial's seed.
    pub seed: u64,
    /// The longest wait for readiness.
    pub ready_timeout: Duration,
    /// The longest wait for a camera cloud or a reply.
    pub reply_timeout: Duration,
    /// The longest wait for the exit after SIGTERM.
    pub stop_timeout: Duration,
    /// The frame rate of a driver on its own clock (free-running): the frames check measures
    /// it instead of lock-step. None: lock-step.
    pub rate_hz: Option<f64>,
    /// Record the check's session with `glance-recorder` (the run folder's `recording.mcap`):
    /// `glance-replay` plays it back to a second check.
    pub record: bool,
}

impl Default for CheckSettings {
    fn default() -> Self {
        Self {
            object: "softball".into(),
            seed: 1,
            ready_timeout: Duration::from_secs(10),
            reply_timeout: Duration::from_secs(30),
            stop_timeout: Duration::from_secs(3),
            rate_hz: None,
            record: false,
        }
    }
}

/// The check could not run (as opposed to a driver that failed it).
#[derive(Debug, thiserror::Error)]
pub enum CheckError {
    /// The object name does not fit a `trial/control` payload.
    #[error("object '{0}': {1}")]
    Object(String, shared_types::text::NameError),
    /// The run folder could not be made.
    #[error("cannot prepare the run folder {}: {source}", .dir.display())]
    Folder {
        /// The folder.
        dir: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The driver could not be started.
    #[error("cannot start the driver {}: {source}", .exec.display())]
    Spawn {
        /// The executable.
        exec: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The hand model did not load.
    #[error(transparent)]
    Hand(#[from] glance_kinematics::KinematicsError),
    /// The scripted pipeline's shared memory failed.
    #[error(transparent)]
    Ipc(#[from] RuntimeError),
    /// The scripted tactile side stopped answering frames.
    #[error("the checker's tactile side failed: {0}")]
    Tactile(String),
    /// The recorder of `--record` failed.
    #[error("the recorder failed: {0}")]
    Recorder(String),
}

/// A service of the check's run folder: `exec` resolved as a pipeline config would (beside
/// `glance`, then on `PATH`).
fn service(name: &str, exec: PathBuf, args: Vec<String>, ready_timeout: Duration) -> ProcessSpec {
    ProcessSpec {
        name: name.into(),
        exec,
        args,
        env: BTreeMap::new(),
        after: Vec::new(),
        ready: Readiness::Notify,
        ready_timeout,
        role: Role::Service,
        required: true,
        restart: Restart::default(),
    }
}

/// Starts `glance-recorder` in the check's run folder and waits until it is ready.
fn start_recorder(
    paths: &RunPaths,
    cwd: &Path,
    settings: &CheckSettings,
) -> Result<RunningChild, CheckError> {
    let failed = |why: String| CheckError::Recorder(why);
    let exec = glance_supervisor::exec::resolve_executable("glance-recorder", cwd)
        .map_err(|e| failed(e.to_string()))?;
    let spec = service("recorder", exec, Vec::new(), settings.ready_timeout);
    let mut recorder =
        RunningChild::spawn(&spec, paths, 1, cwd).map_err(|e| failed(e.to_string()))?;
    let ready = lifecycle::ready(&mut recorder, settings.ready_timeout);
    if !ready.passed {
        return Err(failed(format!(
            "{}; its log: {}",
            ready.detail,
            paths.log_file("recorder").display()
        )));
    }
    Ok(recorder)
}

/// Stops the recorder with SIGTERM and waits for it to finish its file.
fn stop_recorder(mut recorder: RunningChild, timeout: Duration) -> Result<(), CheckError> {
    let stopped = lifecycle::stops_on_sigterm(&mut recorder, timeout);
    if stopped.passed {
        return Ok(());
    }
    recorder.signal(Signal::SIGKILL);
    let _ = recorder.child.wait();
    Err(CheckError::Recorder(stopped.detail))
}

/// Runs `driver` under `instance` with its run folder in `run_dir` and checks it against the
/// contract; the driver is stopped (SIGKILL if it must be) before this returns.
pub fn check_driver(
    driver: &DriverUnderTest,
    settings: &CheckSettings,
    run_dir: &Path,
    instance: &str,
) -> Result<Report, CheckError> {
    let object = shared_types::text::encode_name(&settings.object)
        .map_err(|e| CheckError::Object(settings.object.clone(), e))?;
    let hand = HandModel::load(glance_runtime::env::hand_urdf().as_deref())?;
    let iox = Instance::new(instance)?;
    let counterpart = Counterpart::open(&iox, &hand)?;
    let paths = RunPaths::create(run_dir, instance).map_err(|source| CheckError::Folder {
        dir: run_dir.into(),
        source,
    })?;
    let spec = service(
        "driver",
        driver.exec.clone(),
        driver.args.clone(),
        settings.ready_timeout,
    );
    let cwd = std::env::current_dir().map_err(|source| CheckError::Folder {
        dir: run_dir.into(),
        source,
    })?;
    let recorder = if settings.record {
        Some(start_recorder(&paths, &cwd, settings)?)
    } else {
        None
    };
    let mut child =
        RunningChild::spawn(&spec, &paths, 1, &cwd).map_err(|source| CheckError::Spawn {
            exec: driver.exec.clone(),
            source,
        })?;
    let mut report = Report::default();
    let run = Script {
        counterpart: &counterpart,
        settings,
        hand: &hand,
        object,
    };
    let outcome = run.checks(&mut child, &mut report);
    child.signal(Signal::SIGKILL);
    let _ = child.child.wait();
    let recorded = recorder.map_or(Ok(()), |r| stop_recorder(r, settings.stop_timeout));
    drop(counterpart);
    let _ = glance_runtime::remove_instance_files(&iox);
    outcome.and(recorded).map(|()| report)
}

struct Script<'a> {
    counterpart: &'a Counterpart,
    settings: &'a CheckSettings,
    hand: &'a HandModel,
    object: [u8; shared_types::text::NAME_CAPACITY],
}

/// A grasp the driver made: the attempt and the reply to its close.
struct Grasp {
    attempt: u32,
    close: HandCommand,
    reply: HandState,
}

impl Script<'_> {
    fn checks(&self, child: &mut RunningChild, report: &mut Report) -> Result<(), CheckError> {
        if !report.push(lifecycle::ready(child, self.settings.ready_timeout)) {
            return Ok(());
        }
        // Without a cloud there is nothing to close on; the rules below still hold.
        if let Some(cloud) = self.cloud(report)?
            && let Some(grasp) = self.close(&cloud, report)?
        {
            self.hold(&grasp, report)?;
            self.repeat(&grasp, report)?;
        }
        if let Some(e) = self.counterpart.tactile_error() {
            return Err(CheckError::Tactile(e));
        }
        self.move_and_open(report)?;
        self.lost(report)?;
        self.not_started(report)?;
        let rejected = self.counterpart.rejected();
        report.push(Verdict::of(
            "valid payloads",
            rejected == 0,
            format!("{rejected} payloads failed validation"),
        ));
        report.push(lifecycle::stops_on_sigterm(
            child,
            self.settings.stop_timeout,
        ));
        Ok(())
    }
}
