//! The paper's Table I from the experiment's trials: per object and method the best PFC
//! (mean, std), the stable grasps (total, mean and std per trial), the GPIS evolution
//! (Hausdorff improvement and variance drop, percent), and the lift and shake success rates of
//! the tested stable grasps; then, per object and method, bootstrap 95 % intervals of the two
//! means and a Mann-Whitney U test of BO against each other method. The paper's layout holds
//! BO and its baseline; further baselines get a table of the same columns. Beside the
//! paper's columns, the carry rating of the tested grasps: whether they carry the object's
//! measured weight with forces the hand makes. Written as Markdown and CSV (`written`).

mod written;

use glance_trials::TrialSummary;
use glance_trials::summary::Accuracy;
use shared_types::Method;

use crate::stats::{Interval, RankTest, bootstrap_mean, mann_whitney};

pub use written::{csv, markdown};

/// Mean and sample standard deviation (0 for fewer than two values).
pub fn mean_std(values: &[f64]) -> (f64, f64) {
    if values.is_empty() {
        return (0.0, 0.0);
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    if values.len() < 2 {
        return (mean, 0.0);
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, var.sqrt())
}

/// The median of `sorted`, in ascending order (none when empty).
fn median(sorted: &[f64]) -> Option<f64> {
    let n = sorted.len();
    (n > 0).then(|| (sorted[(n - 1) / 2] + sorted[n / 2]) / 2.0)
}

/// One object and method.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// Trials.
    pub trials: usize,
    /// Best PFC, mean and std over the trials.
    pub best_pfc: (f64, f64),
    /// Stable grasps over all trials.
    pub stable_total: u32,
    /// Stable grasps per trial, mean and std.
    pub stable: (f64, f64),
    /// Mean over the trials that have them, percent.
    pub hausdorff_improvement_pct: Option<f64>,
    /// F-score at 5 mm after the first and the last attempt, percent (means over the trials
    /// with a true surface).
    pub fscore_5mm_pct: Option<(f64, f64)>,
    /// Chamfer distance after the first and the last attempt, millimetres (means).
    pub chamfer_mm: Option<(f64, f64)>,
    /// Drop of the mean surface variance, percent (mean over the trials that have it).
    pub variance_drop_pct: Option<f64>,
    /// Passed over tested, percent; none when no grasp was tested.
    pub lift_pct: Option<f64>,
    /// Shake tests passed over tested, percent.
    pub shake_pct: Option<f64>,
    /// Grasps tested with lift and shake.
    pub hold_tests: u32,
    /// The tested grasps' carry PFC, mean and std over those rated (none when none was).
    pub carry_pfc: Option<(f64, f64)>,
    /// The median load margin of the rated tested grasps (1 or more: they carry the load).
    pub carry_margin: Option<f64>,
    /// Bootstrap 95 % interval of the mean best PFC (seeded with the cell's first trial seed).
    pub best_pfc_ci: Option<Interval>,
    /// Bootstrap 95 % interval of the mean stable grasps per trial.
    pub stable_ci: Option<Interval>,
}

fn mean_of(values: impl Iterator<Item = f64>) -> Option<f64> {
    let v: Vec<f64> = values.collect();
    (!v.is_empty()).then(|| mean_std(&v).0)
}

/// The means over `trials` of one accuracy figure after the first and the last attempt.
fn first_last(trials: &[&TrialSummary], figure: fn(&Accuracy) -> f64) -> Option<(f64, f64)> {
    let pairs: Vec<(f64, f64)> = trials
        .iter()
        .filter_map(|t| t.shape)
        .filter_map(|s| Some((figure(&s.accuracy_first?), figure(&s.accuracy_last?))))
        .collect();
    let first = mean_of(pairs.iter().map(|p| p.0))?;
    Some((first, mean_of(pairs.iter().map(|p| p.1))?))
}

impl Cell {
    /// The cell of `trials`; none without trials.
    pub fn of(trials: &[&TrialSummary]) -> Option<Self> {
        if trials.is_empty() {
            return None;
        }
        let best: Vec<f64> = trials.iter().map(|t| t.best_pfc).collect();
        let stable: Vec<f64> = trials.iter().map(|t| f64::from(t.stable_grasps)).collect();
        let seed = trials.iter().map(|t| t.seed).min().unwrap_or(0);
        let tests: u32 = trials.iter().map(|t| t.hold_tests).sum();
        let rate = |passed: u32| (tests > 0).then(|| 100.0 * f64::from(passed) / f64::from(tests));
        let carry: Vec<_> = trials.iter().flat_map(|t| &t.carry).collect();
        let carry_pfc: Vec<f64> = carry.iter().map(|c| c.pfc).collect();
        let mut margins: Vec<f64> = carry.iter().map(|c| c.margin).collect();
        margins.sort_by(f64::total_cmp);
        Some(Self {
            trials: trials.len(),
            best_pfc: mean_std(&best),
            stable_total: trials.iter().map(|t| t.stable_grasps).sum(),
            stable: mean_std(&stable),
            hausdorff_improvement_pct: mean_of(
                trials
                    .iter()
                    .filter_map(|t| t.shape.and_then(|s| s.hausdorff_improvement_pct)),
            ),
            fscore_5mm_pct: first_last(trials, |a| 100.0 * a.fscore_5mm),
            chamfer_mm: first_last(trials, |a| 1000.0 * a.chamfer_m),
            variance_drop_pct: mean_of(
                trials
                    .iter()
                    .filter_map(|t| t.shape.map(|s| s.variance_drop_pct)),
            ),
            lift_pct: rate(trials.iter().map(|t| t.lift_passed).sum()),
            shake_pct: rate(trials.iter().map(|t| t.shake_passed).sum()),
            hold_tests: tests,
            carry_pfc: (!carry_pfc.is_empty()).then(|| mean_std(&carry_pfc)),
            carry_margin: median(&margins),
            best_pfc_ci: bootstrap_mean(&best, seed),
            stable_ci: bootstrap_mean(&stable, seed),
        })
    }
}

/// BO's per-trial values against another method's (U tests).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// The method BO is compared with.
    pub against: Method,
    /// Best PFC per trial.
    pub best_pfc: Option<RankTest>,
    /// Stable grasps per trial.
    pub stable: Option<RankTest>,
}

/// One object: every method with trials, and BO against each of the others.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The object.
    pub object: String,
    /// The cells of the methods with trials, in [`Method::ALL`] order.
    pub cells: Vec<(Method, Cell)>,
    /// BO against each other method with trials (none without BO trials).
    pub tests: Vec<Comparison>,
}

impl Row {
    /// The cell of `method`, if it has trials.
    pub fn cell(&self, method: Method) -> Option<&Cell> {
        self.cells
            .iter()
            .find(|(m, _)| *m == method)
            .map(|(_, c)| c)
    }

    /// BO against `method`.
    pub fn test(&self, method: Method) -> Option<&Comparison> {
        self.tests.iter().find(|t| t.against == method)
    }
}

/// The rows, in the order of `objects`.
pub fn rows(objects: &[String], trials: &[TrialSummary]) -> Vec<Row> {
    objects
        .iter()
        .map(|object| {
            let of = |method: Method| -> Vec<&TrialSummary> {
                trials
                    .iter()
                    .filter(|t| &t.object == object && t.method == method)
                    .collect()
            };
            let bo = of(Method::Bo);
            let test = |other: &[&TrialSummary], value: fn(&TrialSummary) -> f64| {
                let values = |of: &[&TrialSummary]| of.iter().map(|t| value(t)).collect::<Vec<_>>();
                mann_whitney(&values(&bo), &values(other))
            };
            let cells: Vec<(Method, Cell)> = Method::ALL
                .iter()
                .filter_map(|&m| Cell::of(&of(m)).map(|c| (m, c)))
                .collect();
            let tests = cells
                .iter()
                .filter(|(m, _)| *m != Method::Bo && !bo.is_empty())
                .map(|&(against, _)| {
                    let other = of(against);
                    Comparison {
                        against,
                        best_pfc: test(&other, |t| t.best_pfc),
                        stable: test(&other, |t| f64::from(t.stable_grasps)),
                    }
                })
                .collect();
            Row {
                object: object.clone(),
                cells,
                tests,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trial(method: Method, best: f64, stable: u32, tests: u32, lifted: u32) -> TrialSummary {
        TrialSummary {
            trial: 1,
            object: "softball".into(),
            method,
            seed: 1,
            n_stop: 60,
            attempts: 60,
            best_pfc: best,
            best_y: best,
            stable_grasps: stable,
            hold_tests: tests,
            lift_passed: lifted,
            shake_passed: 0,
            shape: None,
            hold_failures: Vec::new(),
            carry: Vec::new(),
        }
    }

    fn rated(pfc: f64, margin: f64) -> shared_types::CarryRating {
        shared_types::CarryRating {
            mass_kg: 0.9,
            pfc,
            margin,
        }
    }

    #[test]
    fn cells_average_over_trials_and_rate_over_tested_grasps() {
        let trials = [
            trial(Method::Bo, 1.0, 4, 3, 3),
            trial(Method::Bo, 0.5, 2, 1, 0),
            trial(Method::Baseline, 0.2, 0, 0, 0),
        ];
        let rows = rows(&["softball".into(), "book".into()], &trials);
        let bo = rows[0].cell(Method::Bo).unwrap();
        assert_eq!(bo.trials, 2);
        assert!((bo.best_pfc.0 - 0.75).abs() < 1e-12);
        assert!((bo.best_pfc.1 - 0.5f64.sqrt() * 0.5).abs() < 1e-12);
        assert_eq!(bo.stable_total, 6);
        assert_eq!(bo.lift_pct, Some(75.0));
        assert_eq!(rows[0].cell(Method::Baseline).unwrap().lift_pct, None);
        assert!(rows[1].cells.is_empty() && rows[1].tests.is_empty());
        let md = markdown(&rows);
        assert!(
            md.contains("| softball | 0.75 (0.35) | 0.20 (0.00) |"),
            "{md}"
        );
        assert!(md.contains("| book | – |"), "{md}");
        let csv = csv(&rows);
        assert_eq!(csv.lines().count(), 3, "{csv}");
        assert!(csv.contains("softball,bo,2,0.7500,"), "{csv}");

        // BO's two best PFCs both beat the baseline's one: U = 2 of 2 pairs.
        let test = rows[0].test(Method::Baseline).unwrap().best_pfc.unwrap();
        assert_eq!(test.u, 2.0);
        assert!(test.z > 0.0 && test.p > 0.0 && test.p <= 1.0, "{test:?}");
        assert!(
            rows[0].test(Method::Bo).is_none(),
            "BO is not tested against itself"
        );
        let ci = bo.best_pfc_ci.unwrap();
        assert!(0.5 <= ci.lo && ci.hi <= 1.0, "{ci:?}");
        assert!(md.contains("| softball | bo | [0.50, 1.00] | – |"), "{md}");
        assert!(
            md.contains("| softball | baseline | [0.20, 0.20] | "),
            "{md}"
        );
        assert!(!md.contains("further baselines"), "{md}");
        let header = csv.lines().next().unwrap();
        assert!(
            header.ends_with(",p_best_pfc_bo_vs_method,p_stable_bo_vs_method"),
            "{header}"
        );
        let (bo_line, baseline_line) = (csv.lines().nth(1).unwrap(), csv.lines().nth(2).unwrap());
        assert!(
            bo_line.ends_with(",,"),
            "BO has no test against itself: {bo_line}"
        );
        assert!(
            !baseline_line.ends_with(",,"),
            "the baseline's line has BO's tests against it: {baseline_line}"
        );
    }

    #[test]
    fn further_baselines_get_their_own_rows_and_bo_is_tested_against_each() {
        let trials = [
            trial(Method::Bo, 0.9, 5, 0, 0),
            trial(Method::Bo, 0.8, 4, 0, 0),
            trial(Method::Baseline, 0.3, 1, 0, 0),
            trial(Method::Antipodal, 0.6, 2, 0, 0),
            trial(Method::Antipodal, 0.95, 6, 0, 0),
        ];
        let rows = rows(&["softball".into()], &trials);
        let against: Vec<Method> = rows[0].tests.iter().map(|t| t.against).collect();
        assert_eq!(against, [Method::Baseline, Method::Antipodal]);
        let antipodal = rows[0].test(Method::Antipodal).unwrap().stable.unwrap();
        // BO's 5 and 4 against 2 and 6: two of four pairs won.
        assert_eq!(antipodal.u, 2.0);
        let md = markdown(&rows);
        assert!(
            md.contains("| softball | antipodal | 0.77 (0.25) |"),
            "{md}"
        );
        assert!(
            md.contains("| softball | antipodal | [0.60, 0.95] |"),
            "{md}"
        );
        let csv = csv(&rows);
        assert_eq!(csv.lines().count(), 4, "{csv}");
        assert!(csv.contains("softball,antipodal,2,"), "{csv}");
    }

    #[test]
    fn the_carry_rating_of_the_tested_grasps_stands_beside_the_hold_rates() {
        let mut tested = trial(Method::Bo, 1.0, 4, 3, 3);
        tested.carry = vec![rated(0.2, 0.5), rated(0.6, 1.5), rated(1.0, 2.0)];
        let trials = [
            tested,
            trial(Method::Bo, 0.5, 2, 0, 0),
            trial(Method::Baseline, 0.2, 1, 1, 1),
        ];
        let rows = rows(&["softball".into()], &trials);
        let bo = rows[0].cell(Method::Bo).unwrap();
        let (mean, sd) = bo.carry_pfc.unwrap();
        assert!(
            (mean - 0.6).abs() < 1e-12 && (sd - 0.4).abs() < 1e-12,
            "{mean} {sd}"
        );
        assert_eq!(bo.carry_margin, Some(1.5));
        let baseline = rows[0].cell(Method::Baseline).unwrap();
        assert_eq!((baseline.carry_pfc, baseline.carry_margin), (None, None));
        let md = markdown(&rows);
        assert!(md.contains("| 0.60 (0.40; 1.50) | – | 2 / 1 |"), "{md}");
        let csv = csv(&rows);
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
        let bo_line: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
        assert_eq!(bo_line.len(), header.len(), "{csv}");
        assert_eq!(bo_line[column("carry_pfc_mean")], "0.6000");
        assert_eq!(bo_line[column("carry_margin_median")], "1.5000");
        let baseline_line: Vec<&str> = csv.lines().nth(2).unwrap().split(',').collect();
        assert_eq!(baseline_line[column("carry_pfc_mean")], "");
    }
}
