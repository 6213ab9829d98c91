//! `results.jsonl`: one line per planner record (attempt, hold test, trial summary), appended
//! and synced as it arrives, and read back by the reports and by a resumed experiment.

use glance_runtime::RunFolder;
use glance_runtime::json_lines::{JsonLines, JsonLinesError};
use serde::{Deserialize, Serialize};
use shared_types::{CarryRating, HoldSteps, Method, QUERY_DIM, ResultKind, TrialResult};

/// One line of `results.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResultLine {
    /// The trial's number in the run's plan.
    pub trial: u32,
    /// The object explored.
    pub object: String,
    /// The method that chose the grasps.
    pub method: Method,
    /// The trial's seed and N_STOP, so a line alone says which trial it belongs to.
    pub seed: u64,
    /// N_STOP: the attempts the method had.
    pub n_stop: u32,
    /// `attempt`, `hold` or `summary`.
    pub kind: ResultKind,
    /// The attempt's number in the trial (the summary: the attempts made).
    pub attempt: u32,
    /// Probability of force closure of the attempt (summary: the best).
    pub pfc: f64,
    /// The objective y of the attempt (summary: the best).
    pub y: f64,
    /// Grasps with PFC above the stable threshold so far.
    pub stable_grasps: u32,
    /// Attempts scored so far.
    pub attempts: u32,
    /// The grasp query.
    pub query: [f64; QUERY_DIM],
    /// Hold records: 1/0; summary: counts over the tested grasps.
    pub hold_tests: u32,
    /// Lift tests passed.
    pub lift_passed: u32,
    /// Shake tests passed.
    pub shake_passed: u32,
    /// How far the object moved in the hand during the lift, metres.
    pub lift_displacement: f64,
    /// How far the object moved in the hand during the shake, metres.
    pub shake_displacement: f64,
    /// Per finger: whether it touched, and the contact point.
    pub touched: [bool; 3],
    /// Each finger's contact point (world frame, metres).
    pub contacts: [[f64; 3]; 3],
    /// Per finger: whether it touched the support instead of the object (`touched` is then
    /// false and the contact point is the support's touch); absent when none did.
    #[serde(default, skip_serializing_if = "none_on_support")]
    pub support: [bool; 3],
    /// Hold records: the grasp was drawn at random for calibration, not one of the best.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub sampled: bool,
    /// Hold records: what the fingers did to the object in the squeeze, lift and shake.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold: Option<HoldSteps>,
    /// Hold records: whether the grasp carries the object, once a mass was known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub carry: Option<CarryRating>,
    /// A failed trial: why (the message of the process that could not go on).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

fn none_on_support(support: &[bool; 3]) -> bool {
    !support.iter().any(|&s| s)
}

impl ResultLine {
    /// A line of `kind` for `attempt` of the trial `spec`, every value zero.
    pub fn empty(spec: &crate::spec::TrialSpec, kind: ResultKind, attempt: u32) -> Self {
        Self {
            trial: spec.trial,
            object: spec.object.clone(),
            method: spec.method,
            seed: spec.seed,
            n_stop: spec.attempts,
            kind,
            attempt,
            pfc: 0.0,
            y: 0.0,
            stable_grasps: 0,
            attempts: 0,
            query: [0.0; QUERY_DIM],
            hold_tests: 0,
            lift_passed: 0,
            shake_passed: 0,
            lift_displacement: 0.0,
            shake_displacement: 0.0,
            touched: [false; 3],
            contacts: [[0.0; 3]; 3],
            support: [false; 3],
            sampled: false,
            hold: None,
            carry: None,
            reason: None,
        }
    }

    /// The line of the planner's record `r` of the trial `spec`.
    pub fn of(spec: &crate::spec::TrialSpec, r: &TrialResult) -> Self {
        let kind = ResultKind::try_from(r.kind).unwrap_or(ResultKind::Attempt);
        Self {
            pfc: r.pfc,
            y: r.y,
            stable_grasps: r.stable_grasps,
            attempts: r.attempts,
            query: r.query,
            hold_tests: r.hold_tests,
            lift_passed: r.lift_passed,
            shake_passed: r.shake_passed,
            lift_displacement: r.lift_displacement,
            shake_displacement: r.shake_displacement,
            touched: r.contacts.map(|c| c.valid == 1),
            contacts: r.contacts.map(|c| c.point),
            support: r.contacts.map(|c| c.support == 1),
            hold: (kind == ResultKind::Hold).then_some(r.hold),
            carry: (kind == ResultKind::Hold && r.carry.is_rated()).then_some(r.carry),
            sampled: r.hold_sampled == 1,
            ..Self::empty(spec, kind, r.header.attempt)
        }
    }

    /// A scored grasp attempt.
    pub fn is_attempt(&self) -> bool {
        self.kind == ResultKind::Attempt
    }
    /// The quality a hold test is judged by: its carry rating's PFC where it has one (the
    /// grasp rated against the object's weight), else its PFC.
    pub fn quality(&self) -> f64 {
        self.carry.map_or(self.pfc, |c| c.pfc)
    }

    /// A trial's summary.
    pub fn is_summary(&self) -> bool {
        self.kind == ResultKind::Summary
    }
    /// A trial that could not go on.
    pub fn is_failure(&self) -> bool {
        self.kind == ResultKind::Failed
    }

    /// A hold test that the object did not survive: which step lost it and why, from the
    /// fingers' loads (`None` for other lines and for tests passed).
    pub fn hold_failure(&self) -> Option<String> {
        let hold = self
            .hold
            .as_ref()
            .filter(|_| self.kind == ResultKind::Hold)?;
        if self.lift_passed == 0 {
            Some(format!("lift: {}", hold.lift.failure_reason(&hold.squeeze)))
        } else if self.shake_passed == 0 {
            Some(format!(
                "shake: {}",
                hold.shake.failure_reason(&hold.squeeze)
            ))
        } else {
            None
        }
    }
}

/// The append end of a run's results file.
pub type ResultsFile = JsonLines<ResultLine>;

/// Opens the results file of `folder` for appending (created if missing).
pub fn open(folder: &RunFolder) -> Result<ResultsFile, JsonLinesError> {
    ResultsFile::open(&folder.results())
}

/// Every line of the results file of `folder` (none when the file is missing); a torn last
/// line (a crash mid-write) is skipped, any other bad line is an error naming it.
pub fn read(folder: &RunFolder) -> Result<Vec<ResultLine>, JsonLinesError> {
    ResultsFile::read(&folder.results())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An attempt line of trial 1 (the softball with BO).
    fn line(attempt: u32) -> ResultLine {
        let spec = crate::spec::TrialSpec {
            trial: 1,
            object: "softball".into(),
            method: Method::Bo,
            seed: 2,
            attempts: 60,
            goal: None,
        };
        ResultLine {
            pfc: 0.5,
            y: 0.5,
            attempts: attempt,
            touched: [true, false, true],
            contacts: [[0.0, 0.0, 0.05]; 3],
            ..ResultLine::empty(&spec, ResultKind::Attempt, attempt)
        }
    }

    #[test]
    fn lines_read_back_as_written() {
        let dir = tempfile::tempdir().unwrap();
        let folder = RunFolder::new(dir.path());
        let mut file = open(&folder).unwrap();
        let summary = ResultLine {
            kind: ResultKind::Summary,
            ..line(2)
        };
        file.append(&line(1)).unwrap();
        file.append(&summary).unwrap();
        let back = read(&folder).unwrap();
        assert_eq!(back, vec![line(1), summary]);
        assert!(back[0].is_attempt() && back[1].is_summary());
    }
}
