//! What the planner holds of the running trial, and what every part of it needs to act.

use glance_gpis::CameraView;
use glance_kinematics::HandModel;
use shared_types::{FINGERS, FingerContact, GpisModel, HoldSteps, Method, TrialControl};
use tracing::warn;

use crate::config::PlannerConfig;
use crate::journal::{Entry, Journal};
use crate::query::DIM;
use crate::reach::Reach;
use crate::records::{AttemptRecord, HoldRecord};
use crate::trial::TrialPlanner;

/// What the search and the hold tests act with.
pub(crate) struct Context {
    pub config: PlannerConfig,
    pub hand: HandModel,
    /// The reach test of `[reach] restrict = "arm"`.
    pub reach: Option<Reach>,
    /// Whether the process is stopping (ends a search's ask early).
    pub stop: fn() -> bool,
}

/// Where a hold test is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum HoldStep {
    Close,
    Squeeze,
    Lift,
    Shake,
}

pub(crate) struct HoldTest {
    pub attempt: u32,
    pub query: [f64; DIM],
    pub pfc: f64,
    pub step: HoldStep,
    /// The command number of `step` (a test made again after a driver restart goes on
    /// counting, so the driver never takes a new command for one it answered).
    pub number: u32,
    pub lift: Option<(bool, f64)>,
    /// Drawn at random for calibration, not one of the best.
    pub sampled: bool,
    /// The loads the hand reported for each step so far.
    pub loads: HoldSteps,
}

/// The attempt in flight.
pub(crate) struct Pending {
    pub attempt: u32,
    pub query: [f64; DIM],
    /// Fingertip targets (world) the IK reached, for a refused command.
    pub tips: [[f64; 3]; FINGERS],
    /// The contact set the hand reported the close done with.
    pub contacts: [FingerContact; FINGERS],
    /// The hand reported done: waiting for the model that includes this attempt.
    pub done: bool,
}

/// A raw camera cloud and where it was taken from, when known.
pub(crate) type CameraCloud = (Vec<[f64; 3]>, Option<CameraView>);

pub(crate) struct Trial {
    pub control: TrialControl,
    pub method: Method,
    /// The trial's raw camera cloud and where it was taken from.
    pub camera: Option<CameraCloud>,
    pub model: Option<Box<GpisModel>>,
    pub planner: Option<TrialPlanner>,
    pub pending: Option<Pending>,
    pub next_attempt: u32,
    /// When the last search attempt was asked for: the wall between two is what one costs.
    pub last_asked: Option<std::time::Instant>,
    /// Stable grasps seen in the search (their confirmed PFC, query).
    pub stable: Vec<(f64, [f64; DIM])>,
    /// Attempts on which every finger touched (confirmed PFC, query): what calibration draws
    /// from.
    pub touched: Vec<(f64, [f64; DIM])>,
    /// Grasps still to test, the last first, once the search is over: PFC, query and
    /// whether it was drawn for calibration.
    pub hold_queue: Option<Vec<(f64, [f64; DIM], bool)>>,
    /// The model the hold tests are rated on (their epsilons' centre of mass, their carry
    /// ratings): the one when the queue was made (later models take the hold tests' touches
    /// as they happen to arrive).
    pub hold_model: Option<Box<GpisModel>>,
    pub hold: Option<HoldTest>,
    pub holds: Vec<HoldRecord>,
    pub journal: Option<Journal>,
    /// Journal entries of this trial from before a restart, applied once the search starts.
    pub replay: Vec<Entry>,
}

impl Trial {
    pub fn number(&self) -> u32 {
        self.control.header.trial
    }

    /// The next attempt's number.
    pub fn take_attempt(&mut self) -> u32 {
        let attempt = self.next_attempt;
        self.next_attempt += 1;
        attempt
    }

    /// Keeps a scored attempt among the grasps the trial's end may test: stable ones (the
    /// search's PFC > 0.5) and those on which every finger touched, each with the PFC that
    /// ranks it (the confirmed one when there is one).
    pub fn remember(&mut self, r: &AttemptRecord) {
        let pfc = r.confirmed_pfc.unwrap_or(r.evaluation.pfc);
        if r.evaluation.pfc > shared_types::STABLE_PFC {
            self.stable.push((pfc, r.query));
        }
        if r.answered && r.contacts.iter().all(|c| c.valid == 1) {
            self.touched.push((pfc, r.query));
        }
    }

    /// Journals an entry; a failing disk costs the resume, not the trial.
    pub fn journal(&mut self, entry: &Entry) {
        if let Some(j) = self.journal.as_mut()
            && let Err(e) = j.append(entry)
        {
            warn!("{}: {e}", j.path().display());
        }
    }
}
