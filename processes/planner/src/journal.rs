//! The planner's record of a trial, appended (and synced) before each result is published:
//! `$GLANCE_RUN_DIR/planner/trial-<n>.jsonl`. A restarted planner reads it back, tells its
//! optimiser every scored attempt, publishes them again (the supervisor drops what it has
//! already written) and carries on with the next attempt, so none is lost or counted twice.

use std::path::Path;

use glance_runtime::json_lines::{self, JsonLines, JsonLinesError};
use serde::{Deserialize, Serialize};
use shared_types::{CarryRating, FINGERS, FingerContact, HoldSteps, Method};

use crate::prior::Evaluation;
use crate::records::{AttemptRecord, HoldRecord};
use crate::trial::Progress;

/// A finger's contact as logged.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LoggedContact {
    /// Whether the finger touched the object.
    pub valid: bool,
    /// Whether it touched the support instead (absent in journals from before it).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub support: bool,
    /// Contact point, metres.
    pub point: [f64; 3],
    /// Contact normal (unit).
    pub normal: [f64; 3],
    /// Contact force, newtons.
    pub force: f64,
    /// Fingertip position, metres.
    pub fingertip: [f64; 3],
}

impl From<&FingerContact> for LoggedContact {
    fn from(c: &FingerContact) -> Self {
        Self {
            valid: c.valid == 1,
            support: c.support == 1,
            point: c.point,
            normal: c.normal,
            force: c.force,
            fingertip: c.fingertip,
        }
    }
}

impl From<&LoggedContact> for FingerContact {
    fn from(c: &LoggedContact) -> Self {
        FingerContact {
            valid: u32::from(c.valid),
            support: u32::from(c.support),
            point: c.point,
            normal: c.normal,
            force: c.force,
            fingertip: c.fingertip,
        }
    }
}

/// One line of the journal.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Entry {
    /// What the trial's search was built from that a restart could not see again: the
    /// object's centre in the trial's first shape model (a restarted planner finds a later
    /// model, with touches, whose centre differs).
    Plan {
        /// The centre the search pinches through, metres.
        centre: [f64; 3],
    },
    /// A scored attempt.
    Attempt {
        /// The attempt.
        attempt: u32,
        /// Its query.
        query: Vec<f64>,
        /// Its PFC.
        pfc: f64,
        /// Its objective y.
        y: f64,
        /// The contacts it ended on.
        contacts: Vec<LoggedContact>,
        /// Its re-estimated PFC (absent in journals from before it, and when a finger missed).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        confirmed_pfc: Option<f64>,
    },
    /// An attempt the hand never answered (not told to the search).
    NoAnswer {
        /// The attempt.
        attempt: u32,
        /// Its query.
        query: Vec<f64>,
    },
    /// A lift and shake test.
    Hold {
        /// The attempt that made the grasp again.
        attempt: u32,
        /// The grasp's query.
        query: Vec<f64>,
        /// The grasp's PFC.
        pfc: f64,
        /// Whether the object came along in the lift.
        lift_held: bool,
        /// How far it moved in the hand during the lift, metres.
        lift_displacement: f64,
        /// Whether it was still held after the shake (none: lost in the lift).
        shake_held: Option<bool>,
        /// How far it moved in the hand during the shake, metres.
        shake_displacement: f64,
        /// Drawn at random for calibration (absent in journals from before).
        #[serde(default)]
        sampled: bool,
        /// The loads of the squeeze, lift and shake (absent in journals from before them).
        #[serde(default)]
        loads: Box<HoldSteps>,
        /// Whether it carries the object (absent in journals from before it).
        #[serde(default)]
        carry: CarryRating,
    },
}

impl Entry {
    /// The line of an attempt record (answered or not).
    pub fn attempt(r: &AttemptRecord) -> Self {
        if !r.answered {
            return Entry::NoAnswer {
                attempt: r.attempt,
                query: r.query.to_vec(),
            };
        }
        Entry::Attempt {
            attempt: r.attempt,
            query: r.query.to_vec(),
            pfc: r.evaluation.pfc,
            y: r.evaluation.y,
            contacts: r.contacts.iter().map(LoggedContact::from).collect(),
            confirmed_pfc: r.confirmed_pfc,
        }
    }

    /// The line of a hold record.
    pub fn hold(h: &HoldRecord) -> Self {
        Entry::Hold {
            attempt: h.attempt,
            query: h.query.to_vec(),
            pfc: h.pfc,
            lift_held: h.lift_held,
            lift_displacement: h.lift_displacement,
            shake_held: h.shake_held,
            shake_displacement: h.shake_displacement,
            sampled: h.sampled,
            loads: Box::new(h.loads),
            carry: h.carry,
        }
    }

    /// The attempt record of an attempt line (progress filled in by the replay).
    pub fn to_attempt(&self, trial: u32, method: Method) -> Option<AttemptRecord> {
        let mut fingers = [FingerContact::default(); FINGERS];
        let (attempt, query, evaluation, confirmed_pfc, answered) = match self {
            Entry::Attempt {
                attempt,
                query,
                pfc,
                y,
                contacts,
                confirmed_pfc,
            } => {
                for (f, c) in fingers.iter_mut().zip(contacts) {
                    *f = c.into();
                }
                let evaluation = Evaluation { pfc: *pfc, y: *y };
                (attempt, query, evaluation, *confirmed_pfc, true)
            }
            Entry::NoAnswer { attempt, query } => {
                (attempt, query, Evaluation { pfc: 0.0, y: 0.0 }, None, false)
            }
            Entry::Hold { .. } | Entry::Plan { .. } => return None,
        };
        Some(AttemptRecord {
            trial,
            attempt: *attempt,
            answered,
            method,
            query: query.as_slice().try_into().ok()?,
            contacts: fingers,
            evaluation,
            confirmed_pfc,
            progress: Progress::default(),
        })
    }

    /// The hold record of a hold line.
    pub fn to_hold(&self, trial: u32, method: Method) -> Option<HoldRecord> {
        let Entry::Hold {
            attempt,
            query,
            pfc,
            lift_held,
            lift_displacement,
            shake_held,
            shake_displacement,
            sampled,
            loads,
            carry,
        } = self
        else {
            return None;
        };
        Some(HoldRecord {
            trial,
            attempt: *attempt,
            method,
            query: query.as_slice().try_into().ok()?,
            pfc: *pfc,
            lift_held: *lift_held,
            lift_displacement: *lift_displacement,
            shake_held: *shake_held,
            shake_displacement: *shake_displacement,
            sampled: *sampled,
            loads: **loads,
            carry: *carry,
        })
    }
}

/// An open journal of one trial.
pub type Journal = JsonLines<Entry>;

/// Opens (or creates) the journal of `trial` under `dir` and reads what it holds; a torn last
/// line (a crash mid-write) is skipped.
pub fn open(dir: &Path, trial: u32) -> Result<(Journal, Vec<Entry>), JsonLinesError> {
    Journal::open_and_read(&json_lines::trial_file(dir, trial))
}
