//! The paper's Table I from the experiment's trials: per object and method the best PFC
//! (mean, std), the stable grasps (total, mean and std per trial), the GPIS evolution
//! (Hausdorff improvement and variance drop, percent), and the lift and shake success rates of
//! the tested stable grasps; then, per object, bootstrap 95 % intervals of the two means and a
//! Mann-Whitney U test of BO against the baseline. Written as Markdown and CSV.

use std::fmt::Write as _;

use glance_trials::TrialSummary;
use shared_types::Method;

use crate::stats::{Interval, RankTest, bootstrap_mean, mann_whitney};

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
    /// Drop of the mean surface variance, percent (mean over the trials that have it).
    pub variance_drop_pct: Option<f64>,
    /// Passed over tested, percent; none when no grasp was tested.
    pub lift_pct: Option<f64>,
    /// Shake tests passed over tested, percent.
    pub shake_pct: Option<f64>,
    /// Grasps tested with lift and shake.
    pub hold_tests: u32,
    /// Bootstrap 95 % interval of the mean best PFC (seeded with the cell's first trial seed).
    pub best_pfc_ci: Option<Interval>,
    /// Bootstrap 95 % interval of the mean stable grasps per trial.
    pub stable_ci: Option<Interval>,
}

fn mean_of(values: impl Iterator<Item = f64>) -> Option<f64> {
    let v: Vec<f64> = values.collect();
    (!v.is_empty()).then(|| mean_std(&v).0)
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
            variance_drop_pct: mean_of(
                trials
                    .iter()
                    .filter_map(|t| t.shape.map(|s| s.variance_drop_pct)),
            ),
            lift_pct: rate(trials.iter().map(|t| t.lift_passed).sum()),
            shake_pct: rate(trials.iter().map(|t| t.shake_passed).sum()),
            hold_tests: tests,
            best_pfc_ci: bootstrap_mean(&best, seed),
            stable_ci: bootstrap_mean(&stable, seed),
        })
    }
}

/// One object: BO and the baseline side by side.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The object.
    pub object: String,
    /// BO's cell.
    pub bo: Option<Cell>,
    /// The baseline's cell.
    pub baseline: Option<Cell>,
    /// BO's best PFC per trial against the baseline's (U test).
    pub best_pfc_test: Option<RankTest>,
    /// BO's stable grasps per trial against the baseline's.
    pub stable_test: Option<RankTest>,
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
            let (bo, baseline) = (of(Method::Bo), of(Method::Baseline));
            let test = |value: fn(&TrialSummary) -> f64| {
                let values = |of: &[&TrialSummary]| of.iter().map(|t| value(t)).collect::<Vec<_>>();
                mann_whitney(&values(&bo), &values(&baseline))
            };
            Row {
                object: object.clone(),
                best_pfc_test: test(|t| t.best_pfc),
                stable_test: test(|t| f64::from(t.stable_grasps)),
                bo: Cell::of(&bo),
                baseline: Cell::of(&baseline),
            }
        })
        .collect()
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "–".into(), |v| format!("{v:.digits$}"))
}

/// The table in the paper's layout.
pub fn markdown(rows: &[Row]) -> String {
    let mut out = String::from(
        "| object | best PFC BO (std) | best PFC baseline (std) | GPIS evolution BO [%] (Hausdorff, variance) \
         | GPIS evolution baseline [%] | stable grasps BO total (mean, std) | stable grasps baseline total (mean, std) \
         | lifting % BO | lifting % baseline | shaking % BO | shaking % baseline | trials BO / baseline |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    let pfc = |c: &Option<Cell>| {
        c.as_ref().map_or_else(
            || "–".into(),
            |c| format!("{:.2} ({:.2})", c.best_pfc.0, c.best_pfc.1),
        )
    };
    let gpis = |c: &Option<Cell>| {
        c.as_ref().map_or_else(
            || "–".into(),
            |c| {
                format!(
                    "{}, {}",
                    opt(c.hausdorff_improvement_pct, 1),
                    opt(c.variance_drop_pct, 1)
                )
            },
        )
    };
    let stable = |c: &Option<Cell>| {
        c.as_ref().map_or_else(
            || "–".into(),
            |c| format!("{} ({:.1}, {:.1})", c.stable_total, c.stable.0, c.stable.1),
        )
    };
    let rate = |c: &Option<Cell>, lift: bool| {
        c.as_ref().map_or_else(
            || "–".into(),
            |c| opt(if lift { c.lift_pct } else { c.shake_pct }, 1),
        )
    };
    let n = |c: &Option<Cell>| c.as_ref().map_or(0, |c| c.trials);
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} / {} |",
            r.object,
            pfc(&r.bo),
            pfc(&r.baseline),
            gpis(&r.bo),
            gpis(&r.baseline),
            stable(&r.bo),
            stable(&r.baseline),
            rate(&r.bo, true),
            rate(&r.baseline, true),
            rate(&r.bo, false),
            rate(&r.baseline, false),
            n(&r.bo),
            n(&r.baseline),
        );
    }
    out.push_str(&statistics(rows));
    out
}

fn interval(ci: Option<Interval>, digits: usize) -> String {
    ci.map_or_else(
        || "–".into(),
        |ci| format!("[{:.digits$}, {:.digits$}]", ci.lo, ci.hi),
    )
}

fn p_value(test: Option<RankTest>) -> String {
    test.map_or_else(|| "–".into(), |t| format!("{:.2e}", t.p))
}

/// Per object: the bootstrap 95 % intervals of the means and the U test's two-sided p of BO
/// against the baseline.
fn statistics(rows: &[Row]) -> String {
    let mut out = String::from(
        "\nBootstrap 95 % intervals of the means over trials, and the two-sided p of a \
         Mann-Whitney U test of BO's per-trial values against the baseline's:\n\n\
         | object | best PFC BO | best PFC baseline | p (best PFC) | stable grasps per trial BO \
         | stable grasps per trial baseline | p (stable grasps) |\n\
         |---|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let ci = |c: &Option<Cell>, best: bool, digits| {
            let ci = c
                .as_ref()
                .and_then(|c| if best { c.best_pfc_ci } else { c.stable_ci });
            interval(ci, digits)
        };
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} |",
            r.object,
            ci(&r.bo, true, 2),
            ci(&r.baseline, true, 2),
            p_value(r.best_pfc_test),
            ci(&r.bo, false, 1),
            ci(&r.baseline, false, 1),
            p_value(r.stable_test),
        );
    }
    out
}

/// The table as CSV, one line per object and method.
pub fn csv(rows: &[Row]) -> String {
    let mut out = String::from(
        "object,method,trials,best_pfc_mean,best_pfc_std,stable_total,stable_mean,stable_std,\
         hausdorff_improvement_pct,variance_drop_pct,hold_tests,lift_pct,shake_pct,\
         best_pfc_ci_lo,best_pfc_ci_hi,stable_ci_lo,stable_ci_hi,p_best_pfc_vs_baseline,\
         p_stable_vs_baseline\n",
    );
    for r in rows {
        for (method, cell) in [("bo", &r.bo), ("baseline", &r.baseline)] {
            let Some(c) = cell else { continue };
            let num = |v: Option<f64>| v.map_or_else(String::new, |v| format!("{v:.4}"));
            let p = |t: Option<RankTest>| {
                let t = t.filter(|_| method == "bo");
                t.map_or_else(String::new, |t| format!("{:.4e}", t.p))
            };
            let _ = writeln!(
                out,
                "{},{method},{},{:.4},{:.4},{},{:.3},{:.3},{},{},{},{},{},{},{},{},{},{},{}",
                r.object,
                c.trials,
                c.best_pfc.0,
                c.best_pfc.1,
                c.stable_total,
                c.stable.0,
                c.stable.1,
                c.hausdorff_improvement_pct
                    .map_or_else(String::new, |v| format!("{v:.2}")),
                c.variance_drop_pct
                    .map_or_else(String::new, |v| format!("{v:.2}")),
                c.hold_tests,
                c.lift_pct.map_or_else(String::new, |v| format!("{v:.2}")),
                c.shake_pct.map_or_else(String::new, |v| format!("{v:.2}")),
                num(c.best_pfc_ci.map(|ci| ci.lo)),
                num(c.best_pfc_ci.map(|ci| ci.hi)),
                num(c.stable_ci.map(|ci| ci.lo)),
                num(c.stable_ci.map(|ci| ci.hi)),
                p(r.best_pfc_test),
                p(r.stable_test),
            );
        }
    }
    out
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
        let bo = rows[0].bo.as_ref().unwrap();
        assert_eq!(bo.trials, 2);
        assert!((bo.best_pfc.0 - 0.75).abs() < 1e-12);
        assert!((bo.best_pfc.1 - 0.5f64.sqrt() * 0.5).abs() < 1e-12);
        assert_eq!(bo.stable_total, 6);
        assert_eq!(bo.lift_pct, Some(75.0));
        assert_eq!(rows[0].baseline.as_ref().unwrap().lift_pct, None);
        assert!(rows[1].bo.is_none() && rows[1].baseline.is_none());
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
        let test = rows[0].best_pfc_test.unwrap();
        assert_eq!(test.u, 2.0);
        assert!(test.z > 0.0 && test.p > 0.0 && test.p <= 1.0, "{test:?}");
        assert!(rows[1].best_pfc_test.is_none(), "no trials, no test");
        let ci = bo.best_pfc_ci.unwrap();
        assert!(0.5 <= ci.lo && ci.hi <= 1.0, "{ci:?}");
        assert!(
            md.contains("| softball | [0.50, 1.00] | [0.20, 0.20] |"),
            "{md}"
        );
        let header = csv.lines().next().unwrap();
        assert!(
            header.ends_with(",p_best_pfc_vs_baseline,p_stable_vs_baseline"),
            "{header}"
        );
        let (bo_line, baseline_line) = (csv.lines().nth(1).unwrap(), csv.lines().nth(2).unwrap());
        assert!(
            !bo_line.ends_with(",,"),
            "BO's line has the p-values: {bo_line}"
        );
        assert!(baseline_line.ends_with(",,"), "{baseline_line}");
    }
}
