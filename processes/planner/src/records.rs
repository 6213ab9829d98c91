//! What the planner publishes: the record of each attempt, each hold test and each trial, and
//! the outbox one input fills with them (and with the next hand command).

use shared_types::{FINGERS, FingerContact, HandCommand, Method};
use tracing::warn;

use crate::prior::Evaluation;
use crate::query::DIM;
use crate::trial::Progress;

/// A scored attempt, for `trial/result`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttemptRecord {
    pub trial: u32,
    pub attempt: u32,
    /// False when the hand never answered: no score, and the search learns nothing from it.
    pub answered: bool,
    pub method: Method,
    pub query: [f64; DIM],
    pub contacts: [FingerContact; FINGERS],
    pub evaluation: Evaluation,
    pub progress: Progress,
}

/// The lift and shake test of one grasp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldRecord {
    pub trial: u32,
    pub attempt: u32,
    pub method: Method,
    pub query: [f64; DIM],
    pub pfc: f64,
    pub lift_held: bool,
    pub lift_displacement: f64,
    /// `None` when the object was already lost in the lift.
    pub shake_held: Option<bool>,
    pub shake_displacement: f64,
}

/// A finished trial: its search progress and its hold tests.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrialSummary {
    pub trial: u32,
    pub method: Method,
    pub progress: Progress,
    pub hold_tests: u32,
    pub lift_passed: u32,
    pub shake_passed: u32,
}

/// What the process should publish after an input.
#[derive(Debug, Clone, Default)]
pub struct Outbox {
    pub command: Option<HandCommand>,
    /// Scored attempts: one as it is scored, or all of a journal replayed after a restart.
    pub attempts: Vec<AttemptRecord>,
    pub holds: Vec<HoldRecord>,
    /// The trial finished.
    pub summary: Option<TrialSummary>,
    /// The trial that cannot go on, and why, for the supervisor.
    pub fault: Option<(u32, String)>,
}

impl Outbox {
    /// The trial `trial` cannot go on, for `reason`.
    pub fn fail(&mut self, trial: u32, reason: String) {
        warn!(trial, "{reason}");
        self.fault = Some((trial, reason));
    }

    /// The next command to send (one input leads to at most one).
    pub fn send(&mut self, command: HandCommand) {
        debug_assert!(self.command.is_none(), "one command per input");
        self.command = Some(command);
    }
}
