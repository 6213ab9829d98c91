//! The reliability plot of a calibration: hold success against the quality's bin means, per
//! mass class, with the diagonal a quality that were a probability of holding would follow.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::calibration::{Bin, MassClass, Quality};
use crate::plots::Figure;

/// The reliability plot of a quality's bins (all hold tests), with each mass class's lift +
/// shake.
pub struct Reliability<'a>(pub Quality, pub &'a [(MassClass, Vec<Bin>)]);

impl Figure for Reliability<'_> {
    const SIZE: (u32, u32) = (700, 600);
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(root)
            .caption(
                format!("hold success against {}", self.0.title()),
                ("sans-serif", 20),
            )
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(44)
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)?;
        chart
            .configure_mesh()
            .light_line_style(WHITE)
            .x_desc(format!(
                "{} of the tested grasps (bin mean; bars: 95 % interval of lift + shake)",
                self.0.title()
            ))
            .y_desc("share of the bin's grasps that held")
            .draw()?;
        chart.draw_series(LineSeries::new([(0.0, 0.0), (1.0, 1.0)], BLACK.mix(0.4)))?;
        let all = &self.1[0].1;
        for ((class, bins), colour) in self.1[1..].iter().zip([GREEN, MAGENTA, CYAN]) {
            let points: Vec<(f64, f64)> = bins
                .iter()
                .filter_map(|b| Some((b.mean_pfc()?, b.shake_rate()?)))
                .collect();
            let label = format!("lift + shake, {}", class.name());
            chart
                .draw_series(LineSeries::new(points, colour.mix(0.7).stroke_width(1)))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour));
        }
        for (colour, label, rate) in [
            (BLUE, "lift", Bin::lift_rate as fn(&Bin) -> Option<f64>),
            (RED, "lift + shake", Bin::shake_rate),
        ] {
            let points: Vec<(f64, f64)> = all
                .iter()
                .filter_map(|b| Some((b.mean_pfc()?, rate(b)?)))
                .collect();
            chart
                .draw_series(LineSeries::new(points.clone(), colour.stroke_width(2)))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], colour));
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 4, colour.filled())))?;
        }
        chart.draw_series(all.iter().filter_map(|b| {
            let (lo, hi) = b.shake_interval()?;
            let rate = b.shake_rate()?;
            Some(ErrorBar::new_vertical(
                b.mean_pfc()?,
                lo,
                rate,
                hi,
                RED.mix(0.6).stroke_width(1),
                8,
            ))
        }))?;
        crate::plots::legend(&mut chart)?;
        root.present()
    }
}
