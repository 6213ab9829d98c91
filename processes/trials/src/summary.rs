//! What a trial leaves: its summary (from its summary line) or its failure.

use serde::Serialize;
use shared_types::{CarryRating, Method, ResultKind};

use crate::results::ResultLine;

/// One finished trial, as `summary.json` lists it.
#[derive(Debug, Clone, Serialize)]
pub struct TrialSummary {
    /// The trial's number.
    pub trial: u32,
    /// The object explored.
    pub object: String,
    /// The method that chose the grasps.
    pub method: Method,
    /// The trial's seed.
    pub seed: u64,
    /// N_STOP: the attempts the method had.
    pub n_stop: u32,
    /// Attempts scored.
    pub attempts: u32,
    /// The best PFC found.
    pub best_pfc: f64,
    /// The best objective y found.
    pub best_y: f64,
    /// Grasps with PFC above the stable threshold.
    pub stable_grasps: u32,
    /// Stable grasps tested with lift and shake, and how many passed each.
    pub hold_tests: u32,
    /// Lift tests passed.
    pub lift_passed: u32,
    /// Shake tests passed.
    pub shake_passed: u32,
    /// How the shape model changed from the first to the last attempt (the report fills it).
    pub shape: Option<Evolution>,
    /// Each failed hold test: its attempt, the step that lost the object and why (the
    /// report fills it from the hold lines).
    pub hold_failures: Vec<String>,
    /// The carry ratings of the tested best grasps, where the trial rated them (the report
    /// fills it from the hold lines).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub carry: Vec<CarryRating>,
}

impl TrialSummary {
    /// Fills what the trial's hold lines among `lines` say: each failed test's step and cause,
    /// and the carry ratings of the best grasps tested (the calibration's sampled grasps are
    /// not the method's, so Table I leaves them out as it does from the hold rates).
    pub fn add_holds(&mut self, lines: &[ResultLine]) {
        let trial = self.trial;
        let holds = || {
            lines
                .iter()
                .filter(move |l| l.trial == trial && l.kind == ResultKind::Hold)
        };
        self.hold_failures = holds()
            .filter_map(|l| Some(format!("attempt {}: {}", l.attempt, l.hold_failure()?)))
            .collect();
        self.carry = holds()
            .filter(|l| !l.sampled)
            .filter_map(|l| l.carry)
            .collect();
    }
}

impl From<&ResultLine> for TrialSummary {
    /// The summary a trial's `summary` line holds.
    fn from(line: &ResultLine) -> Self {
        Self {
            trial: line.trial,
            object: line.object.clone(),
            method: line.method,
            seed: line.seed,
            n_stop: line.n_stop,
            attempts: line.attempts,
            best_pfc: line.pfc,
            best_y: line.y,
            stable_grasps: line.stable_grasps,
            hold_tests: line.hold_tests,
            lift_passed: line.lift_passed,
            shake_passed: line.shake_passed,
            shape: None,
            hold_failures: Vec::new(),
            carry: Vec::new(),
        }
    }
}

/// A trial that could not go on, and why.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialFailure {
    /// The trial's number.
    pub trial: u32,
    /// The object.
    pub object: String,
    /// The method.
    pub method: Method,
    /// Why it could not go on.
    pub reason: String,
}

impl std::fmt::Display for TrialFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "trial {} ({}, {}) failed: {}",
            self.trial, self.object, self.method, self.reason
        )
    }
}

/// How close one model is to the true surface: the field's metrics beside the worst point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Accuracy {
    /// Symmetric Hausdorff distance, metres.
    pub hausdorff_m: f64,
    /// Chamfer distance (mean of the two directed mean distances), metres.
    pub chamfer_m: f64,
    /// F-score at 2 mm, 0 to 1.
    pub fscore_2mm: f64,
    /// F-score at 5 mm, 0 to 1.
    pub fscore_5mm: f64,
    /// F-score at 10 mm, 0 to 1.
    pub fscore_10mm: f64,
}

/// The paper's GPIS evolution of one trial: first and last attempt compared.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Evolution {
    /// The attempt of the first snapshot.
    pub first_attempt: u32,
    /// The attempt of the last snapshot.
    pub last_attempt: u32,
    /// Hausdorff distance to the true surface, metres (none without a true mesh).
    pub hausdorff_first_m: Option<f64>,
    /// Hausdorff distance after the last attempt, metres.
    pub hausdorff_last_m: Option<f64>,
    /// (first - last) / first, percent: positive when touch brought the model closer.
    pub hausdorff_improvement_pct: Option<f64>,
    /// Against the true surface after the first attempt (none without a true mesh).
    pub accuracy_first: Option<Accuracy>,
    /// Against the true surface after the last attempt.
    pub accuracy_last: Option<Accuracy>,
    /// Mean surface variance after the first attempt.
    pub mean_variance_first: f64,
    /// Mean surface variance after the last attempt.
    pub mean_variance_last: f64,
    /// (first - last) / first, percent.
    pub variance_drop_pct: f64,
}

fn percent_drop(first: f64, last: f64) -> f64 {
    if first > 0.0 {
        100.0 * (first - last) / first
    } else {
        0.0
    }
}

impl Evolution {
    /// From the (first, last) attempt, accuracy against the truth and mean surface variance.
    pub fn new(
        attempts: (u32, u32),
        accuracy: (Option<Accuracy>, Option<Accuracy>),
        mean_variance: (f64, f64),
    ) -> Self {
        let (a0, a1) = accuracy;
        let (h0, h1) = (a0.map(|a| a.hausdorff_m), a1.map(|a| a.hausdorff_m));
        let (v0, v1) = mean_variance;
        Self {
            first_attempt: attempts.0,
            last_attempt: attempts.1,
            hausdorff_first_m: h0,
            hausdorff_last_m: h1,
            hausdorff_improvement_pct: h0.zip(h1).map(|(a, b)| percent_drop(a, b)),
            accuracy_first: a0,
            accuracy_last: a1,
            mean_variance_first: v0,
            mean_variance_last: v1,
            variance_drop_pct: percent_drop(v0, v1),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentages_fall_when_the_model_improves() {
        assert_eq!(percent_drop(10.0, 4.0), 60.0);
        assert_eq!(percent_drop(0.0, 4.0), 0.0);
        assert!(percent_drop(2.0, 3.0) < 0.0);
    }

    #[test]
    fn an_evolution_without_a_true_mesh_has_no_hausdorff_improvement() {
        let last = Accuracy {
            hausdorff_m: 0.01,
            chamfer_m: 0.002,
            fscore_2mm: 0.5,
            fscore_5mm: 0.9,
            fscore_10mm: 1.0,
        };
        let e = Evolution::new((1, 9), (None, Some(last)), (2.0, 1.0));
        assert_eq!(e.hausdorff_improvement_pct, None);
        assert_eq!(e.variance_drop_pct, 50.0);
    }
}
