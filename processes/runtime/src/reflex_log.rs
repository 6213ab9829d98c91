//! `reflex.jsonl`: how each finger's reflex met its contact in each close, appended by the
//! driver and summarised by the report. In lock-step a finger stops at the step whose frame
//! showed the touch; in real time the contacts a step acts on are older, and the finger
//! travels on meanwhile.

use serde::{Deserialize, Serialize};

use crate::json_lines::JsonLines;

/// One finger's reaction in one close.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReflexLine {
    /// The trial.
    pub trial: u32,
    /// The attempt.
    pub attempt: u32,
    /// The command's step.
    pub step: u32,
    /// The finger (0 the thumb, 1 finger 1, 2 finger 3).
    pub finger: u32,
    /// The frame (= physics step) whose contacts showed the touch.
    pub touched: u32,
    /// The step at which the reflex stopped the finger.
    pub stopped: u32,
    /// The time between the two, milliseconds (steps x the physics period).
    pub delay_ms: f64,
    /// How far the fingertip travelled between the two, millimetres.
    pub overshoot_mm: f64,
}

/// The append-only `reflex.jsonl` of a run.
pub type ReflexLog = JsonLines<ReflexLine>;
