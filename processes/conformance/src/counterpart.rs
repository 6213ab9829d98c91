//! The scripted pipeline a driver under test talks to: the supervisor's `trial/control` and
//! `trial/fault`, the planner's `hand/command`, `hand/state` and `camera/cloud`, and, on a
//! thread of its own, the tactile extraction that answers every `tactile/frame` with its
//! `tactile/contacts` (the real extractor, so a guarded close stops where it would in a run).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use glance_kinematics::HandModel;
use glance_runtime::{Instance, ProcessContext, Publisher, RuntimeError, Subscriber};
use glance_tactile::{Extractor, TactileConfig};
use shared_types::text::NAME_CAPACITY;
use shared_types::{
    HandCommand, HandState, Method, Phase, PointCloud, Stage, StageEvent, TrialControl, TrialFault,
    topics,
};

/// How long the tactile side blocks before it looks at its stop flag.
const TACTILE_WAKE: Duration = Duration::from_millis(20);

/// One tactile frame the driver published, as the tactile side saw it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameSeen {
    /// Its trial.
    pub trial: u32,
    /// Its attempt.
    pub attempt: u32,
    /// Its request tag (`attempt << 32 | frame`).
    pub seq: u64,
    /// Its publish stamp, CLOCK_MONOTONIC nanoseconds (0: none).
    pub published_ns: u64,
}

/// What the tactile side has seen so far.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FrameLog {
    /// Every valid frame, in arrival order.
    pub frames: Vec<FrameSeen>,
    /// Frames that failed validation.
    pub rejected: u64,
    /// The error that ended the tactile side, if one did.
    pub error: Option<String>,
}

/// The tactile side: a thread with its own node in the `Tactile` role.
struct TactileSide {
    stop: Arc<AtomicBool>,
    log: Arc<Mutex<FrameLog>>,
    thread: Option<JoinHandle<()>>,
}

impl TactileSide {
    fn spawn(instance: &Instance, hand: &HandModel) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let log = Arc::new(Mutex::new(FrameLog::default()));
        let (instance, hand) = (instance.clone(), hand.clone());
        let (stop_flag, shared) = (stop.clone(), log.clone());
        let thread = std::thread::spawn(move || {
            if let Err(e) = serve_frames(&instance, &hand, &stop_flag, &shared) {
                shared.lock().expect("frame log").error = Some(e.to_string());
            }
        });
        Self {
            stop,
            log,
            thread: Some(thread),
        }
    }

    fn log(&self) -> FrameLog {
        self.log.lock().expect("frame log").clone()
    }
}

impl Drop for TactileSide {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// Answers every frame with the extractor's contacts until `stop` is set.
fn serve_frames(
    instance: &Instance,
    hand: &HandModel,
    stop: &AtomicBool,
    log: &Mutex<FrameLog>,
) -> Result<(), RuntimeError> {
    let ctx = ProcessContext::new("driver-check-tactile", Stage::Tactile, instance.clone())?;
    let frames = ctx.subscriber(&topics::TACTILE_FRAME)?;
    let contacts = ctx.publisher(&topics::TACTILE_CONTACTS)?;
    let extractor = Extractor::new(TactileConfig::default(), hand);
    while !stop.load(Ordering::Relaxed) {
        let mut failed = None;
        frames.wait_for(TACTILE_WAKE, Duration::ZERO, |m| {
            let frame = m.payload;
            log.lock().expect("frame log").frames.push(FrameSeen {
                trial: frame.header.trial,
                attempt: frame.header.attempt,
                seq: frame.header.seq,
                published_ns: frame.header.last(StageEvent::Publish).map_or(0, |s| s.t_ns),
            });
            let fingers = extractor.extract(frame);
            if let Err(e) = contacts.publish(|out| {
                out.header = frame.header;
                out.fingers = fingers;
            }) {
                failed.get_or_insert(e);
            }
            false
        })?;
        log.lock().expect("frame log").rejected = frames.rejected();
        if let Some(e) = failed {
            return Err(e);
        }
    }
    Ok(())
}

/// The pipeline's side of the driver contract, scripted.
pub struct Counterpart {
    control: Publisher<TrialControl>,
    faults: Subscriber<TrialFault>,
    commands: Publisher<HandCommand>,
    states: Subscriber<HandState>,
    clouds: Subscriber<PointCloud>,
    tactile: TactileSide,
    // The nodes last: the ports above are dropped before them.
    _supervisor: ProcessContext,
    _planner: ProcessContext,
}

impl Counterpart {
    /// Opens every port a driver talks to under `instance`.
    pub fn open(instance: &Instance, hand: &HandModel) -> Result<Self, RuntimeError> {
        let supervisor = ProcessContext::new(
            "driver-check-supervisor",
            Stage::Supervisor,
            instance.clone(),
        )?;
        let planner =
            ProcessContext::new("driver-check-planner", Stage::Planner, instance.clone())?;
        Ok(Self {
            control: supervisor.publisher(&topics::TRIAL_CONTROL)?,
            faults: supervisor.subscriber(&topics::TRIAL_FAULT)?,
            commands: planner.publisher(&topics::HAND_COMMAND)?,
            states: planner.subscriber(&topics::HAND_STATE)?,
            clouds: planner.subscriber(&topics::CAMERA_CLOUD)?,
            tactile: TactileSide::spawn(instance, hand),
            _supervisor: supervisor,
            _planner: planner,
        })
    }

    /// Announces the start of trial `trial` on `object`, seeded with `seed`.
    pub fn start_trial(
        &self,
        trial: u32,
        object: [u8; NAME_CAPACITY],
        seed: u64,
    ) -> Result<(), RuntimeError> {
        self.control.publish(|c| {
            c.header.trial = trial;
            c.object = object;
            c.seed = seed;
            c.method = Method::Bo.as_u32();
            c.phase = Phase::Start.as_u32();
            c.n_stop = 1;
        })
    }

    /// The camera cloud of trial `trial`, if one comes within `timeout`.
    pub fn cloud(
        &self,
        trial: u32,
        timeout: Duration,
    ) -> Result<Option<Vec<[f64; 3]>>, RuntimeError> {
        let mut points = None;
        self.clouds.wait_for(timeout, Duration::ZERO, |m| {
            if m.payload.header.trial != trial {
                return false;
            }
            points = Some(
                m.payload
                    .points()
                    .iter()
                    .map(|p| p.map(f64::from))
                    .collect(),
            );
            true
        })?;
        Ok(points)
    }

    /// The reasons the driver gave on `trial/fault` for trial `trial` so far.
    pub fn faults(&self, trial: u32) -> Result<Vec<String>, RuntimeError> {
        let mut reasons = Vec::new();
        self.faults.drain(|m| {
            if m.payload.header.trial == trial {
                reasons.push(m.payload.message().to_owned());
            }
        })?;
        Ok(reasons)
    }

    /// Sends `command` and waits up to `timeout` for the `hand/state` that answers it (same
    /// trial, attempt and step); other replies are dropped.
    pub fn ask(
        &self,
        command: &HandCommand,
        timeout: Duration,
    ) -> Result<Option<HandState>, RuntimeError> {
        self.commands.publish(|out| *out = *command)?;
        let mut reply = None;
        self.states.wait_for(timeout, Duration::ZERO, |m| {
            let s = m.payload;
            let answers = s.header.trial == command.header.trial
                && s.header.attempt == command.header.attempt
                && s.step == command.step;
            if answers {
                reply = Some(*s);
            }
            answers
        })?;
        Ok(reply)
    }

    /// Payloads from the driver that failed validation so far: camera clouds, hand states,
    /// tactile frames.
    pub fn rejected(&self) -> u64 {
        self.clouds.rejected() + self.states.rejected() + self.tactile.log().rejected
    }

    /// What the tactile side has seen so far.
    pub fn frames(&self) -> FrameLog {
        self.tactile.log()
    }

    /// Why the tactile side stopped answering frames, if it did: a close that then waits in
    /// vain is the checker's failure, not the driver's.
    pub fn tactile_error(&self) -> Option<String> {
        self.tactile.log().error
    }
}
