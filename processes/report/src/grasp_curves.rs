//! The attempts-to-N-grasps plot: good grasps found against the attempt, a line per run,
//! coloured by method, with the target N drawn across.

use plotters::coord::Shift;
use plotters::prelude::*;
use shared_types::Method;

use crate::plots::Figure;

/// What the plot shows.
#[derive(Debug, Clone, PartialEq)]
pub struct GraspCurves {
    /// The object of the study.
    pub object: String,
    /// A grasp counts when its PFC is above this.
    pub pfc: f64,
    /// N, the grasps to find.
    pub grasps: u32,
    /// Attempts each run had at most.
    pub cap: u32,
    /// Per run: its method and the grasps found up to each attempt.
    pub runs: Vec<(Method, Vec<(u32, u32)>)>,
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    study: &GraspCurves,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let runs = &study.runs;
    root.fill(&WHITE)?;
    let top = runs
        .iter()
        .filter_map(|(_, curve)| curve.last().map(|c| c.1))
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
    let colour = |method: Method| if method == Method::Bo { BLUE } else { RED };
    let mut labelled = Vec::new();
    for (method, curve) in runs {
        let series = chart.draw_series(LineSeries::new(
            curve.iter().copied(),
            colour(*method).mix(0.7).stroke_width(2),
        ))?;
        if !labelled.contains(method) {
            let c = colour(*method);
            series
                .label(method.label())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c));
            labelled.push(*method);
        }
    }
    chart.draw_series(LineSeries::new(
        [(0, study.grasps), (study.cap + 1, study.grasps)],
        BLACK.mix(0.5),
    ))?;
    crate::plots::legend(&mut chart)?;
    root.present()
}

impl Figure for GraspCurves {
    const SIZE: (u32, u32) = (1000, 600);
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        draw(root, self)
    }
}
