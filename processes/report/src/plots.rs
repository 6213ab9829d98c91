//! The trial plot: each attempt's PFC with the best so far, and its objective y, against the
//! attempt number, as PNG and SVG.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::ReportError;
use glance_trials::ResultLine;

/// One attempt on the plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// The attempt.
    pub attempt: u32,
    /// Its PFC.
    pub pfc: f64,
    /// Its objective y.
    pub y: f64,
}

/// The attempts of `trial` among `lines`, in order.
pub fn points(lines: &[ResultLine], trial: u32) -> Vec<Point> {
    lines
        .iter()
        .filter(|l| l.trial == trial && l.is_attempt())
        .map(|l| Point {
            attempt: l.attempt,
            pfc: l.pfc,
            y: l.y,
        })
        .collect()
}

/// The best PFC up to each attempt.
pub fn best_so_far(points: &[Point]) -> Vec<(u32, f64)> {
    let mut best = 0.0f64;
    points
        .iter()
        .map(|p| {
            best = best.max(p.pfc);
            (p.attempt, best)
        })
        .collect()
}

fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    points: &[Point],
    stable: f64,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    root.fill(&WHITE)?;
    let (head, body) = root.split_vertically(36);
    head.titled(title, ("sans-serif", 20))?;
    let (top, bottom) = body.split_vertically(body.dim_in_pixel().1 / 2);
    let last = points.last().map_or(1, |p| p.attempt).max(1);
    let x = 0u32..last + 1;

    let mut pfc = ChartBuilder::on(&top)
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(x.clone(), 0.0f64..1.05)?;
    pfc.configure_mesh()
        .light_line_style(WHITE)
        .y_desc("PFC")
        .draw()?;
    pfc.draw_series(
        points
            .iter()
            .map(|p| Circle::new((p.attempt, p.pfc), 3, BLUE.mix(0.6).filled())),
    )?
    .label("PFC of the attempt")
    .legend(|(x, y)| Circle::new((x + 9, y), 3, BLUE.filled()));
    pfc.draw_series(LineSeries::new(best_so_far(points), RED.stroke_width(2)))?
        .label("best so far")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RED.stroke_width(2)));
    pfc.draw_series(LineSeries::new(
        [(0, stable), (last + 1, stable)],
        BLACK.mix(0.4),
    ))?
    .label("stable (PFC > 0.5)")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK.mix(0.4)));
    pfc.configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()?;

    let (lo, hi) = points
        .iter()
        .fold((0.0f64, 0.0f64), |(lo, hi), p| (lo.min(p.y), hi.max(p.y)));
    let pad = ((hi - lo) * 0.05).max(0.01);
    let mut y = ChartBuilder::on(&bottom)
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(50)
        .build_cartesian_2d(x, (lo - pad)..(hi + pad))?;
    y.configure_mesh()
        .light_line_style(WHITE)
        .x_desc("attempt")
        .y_desc("objective y")
        .draw()?;
    y.draw_series(LineSeries::new(
        points.iter().map(|p| (p.attempt, p.y)),
        GREEN.mix(0.8).stroke_width(1),
    ))?;
    y.draw_series(
        points
            .iter()
            .map(|p| Circle::new((p.attempt, p.y), 2, GREEN.filled())),
    )?;
    root.present()
}

/// The legend of a chart's labelled series, in its upper left corner.
pub fn legend<'a, DB: DrawingBackend + 'a, CT: plotters::coord::CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
}

/// A chart drawn the same way on any plotters backend.
pub trait Figure {
    /// Pixel size of the PNG (and the SVG's view box).
    const SIZE: (u32, u32);
    /// Draws the figure on `root`.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>;
}

/// Writes `figure` as `<stem>.png` and `<stem>.svg`.
pub fn write_png_and_svg<F: Figure>(stem: &Path, figure: &F) -> Result<(), ReportError> {
    let failed = |path: &Path, detail: String| ReportError::Plot {
        path: path.to_owned(),
        detail,
    };
    // A figure may be the first file of its folder (an experiment's plots/).
    if let Some(parent) = stem.parent() {
        std::fs::create_dir_all(parent).map_err(|e| failed(parent, e.to_string()))?;
    }
    let png = stem.with_extension("png");
    figure
        .draw(&BitMapBackend::new(&png, F::SIZE).into_drawing_area())
        .map_err(|e| failed(&png, format!("{e:?}")))?;
    let svg = stem.with_extension("svg");
    figure
        .draw(&SVGBackend::new(&svg, F::SIZE).into_drawing_area())
        .map_err(|e| failed(&svg, format!("{e:?}")))
}

/// The trial plot: PFC per attempt with the best so far, and y.
pub struct TrialPlot<'a> {
    /// The plot's title.
    pub title: &'a str,
    /// One point per attempt.
    pub points: &'a [Point],
}

impl Figure for TrialPlot<'_> {
    const SIZE: (u32, u32) = (1000, 640);
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        draw(root, self.title, self.points, shared_types::STABLE_PFC)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_best_never_falls() {
        let p = |attempt, pfc| Point {
            attempt,
            pfc,
            y: pfc,
        };
        let best = best_so_far(&[p(1, 0.2), p(2, 0.0), p(3, 0.7), p(4, 0.5)]);
        assert_eq!(best, vec![(1, 0.2), (2, 0.2), (3, 0.7), (4, 0.7)]);
    }
}
