//! Does PFC predict holding? Every hold test of a run binned by the tested grasp's PFC (the
//! planner's confirmed estimate, `holds.confirm_samples` samples), with the share of each bin
//! that passed the lift and that passed lift and shake: as
//! `calibration.csv`, a reliability plot (hold success against PFC, the diagonal for a PFC
//! that were a probability of holding) and a table in the report.

use std::fmt::Write as _;
use std::path::Path;

use glance_trials::ResultLine;
use plotters::coord::Shift;
use plotters::prelude::*;
use shared_types::ResultKind;

use crate::ReportError;
use crate::plots::Figure;

/// Edges of the PFC bins: [0, 0.2), [0.2, 0.4), ... [0.8, 1].
const EDGES: [f64; 6] = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0];

/// The hold tests of one PFC bin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bin {
    /// Lower PFC edge (included).
    pub lo: f64,
    /// Upper PFC edge (excluded, but 1 belongs to the last bin).
    pub hi: f64,
    /// Grasps tested.
    pub grasps: u32,
    /// Of them, those that passed the lift.
    pub lifted: u32,
    /// Those that passed lift and shake.
    pub shaken: u32,
}

impl Bin {
    /// The share of the bin's grasps that passed the lift (`None` for an empty bin).
    pub fn lift_rate(&self) -> Option<f64> {
        (self.grasps > 0).then(|| f64::from(self.lifted) / f64::from(self.grasps))
    }
    /// The share that passed lift and shake.
    pub fn shake_rate(&self) -> Option<f64> {
        (self.grasps > 0).then(|| f64::from(self.shaken) / f64::from(self.grasps))
    }
}

/// Every hold test of `lines` in its PFC bin.
pub fn bins(lines: &[ResultLine]) -> Vec<Bin> {
    let mut bins: Vec<Bin> = EDGES
        .windows(2)
        .map(|w| Bin {
            lo: w[0],
            hi: w[1],
            grasps: 0,
            lifted: 0,
            shaken: 0,
        })
        .collect();
    for line in lines.iter().filter(|l| l.kind == ResultKind::Hold) {
        let last = bins.len() - 1;
        let i = bins.iter().position(|b| line.pfc < b.hi).unwrap_or(last);
        let bin = &mut bins[i];
        bin.grasps += 1;
        bin.lifted += line.lift_passed;
        bin.shaken += line.lift_passed.min(line.shake_passed);
    }
    bins
}

fn rate(r: Option<f64>) -> String {
    r.map_or_else(String::new, |r| format!("{r:.3}"))
}

/// `calibration.csv`: one row per bin.
pub fn csv(bins: &[Bin]) -> String {
    let mut out = String::from(
        "pfc_lo,pfc_hi,grasps,lift_passed,lift_shake_passed,lift_rate,lift_shake_rate\n",
    );
    for b in bins {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{}",
            b.lo,
            b.hi,
            b.grasps,
            b.lifted,
            b.shaken,
            rate(b.lift_rate()),
            rate(b.shake_rate())
        );
    }
    out
}

/// The report's table of the bins.
pub fn markdown(bins: &[Bin]) -> String {
    let pct = |r: Option<f64>| r.map_or_else(|| "–".into(), |r| format!("{:.0} %", r * 100.0));
    let mut out =
        String::from("| PFC | grasps tested | lift | lift + shake |\n|---|---:|---:|---:|\n");
    for b in bins {
        let _ = writeln!(
            out,
            "| {:.1}–{:.1} | {} | {} | {} |",
            b.lo,
            b.hi,
            b.grasps,
            pct(b.lift_rate()),
            pct(b.shake_rate())
        );
    }
    out
}

/// The reliability plot of the bins.
pub struct Reliability<'a>(pub &'a [Bin]);

impl Figure for Reliability<'_> {
    const SIZE: (u32, u32) = (700, 600);
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .caption("hold success against PFC", ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(44)
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .x_desc("PFC of the tested grasp (bin centre)")
            .y_desc("share of the bin's grasps that held")
            .draw()?;
        chart.draw_series(LineSeries::new([(0.0, 0.0), (1.0, 1.0)], BLACK.mix(0.4)))?;
        for (colour, label, rate) in [
            (BLUE, "lift", Bin::lift_rate as fn(&Bin) -> Option<f64>),
            (RED, "lift + shake", Bin::shake_rate),
        ] {
            let points: Vec<(f64, f64)> = self
                .0
                .iter()
                .filter_map(|b| Some(((b.lo + b.hi) / 2.0, rate(b)?)))
                .collect();
            chart
                .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour));
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
        }
        crate::plots::legend(&mut chart)?;
        root.present()
    }
}

/// Writes `calibration.csv` and the plot (`plots/calibration.png`, `.svg`) into `dir`.
pub fn write(dir: &Path, bins: &[Bin]) -> Result<(), ReportError> {
    let path = dir.join("calibration.csv");
    std::fs::write(&path, csv(bins)).map_err(crate::io(&path))?;
    crate::plots::write_png_and_svg(&dir.join("plots").join("calibration"), &Reliability(bins))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hold(pfc: f64, lift: u32, shake: u32) -> ResultLine {
        let spec = glance_trials::spec::TrialSpec {
            trial: 1,
            object: "softball".into(),
            method: shared_types::Method::Bo,
            seed: 1,
            attempts: 60,
        };
        ResultLine {
            pfc,
            lift_passed: lift,
            shake_passed: shake,
            hold_tests: 1,
            ..ResultLine::empty(&spec, ResultKind::Hold, 1)
        }
    }

    #[test]
    fn holds_fall_in_their_pfc_bins_and_pfc_one_in_the_last() {
        let lines = [
            hold(0.1, 0, 0),
            hold(0.85, 1, 1),
            hold(1.0, 1, 0),
            hold(0.5, 1, 1),
        ];
        let b = bins(&lines);
        assert_eq!(b.len(), 5);
        assert_eq!((b[0].grasps, b[0].lifted), (1, 0));
        assert_eq!((b[2].grasps, b[2].shaken), (1, 1));
        assert_eq!((b[4].grasps, b[4].lifted, b[4].shaken), (2, 2, 1));
        assert_eq!(b[1].lift_rate(), None);
        assert!(
            csv(&b)
                .lines()
                .nth(5)
                .unwrap()
                .starts_with("0.8,1,2,2,1,1.000,0.500")
        );
    }
}
