//! `refusals.jsonl`: every command the driver refused, with the cause and the reason, appended
//! by the driver and counted by the report, so a run says how much of its search went to poses
//! the hand, or the arm carrying it, could not take.

use serde::{Deserialize, Serialize};

use crate::json_lines::JsonLines;

/// Why a driver refused a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Cause {
    /// The hand would start inside the table or the object.
    Hand,
    /// The arm cannot put the wrist there: out of its reach, or no configuration within its
    /// joint limits.
    ArmReach,
    /// A link of the arm would be inside the table or the object.
    ArmCollision,
    /// The arm could not follow a motion's path to its end (a lift or shake).
    ArmPath,
}

impl Cause {
    /// Every cause, in the report's order.
    pub const ALL: [Cause; 4] = [
        Cause::Hand,
        Cause::ArmReach,
        Cause::ArmCollision,
        Cause::ArmPath,
    ];

    /// Its name in `refusals.jsonl` and the report.
    pub fn label(self) -> &'static str {
        match self {
            Cause::Hand => "hand",
            Cause::ArmReach => "arm-reach",
            Cause::ArmCollision => "arm-collision",
            Cause::ArmPath => "arm-path",
        }
    }
}

/// One refused command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RefusalLine {
    /// The trial.
    pub trial: u32,
    /// The attempt.
    pub attempt: u32,
    /// The command's step.
    pub step: u32,
    /// The command's mode (close-guarded, lift, ...).
    pub mode: String,
    /// Why, in a word.
    pub cause: Cause,
    /// Why, in a sentence.
    pub reason: String,
}

/// The append-only `refusals.jsonl` of a run.
pub type RefusalLog = JsonLines<RefusalLine>;
