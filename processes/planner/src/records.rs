//! What the planner publishes: the record of each attempt, each hold test and each trial, and
//! the outbox one input fills with them (and with the next hand command).

use shared_types::{CarryRating, FINGERS, FingerContact, HandCommand, HoldSteps, Method};
use tracing::warn;

use crate::prior::Evaluation;
use crate::query::DIM;
use crate::trial::Progress;

/// A scored attempt, for `trial/result`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttemptRecord {
    /// The trial.
    pub trial: u32,
    /// The attempt.
    pub attempt: u32,
    /// False when the hand never answered: no score, and the search learns nothing from it.
    pub answered: bool,
    /// The method that chose it.
    pub method: Method,
    /// Its query.
    pub query: [f64; DIM],
    /// The contacts it ended on.
    pub contacts: [FingerContact; FINGERS],
    /// Its score.
    pub evaluation: Evaluation,
    /// Its PFC re-estimated with `holds.confirm_samples` when a hold test may ask for it
    /// ([`crate::attempt::confirmed_pfc`]): what picks the grasps to test; `None` otherwise.
    pub confirmed_pfc: Option<f64>,
    /// The search's progress after it.
    pub progress: Progress,
}

/// The lift and shake test of one grasp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldRecord {
    /// The trial.
    pub trial: u32,
    /// The attempt that made the grasp again.
    pub attempt: u32,
    /// The method.
    pub method: Method,
    /// The grasp's query.
    pub query: [f64; DIM],
    /// The grasp's PFC: its confirmed one ([`AttemptRecord::confirmed_pfc`]) when it has one.
    pub pfc: f64,
    /// Whether the object came along in the lift.
    pub lift_held: bool,
    /// How far it moved in the hand during the lift, metres.
    pub lift_displacement: f64,
    /// `None` when the object was already lost in the lift.
    pub shake_held: Option<bool>,
    /// How far it moved in the hand during the shake, metres.
    pub shake_displacement: f64,
    /// Drawn at random for calibration, not one of the trial's best stable grasps.
    pub sampled: bool,
    /// What the fingers did to the object in the squeeze, lift and shake, each step with
    /// the Ferrari-Canny epsilon of the contacts it made.
    pub loads: HoldSteps,
    /// Whether the grasp carries the object ([`crate::carry`]; zeros: not rated).
    pub carry: CarryRating,
}

/// A finished trial: its search progress and its hold tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialSummary {
    /// The trial.
    pub trial: u32,
    /// The method.
    pub method: Method,
    /// The search's final progress.
    pub progress: Progress,
    /// Grasps tested with lift and shake.
    pub hold_tests: u32,
    /// Lift tests passed.
    pub lift_passed: u32,
    /// Shake tests passed.
    pub shake_passed: u32,
}

/// What the process should publish after an input.
#[derive(Debug, Clone, Default)]
pub struct Outbox {
    /// The hand command to send next, if any.
    pub command: Option<HandCommand>,
    /// Scored attempts: one as it is scored, or all of a journal replayed after a restart.
    pub attempts: Vec<AttemptRecord>,
    /// Hold tests to publish.
    pub holds: Vec<HoldRecord>,
    /// The trial finished.
    pub summary: Option<TrialSummary>,
    /// The trial that cannot go on, and why, for the supervisor.
    pub fault: Option<(u32, String)>,
    /// How long the work behind this output took, nanoseconds by stage name, for the latency
    /// table (the session keeps no clock of its own beyond these spans).
    pub timings: Vec<(&'static str, u64)>,
}

impl Outbox {
    /// The trial `trial` cannot go on, for `reason`.
    pub fn fail(&mut self, trial: u32, reason: String) {
        warn!(trial, "{reason}");
        self.fault = Some((trial, reason));
    }

    /// Notes that the work of `stage` took from `started` until now.
    pub fn timed(&mut self, stage: &'static str, started: std::time::Instant) {
        self.timings
            .push((stage, started.elapsed().as_nanos() as u64));
    }

    /// The next command to send (one input leads to at most one).
    pub fn send(&mut self, command: HandCommand) {
        debug_assert!(self.command.is_none(), "one command per input");
        self.command = Some(command);
    }
}
