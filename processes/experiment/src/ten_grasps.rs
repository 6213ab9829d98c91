//! The attempts-to-N-grasps study: per run, the attempt at which the N-th grasp with PFC above
//! the threshold was found (every attempt counts, pre-exploration included); per object and
//! method, the mean and spread over the runs; per object, a plot of the grasps found against
//! the attempt.

use std::fmt::Write as _;

use glance_report::grasp_curves::GraspCurves;
use glance_trials::{ResultLine, TrialSpec};
use shared_types::Method;

use crate::config::TenGraspsSection;
use crate::table::mean_std;

/// One run of the study.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The trial of the run.
    pub trial: u32,
    /// Its object.
    pub object: String,
    /// Its method.
    pub method: Method,
    /// The attempt of the N-th good grasp; none when the cap came first.
    pub needed: Option<u32>,
    /// The attempts it made.
    pub attempts: u32,
    /// Good grasps found up to each attempt.
    pub curve: Vec<(u32, u32)>,
}

/// The run of `spec` from its result lines.
pub fn run_of(lines: &[ResultLine], spec: &TrialSpec, study: &TenGraspsSection) -> Run {
    let mut found = 0;
    let mut needed = None;
    let mut curve = Vec::new();
    for l in lines
        .iter()
        .filter(|l| l.trial == spec.trial && l.is_attempt())
    {
        found += u32::from(l.pfc > study.pfc);
        curve.push((l.attempt, found));
        if found >= study.grasps && needed.is_none() {
            needed = Some(l.attempt);
        }
    }
    Run {
        trial: spec.trial,
        object: spec.object.clone(),
        method: spec.method,
        needed,
        attempts: curve.last().map_or(0, |c| c.0),
        curve,
    }
}

/// One method's line of the study's table.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodRow {
    /// The method.
    pub method: Method,
    /// Its runs.
    pub runs: usize,
    /// Runs that found N grasps.
    pub reached: usize,
    /// Over the runs that reached N grasps.
    pub needed: (f64, f64),
    /// Over all runs, a run that did not reach N counting as the cap (a lower bound).
    pub needed_capped: (f64, f64),
}

/// One row per method of `methods` for the runs on `object`, runs short of N counted as `cap`.
pub fn rows(object: &str, methods: &[Method], runs: &[Run], cap: u32) -> Vec<MethodRow> {
    methods
        .iter()
        .map(|m| {
            let mine: Vec<&Run> = runs
                .iter()
                .filter(|r| r.method == *m && r.object == object)
                .collect();
            let reached: Vec<f64> = mine
                .iter()
                .filter_map(|r| r.needed)
                .map(f64::from)
                .collect();
            let capped: Vec<f64> = mine
                .iter()
                .map(|r| f64::from(r.needed.unwrap_or(cap)))
                .collect();
            MethodRow {
                method: *m,
                runs: mine.len(),
                reached: reached.len(),
                needed: mean_std(&reached),
                needed_capped: mean_std(&capped),
            }
        })
        .collect()
}

/// The table of `object` as Markdown.
pub fn markdown(study: &TenGraspsSection, object: &str, rows: &[MethodRow]) -> String {
    let mut out = format!(
        "Attempts to find {} grasps with PFC > {} on the {} (cap {} attempts).\n\n\
         | method | runs | reached | attempts (mean, std) of those that reached | attempts with the cap for the rest (mean, std) |\n\
         |---|---:|---:|---:|---:|\n",
        study.grasps, study.pfc, object, study.cap
    );
    for r in rows {
        let reached = if r.reached > 0 {
            format!("{:.1} ({:.1})", r.needed.0, r.needed.1)
        } else {
            "–".into()
        };
        let _ = writeln!(
            out,
            "| {} | {} | {} | {reached} | ≥ {:.1} ({:.1}) |",
            r.method, r.runs, r.reached, r.needed_capped.0, r.needed_capped.1
        );
    }
    out
}

/// One line per run.
pub fn csv(runs: &[Run]) -> String {
    let mut out = String::from("trial,object,method,attempts,needed\n");
    for r in runs {
        let needed = r.needed.map_or_else(String::new, |n| n.to_string());
        let _ = writeln!(
            out,
            "{},{},{},{},{needed}",
            r.trial, r.object, r.method, r.attempts
        );
    }
    out
}

/// The plot of `object`: grasps found against the attempt, a line per run.
pub fn curves(study: &TenGraspsSection, object: &str, runs: &[Run]) -> GraspCurves {
    GraspCurves {
        object: object.to_owned(),
        pfc: study.pfc,
        grasps: study.grasps,
        cap: study.cap,
        runs: runs
            .iter()
            .filter(|r| r.object == object)
            .map(|r| (r.method, r.curve.clone()))
            .collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_the_attempt_of_the_nth_good_grasp() {
        let study = TenGraspsSection {
            objects: vec!["chips_can".into()],
            methods: None,
            runs: 2,
            cap: 10,
            grasps: 2,
            pfc: 0.8,
        };
        let spec = |trial| TrialSpec {
            trial,
            object: "chips_can".into(),
            method: Method::Bo,
            seed: 1,
            attempts: 10,
            goal: None,
        };
        let attempt = |trial, attempt, pfc| ResultLine {
            pfc,
            ..ResultLine::empty(&spec(trial), shared_types::ResultKind::Attempt, attempt)
        };
        let lines = vec![
            attempt(1, 1, 0.9),
            attempt(1, 2, 0.8),
            attempt(1, 3, 0.95),
            attempt(1, 4, 1.0),
            attempt(2, 1, 0.1),
        ];
        let a = run_of(&lines, &spec(1), &study);
        assert_eq!(a.needed, Some(3), "0.8 itself is not above the threshold");
        assert_eq!(a.curve, vec![(1, 1), (2, 1), (3, 2), (4, 3)]);
        let b = run_of(&lines, &spec(2), &study);
        assert_eq!(b.needed, None);
        let rows = rows("chips_can", &[Method::Bo], &[a, b], study.cap);
        assert_eq!((rows[0].runs, rows[0].reached), (2, 1));
        assert_eq!(rows[0].needed.0, 3.0);
        assert_eq!(rows[0].needed_capped.0, 6.5);
    }
}
