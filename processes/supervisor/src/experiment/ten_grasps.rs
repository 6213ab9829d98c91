//! The attempts-to-N-grasps study: per run, the attempt at which the N-th grasp with PFC above
//! the threshold was found (every attempt counts, pre-exploration included); per method, the
//! mean and spread over the runs; a plot of the grasps found against the attempt.

use std::fmt::Write as _;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::table::mean_std;
use crate::config::TenGraspsSection;
use crate::report::plots::Figure;
use crate::results::ResultLine;
use crate::trials::TrialSpec;

/// One run of the study.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    pub trial: u32,
    pub method: String,
    /// The attempt of the N-th good grasp; none when the cap came first.
    pub needed: Option<u32>,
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
        method: spec.method.clone(),
        needed,
        attempts: curve.last().map_or(0, |c| c.0),
        curve,
    }
}

/// One method's line of the study's table.
#[derive(Debug, Clone, PartialEq)]
pub struct MethodRow {
    pub method: String,
    pub runs: usize,
    pub reached: usize,
    /// Over the runs that reached N grasps.
    pub needed: (f64, f64),
    /// Over all runs, a run that did not reach N counting as the cap (a lower bound).
    pub needed_capped: (f64, f64),
}

pub fn rows(methods: &[String], runs: &[Run], cap: u32) -> Vec<MethodRow> {
    methods
        .iter()
        .map(|m| {
            let mine: Vec<&Run> = runs.iter().filter(|r| &r.method == m).collect();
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
                method: m.clone(),
                runs: mine.len(),
                reached: reached.len(),
                needed: mean_std(&reached),
                needed_capped: mean_std(&capped),
            }
        })
        .collect()
}

/// The table as Markdown.
pub fn markdown(study: &TenGraspsSection, rows: &[MethodRow]) -> String {
    let mut out = format!(
        "Attempts to find {} grasps with PFC > {} on the {} (cap {} attempts).\n\n\
         | method | runs | reached | attempts (mean, std) of those that reached | attempts with the cap for the rest (mean, std) |\n\
         |---|---:|---:|---:|---:|\n",
        study.grasps, study.pfc, study.object, study.cap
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
    let mut out = String::from("trial,method,attempts,needed\n");
    for r in runs {
        let needed = r.needed.map_or_else(String::new, |n| n.to_string());
        let _ = writeln!(out, "{},{},{},{needed}", r.trial, r.method, r.attempts);
    }
    out
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    study: &TenGraspsSection,
    runs: &[Run],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let top = runs
        .iter()
        .filter_map(|r| r.curve.last().map(|c| c.1))
        .max()
        .unwrap_or(0)
        .max(study.grasps)
        + 1;
    let mut chart = ChartBuilder::on(root)
        .caption(
            format!(
                "grasps with PFC > {} on the {} against the attempt",
                study.pfc, study.object
            ),
            ("sans-serif", 20),
        )
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(44)
        .build_cartesian_2d(0u32..study.cap + 1, 0u32..top)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc("attempt")
        .y_desc("grasps found")
        .draw()?;
    let colour = |method: &str| if method == "bo" { BLUE } else { RED };
    let mut labelled = Vec::new();
    for r in runs {
        let series = chart.draw_series(LineSeries::new(
            r.curve.iter().copied(),
            colour(&r.method).mix(0.7).stroke_width(2),
        ))?;
        if !labelled.contains(&r.method) {
            let c = colour(&r.method);
            series
                .label(r.method.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c));
            labelled.push(r.method.clone());
        }
    }
    chart.draw_series(LineSeries::new(
        [(0, study.grasps), (study.cap + 1, study.grasps)],
        BLACK.mix(0.5),
    ))?;
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;
    root.present()
}

/// The study's plot: grasps found against the attempt, a line per run.
pub struct GraspsPlot<'a> {
    pub study: &'a TenGraspsSection,
    pub runs: &'a [Run],
}

impl Figure for GraspsPlot<'_> {
    const SIZE: (u32, u32) = (1000, 600);
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        draw(root, self.study, self.runs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_the_attempt_of_the_nth_good_grasp() {
        let study = TenGraspsSection {
            object: "chips_can".into(),
            runs: 2,
            cap: 10,
            grasps: 2,
            pfc: 0.8,
        };
        let spec = |trial| TrialSpec {
            trial,
            object: "chips_can".into(),
            method: "bo".into(),
            seed: 1,
            attempts: 10,
        };
        let lines = vec![
            ResultLine::sample(1, 1, 0.9),
            ResultLine::sample(1, 2, 0.8),
            ResultLine::sample(1, 3, 0.95),
            ResultLine::sample(1, 4, 1.0),
            ResultLine::sample(2, 1, 0.1),
        ];
        let a = run_of(&lines, &spec(1), &study);
        assert_eq!(a.needed, Some(3), "0.8 itself is not above the threshold");
        assert_eq!(a.curve, vec![(1, 1), (2, 1), (3, 2), (4, 3)]);
        let b = run_of(&lines, &spec(2), &study);
        assert_eq!(b.needed, None);
        let rows = rows(&["bo".into()], &[a, b], study.cap);
        assert_eq!((rows[0].runs, rows[0].reached), (2, 1));
        assert_eq!(rows[0].needed.0, 3.0);
        assert_eq!(rows[0].needed_capped.0, 6.5);
    }
}
