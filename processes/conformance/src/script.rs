//! The checks, in the order a trial meets them: the driver starts and says it is ready, shows
//! the camera a trial's object, closes on it (tactile frames in lock-step with their
//! contacts), squeezes, lifts and shakes the grasp, answers a repeated command from its
//! record, moves and opens the hand, answers `lost` for a grasp it did not make, ignores a trial it has not started,
//! publishes nothing invalid, and stops cleanly on SIGTERM.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use glance_kinematics::HandModel;
use glance_kinematics::pose::from_isometry;
use glance_planner::query::DIM;
use glance_planner::trial::grasp_domain;
use glance_planner::{Optimizer, PinchSampler, Spread};
use glance_runtime::{Instance, RuntimeError};
use glance_supervisor::child::{RunPaths, RunningChild};
use glance_supervisor::config::{ProcessSpec, Readiness, Restart, Role};
use nix::sys::signal::Signal;
use shared_types::{HandCommand, HandMode, HandState, HandStatus};

use crate::counterpart::{Counterpart, FrameLog};
use crate::verdict::{Report, Verdict};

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
}

impl Default for CheckSettings {
    fn default() -> Self {
        Self {
            object: "softball".into(),
            seed: 1,
            ready_timeout: Duration::from_secs(10),
            reply_timeout: Duration::from_secs(30),
            stop_timeout: Duration::from_secs(3),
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
    let spec = ProcessSpec {
        name: "driver".into(),
        exec: driver.exec.clone(),
        args: driver.args.clone(),
        env: BTreeMap::new(),
        after: Vec::new(),
        ready: Readiness::Notify,
        ready_timeout: settings.ready_timeout,
        role: Role::Service,
        required: true,
        restart: Restart::default(),
    };
    let cwd = std::env::current_dir().map_err(|source| CheckError::Folder {
        dir: run_dir.into(),
        source,
    })?;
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
    drop(counterpart);
    let _ = glance_runtime::remove_instance_files(&iox);
    outcome.map(|()| report)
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
        if !report.push(ready(child, self.settings.ready_timeout)) {
            return Ok(());
        }
        // Without a cloud there is nothing to close on; the rules below still hold.
        if let Some(cloud) = self.cloud(report)?
            && let Some(grasp) = self.close(&cloud, report)?
        {
            self.hold(&grasp, report)?;
            self.repeat(&grasp, report)?;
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
        report.push(stops_on_sigterm(child, self.settings.stop_timeout));
        Ok(())
    }

    fn cloud(&self, report: &mut Report) -> Result<Option<Vec<[f64; 3]>>, CheckError> {
        let started = Instant::now();
        self.counterpart
            .start_trial(TRIAL, self.object, self.settings.seed)?;
        let cloud = self.counterpart.cloud(TRIAL, self.settings.reply_timeout)?;
        let faults = self.counterpart.faults(TRIAL)?;
        let verdict = match &cloud {
            Some(points) if !points.is_empty() => Verdict::pass(
                "camera cloud",
                format!("{} points in {:.0?}", points.len(), started.elapsed()),
            ),
            Some(_) => Verdict::fail("camera cloud", "the cloud has no points"),
            None if !faults.is_empty() => Verdict::fail(
                "camera cloud",
                format!("trial/fault instead: {}", faults.join("; ")),
            ),
            None => Verdict::fail(
                "camera cloud",
                format!(
                    "no valid cloud of trial {TRIAL} within {:?} ({} payloads failed \
                     validation; the log above names the field)",
                    self.settings.reply_timeout,
                    self.counterpart.rejected()
                ),
            ),
        };
        let passed = report.push(verdict);
        Ok(cloud.filter(|_| passed))
    }

    fn command(&self, trial: u32, attempt: u32, step: u32, mode: HandMode) -> HandCommand {
        let mut c: HandCommand = bytemuck::Zeroable::zeroed();
        c.header.trial = trial;
        c.header.attempt = attempt;
        c.step = step;
        c.mode = mode.as_u32();
        c.wrist = shared_types::Pose::IDENTITY;
        c
    }

    /// Pinches from the cloud until one close completes; checks each reply and the tactile
    /// frames of the completed close.
    fn close(&self, cloud: &[[f64; 3]], report: &mut Report) -> Result<Option<Grasp>, CheckError> {
        const CHECK: &str = "reply to close-guarded";
        let Some(domain) = grasp_domain(cloud) else {
            report.push(Verdict::fail(
                CHECK,
                "no grasp domain fits the camera cloud",
            ));
            return Ok(None);
        };
        let n = cloud.len() as f64;
        let centre = [0, 1, 2].map(|k| cloud.iter().map(|p| p[k]).sum::<f64>() / n);
        let mut sampler = PinchSampler::new(
            domain,
            cloud.to_vec(),
            centre,
            self.hand.clone(),
            Spread::ANTIPODAL,
            self.settings.seed,
        )
        .expect("the cloud has points");
        let mut statuses = Vec::new();
        for attempt in 1..=CLOSE_TRIES {
            let query: [f64; DIM] = sampler.ask().try_into().expect("a 12-D query");
            let target = self.hand.target_for(&query);
            let mut close = self.command(TRIAL, attempt, 1, HandMode::CloseGuarded);
            close.wrist = from_isometry(&target.wrist);
            close.joint_targets = target.solution.joints;
            let before = self.counterpart.frames().frames.len();
            let Some(reply) = self.counterpart.ask(&close, self.settings.reply_timeout)? else {
                report.push(Verdict::fail(
                    CHECK,
                    format!(
                        "no reply to attempt {attempt}'s close within {:?}",
                        self.settings.reply_timeout
                    ),
                ));
                return Ok(None);
            };
            let status = HandStatus::try_from(reply.status).unwrap_or(HandStatus::Fault);
            statuses.push(status.label());
            match status {
                HandStatus::Done => {
                    report.push(Verdict::pass(
                        CHECK,
                        format!("statuses {}", statuses.join(", ")),
                    ));
                    report.push(frames_of_close(
                        &self.counterpart.frames(),
                        before,
                        attempt,
                        &reply,
                    ));
                    return Ok(Some(Grasp {
                        attempt,
                        close,
                        reply,
                    }));
                }
                HandStatus::Infeasible => continue,
                other => {
                    report.push(Verdict::fail(
                        CHECK,
                        format!("attempt {attempt}'s close answered '{}'", other.label()),
                    ));
                    return Ok(None);
                }
            }
        }
        report.push(Verdict::fail(
            CHECK,
            format!(
                "none of {CLOSE_TRIES} closes completed: {}",
                statuses.join(", ")
            ),
        ));
        Ok(None)
    }

    /// Squeeze, lift and shake of the grasp, as a hold test sends them.
    fn hold(&self, grasp: &Grasp, report: &mut Report) -> Result<(), CheckError> {
        let steps = [
            (
                HandMode::Squeeze,
                "reply to squeeze",
                &[HandStatus::Done][..],
            ),
            (
                HandMode::Lift,
                "reply to lift",
                &[HandStatus::Done, HandStatus::Dropped][..],
            ),
            (
                HandMode::Shake,
                "reply to shake",
                &[HandStatus::Done, HandStatus::Dropped][..],
            ),
        ];
        for (k, (mode, check, allowed)) in steps.into_iter().enumerate() {
            let command = self.command(TRIAL, grasp.attempt, 2 + k as u32, mode);
            let reply = self
                .counterpart
                .ask(&command, self.settings.reply_timeout)?;
            let verdict = match reply.map(|r| HandStatus::try_from(r.status)) {
                Some(Ok(status)) => Verdict::of(
                    check,
                    allowed.contains(&status),
                    format!("status '{}'", status.label()),
                ),
                Some(Err(_)) | None => Verdict::fail(
                    check,
                    format!("no reply within {:?}", self.settings.reply_timeout),
                ),
            };
            if !report.push(verdict) {
                break;
            }
        }
        Ok(())
    }

    /// The close sent again: the recorded reply, and no new frames.
    fn repeat(&self, grasp: &Grasp, report: &mut Report) -> Result<(), CheckError> {
        const CHECK: &str = "repeated command answered from the record";
        let before = self.counterpart.frames().frames.len();
        let again = self
            .counterpart
            .ask(&grasp.close, self.settings.reply_timeout)?;
        let frames = self.counterpart.frames().frames.len() - before;
        let verdict = match again {
            None => Verdict::fail(CHECK, "no reply to the repeated close"),
            Some(_) if frames > 0 => Verdict::fail(
                CHECK,
                format!("the close ran again ({frames} tactile frames)"),
            ),
            Some(r) if !same_reply(&r, &grasp.reply) => Verdict::fail(
                CHECK,
                "the reply differs from the first (joints, poses, status or contacts)",
            ),
            Some(_) => Verdict::pass(CHECK, "the same reply, no tactile frames"),
        };
        report.push(verdict);
        Ok(())
    }

    /// A move to the open hand's pose and an open, each answered (done, or infeasible for a
    /// pose the driver refuses).
    fn move_and_open(&self, report: &mut Report) -> Result<(), CheckError> {
        const CHECK: &str = "reply to move and open";
        let mut statuses = Vec::new();
        for (step, mode) in [(1, HandMode::Move), (2, HandMode::Open)] {
            let mut command = self.command(TRIAL, CLOSE_TRIES + 2, step, mode);
            command.wrist.position = [0.0, 0.0, 0.5];
            let reply = self
                .counterpart
                .ask(&command, self.settings.reply_timeout)?;
            match reply.map(|r| HandStatus::try_from(r.status)) {
                Some(Ok(status @ (HandStatus::Done | HandStatus::Infeasible))) => {
                    statuses.push(format!("{} '{}'", mode.label(), status.label()));
                }
                Some(Ok(other)) => {
                    report.push(Verdict::fail(
                        CHECK,
                        format!("{} answered '{}'", mode.label(), other.label()),
                    ));
                    return Ok(());
                }
                _ => {
                    report.push(Verdict::fail(
                        CHECK,
                        format!(
                            "no reply to {} within {:?}",
                            mode.label(),
                            self.settings.reply_timeout
                        ),
                    ));
                    return Ok(());
                }
            }
        }
        report.push(Verdict::pass(CHECK, statuses.join(", ")));
        Ok(())
    }

    /// A squeeze of an attempt that made no grasp.
    fn lost(&self, report: &mut Report) -> Result<(), CheckError> {
        const CHECK: &str = "squeeze of a grasp not made answers lost";
        let command = self.command(TRIAL, CLOSE_TRIES + 1, 2, HandMode::Squeeze);
        let reply = self
            .counterpart
            .ask(&command, self.settings.reply_timeout)?;
        report.push(match reply.map(|r| HandStatus::try_from(r.status)) {
            Some(Ok(HandStatus::Lost)) => Verdict::pass(CHECK, "status 'lost'"),
            Some(Ok(other)) => Verdict::fail(CHECK, format!("status '{}'", other.label())),
            _ => Verdict::fail(CHECK, "no reply"),
        });
        Ok(())
    }

    /// A command of a trial the driver was never told of.
    fn not_started(&self, report: &mut Report) -> Result<(), CheckError> {
        const CHECK: &str = "command of a trial not started is ignored";
        let command = self.command(TRIAL + 1, 1, 1, HandMode::Open);
        let reply = self.counterpart.ask(&command, IGNORED_FOR)?;
        report.push(match reply {
            None => Verdict::pass(CHECK, format!("no reply in {IGNORED_FOR:?}")),
            Some(r) => Verdict::fail(
                CHECK,
                format!(
                    "answered '{}'",
                    HandStatus::try_from(r.status).map_or("?", |s| s.label())
                ),
            ),
        });
        Ok(())
    }
}

/// Waits for the readiness file, or the driver's early exit.
fn ready(child: &mut RunningChild, timeout: Duration) -> Verdict {
    const CHECK: &str = "ready";
    let started = Instant::now();
    while started.elapsed() < timeout {
        if child.is_ready() {
            return Verdict::pass(CHECK, format!("in {:.0?}", started.elapsed()));
        }
        if let Some(status) = child.try_wait() {
            return Verdict::fail(CHECK, format!("exited before it was ready ({status})"));
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    Verdict::fail(CHECK, format!("not ready within {timeout:?}"))
}

/// The frames of attempt `attempt`'s close (those after the first `before`): tagged
/// `attempt << 32 | 1, 2, ...` in order, stamped in order, and the reply names one of them.
fn frames_of_close(log: &FrameLog, before: usize, attempt: u32, reply: &HandState) -> Verdict {
    const CHECK: &str = "tactile frames in lock-step";
    let frames = &log.frames[before.min(log.frames.len())..];
    if frames.is_empty() {
        return Verdict::fail(CHECK, "a completed close published no tactile frame");
    }
    for (k, f) in frames.iter().enumerate() {
        let want = (u64::from(attempt) << 32) | (k as u64 + 1);
        if f.seq != want || f.attempt != attempt || f.trial != TRIAL {
            return Verdict::fail(
                CHECK,
                format!(
                    "frame {} is tagged trial {}, attempt {}, seq {:#x}; want trial {TRIAL}, attempt {attempt}, seq {want:#x}",
                    k + 1,
                    f.trial,
                    f.attempt,
                    f.seq
                ),
            );
        }
    }
    if frames
        .windows(2)
        .any(|w| w[1].published_ns < w[0].published_ns)
    {
        return Verdict::fail(CHECK, "publish stamps go backwards");
    }
    if reply.contacts_seq != 0 && !frames.iter().any(|f| f.seq == reply.contacts_seq) {
        return Verdict::fail(
            CHECK,
            format!(
                "the reply names contact set {:#x}, which answers no frame of the close",
                reply.contacts_seq
            ),
        );
    }
    Verdict::pass(
        CHECK,
        format!("{} frames, tags and stamps in order", frames.len()),
    )
}

/// Whether two replies report the same outcome (their stage stamps aside).
fn same_reply(a: &HandState, b: &HandState) -> bool {
    a.status == b.status
        && a.step == b.step
        && a.joints == b.joints
        && bytemuck::bytes_of(&a.wrist) == bytemuck::bytes_of(&b.wrist)
        && bytemuck::bytes_of(&a.fingertips) == bytemuck::bytes_of(&b.fingertips)
        && a.contacts_seq == b.contacts_seq
        && a.contacts == b.contacts
}

/// SIGTERM, then the exit within `timeout`, successful.
fn stops_on_sigterm(child: &mut RunningChild, timeout: Duration) -> Verdict {
    const CHECK: &str = "clean stop on SIGTERM";
    child.signal(Signal::SIGTERM);
    let started = Instant::now();
    while started.elapsed() < timeout {
        if let Some(status) = child.try_wait() {
            return Verdict::of(
                CHECK,
                status.success(),
                format!("exited in {:.0?} ({status})", started.elapsed()),
            );
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    Verdict::fail(CHECK, format!("still running {timeout:?} after SIGTERM"))
}
