//! How the search progresses over a trial's attempts, the paper's Fig. 2a and 2c: per object
//! and method, the mean over trials of a running value (the best PFC so far, or the stable
//! grasps found so far) at each attempt, with a band of one standard deviation either side.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use shared_types::Method;

use crate::plots::Figure;

/// Mean and one-sd band over trials at one attempt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// Mean over the trials.
    pub mean: f64,
    /// Mean less one sample standard deviation.
    pub lo: f64,
    /// Mean plus one sample standard deviation.
    pub hi: f64,
}

/// Per attempt (1-based, in order), the band of `runs` (one running value per attempt each).
/// A run shorter than the longest keeps its last value: a trial that reached its goal early
/// has that best PFC and those grasps from then on.
pub fn bands(runs: &[Vec<f64>]) -> Vec<Band> {
    let longest = runs.iter().map(Vec::len).max().unwrap_or(0);
    (0..longest)
        .map(|k| {
            let values: Vec<f64> = runs
                .iter()
                .filter_map(|r| r.get(k).or(r.last()).copied())
                .collect();
            let n = values.len() as f64;
            let mean = values.iter().sum::<f64>() / n;
            let sd = if values.len() > 1 {
                (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
            } else {
                0.0
            };
            Band {
                mean,
                lo: mean - sd,
                hi: mean + sd,
            }
        })
        .collect()
}

/// The running values of one trial's attempts: the best so far of `values`, or (`count_above`
/// set) how many so far exceeded it.
pub fn running(values: &[f64], count_above: Option<f64>) -> Vec<f64> {
    let mut acc = 0.0f64;
    values
        .iter()
        .map(|&v| {
            acc = match count_above {
                Some(threshold) => acc + f64::from(u8::from(v > threshold)),
                None => acc.max(v),
            };
            acc
        })
        .collect()
}

/// One object's panel: per method, its band at each attempt.
pub type Panel = (String, Vec<(Method, Vec<Band>)>);

/// The figure: one panel per object, a mean line and band per method.
#[derive(Debug, Clone, PartialEq)]
pub struct ProgressCurves {
    /// The figure's title.
    pub title: String,
    /// What the y axis shows.
    pub y_desc: String,
    /// The largest value the running value can take (1 for a PFC), the band clipped to it;
    /// none for a count.
    pub y_max: Option<f64>,
    /// Per object, its methods' bands.
    pub panels: Vec<Panel>,
}

/// A colour per method, in [`Method::ALL`] order.
fn colour(method: Method) -> RGBColor {
    const PALETTE: [RGBColor; 4] = [BLUE, RED, RGBColor(0, 150, 0), RGBColor(200, 120, 0)];
    let i = Method::ALL.iter().position(|m| *m == method).unwrap_or(0);
    PALETTE[i % PALETTE.len()]
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    object: &str,
    methods: &[(Method, Vec<Band>)],
    figure: &ProgressCurves,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let attempts = methods.iter().map(|(_, b)| b.len()).max().unwrap_or(1) as u32;
    let ceiling = figure.y_max.unwrap_or(f64::INFINITY);
    let highest = methods
        .iter()
        .flat_map(|(_, b)| b.iter().map(|b| b.hi.min(ceiling)))
        .fold(0.0f64, f64::max)
        .max(1.0);
    let top = highest * 1.05;
    let mut chart = ChartBuilder::on(area)
        .caption(object, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(30)
        .y_label_area_size(40)
        .build_cartesian_2d(0u32..attempts + 1, 0.0..top)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc("attempt")
        .y_desc(&figure.y_desc)
        .draw()?;
    for (method, bands) in methods {
        let c = colour(*method);
        let at = |k: usize| k as u32 + 1;
        let outline: Vec<(u32, f64)> = bands
            .iter()
            .enumerate()
            .map(|(k, b)| (at(k), b.hi.min(ceiling)))
            .chain(
                bands
                    .iter()
                    .enumerate()
                    .rev()
                    .map(|(k, b)| (at(k), b.lo.max(0.0))),
            )
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(outline, c.mix(0.15).filled())))?;
        chart.draw_series(LineSeries::new(
            bands.iter().enumerate().map(|(k, b)| (at(k), b.mean)),
            c.stroke_width(2),
        ))?;
    }
    Ok(())
}

/// One key for the whole figure, in a row under its title: a key inside each panel covers the
/// early attempts, where the curves differ most.
fn draw_key<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    methods: &[Method],
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    const LINE: i32 = 24;
    const GAP: i32 = 28;
    let style =
        TextStyle::from(("sans-serif", 15).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let widths = methods
        .iter()
        .map(|m| Ok(area.estimate_text_size(m.label(), &style)?.0 as i32))
        .collect::<Result<Vec<i32>, DrawingAreaErrorKind<DB::ErrorType>>>()?;
    let total: i32 =
        widths.iter().map(|w| LINE + 6 + w).sum::<i32>() + GAP * (methods.len() as i32 - 1).max(0);
    let (width, height) = area.dim_in_pixel();
    let (mut x, y) = ((width as i32 - total) / 2, height as i32 / 2);
    for (method, w) in methods.iter().zip(widths) {
        area.draw(&PathElement::new(
            vec![(x, y), (x + LINE, y)],
            colour(*method).stroke_width(3),
        ))?;
        area.draw_text(method.label(), &style, (x + LINE + 6, y))?;
        x += LINE + 6 + w + GAP;
    }
    Ok(())
}

impl Figure for ProgressCurves {
    const SIZE: (u32, u32) = (1600, 900);
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let (head, body) = root.split_vertically(60);
        let key = head.titled(&self.title, ("sans-serif", 20))?;
        let methods: Vec<Method> = Method::ALL
            .iter()
            .copied()
            .filter(|m| {
                self.panels
                    .iter()
                    .any(|(_, p)| p.iter().any(|(pm, _)| pm == m))
            })
            .collect();
        draw_key(&key, &methods)?;
        let n = self.panels.len().max(1);
        let cols = n.min(4);
        let rows = n.div_ceil(cols);
        let areas = body.split_evenly((rows, cols));
        for ((object, methods), area) in self.panels.iter().zip(&areas) {
            draw_panel(area, object, methods, self)?;
        }
        root.present()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bands_carry_a_short_run_forward_and_running_values_accumulate() {
        let best = running(&[0.2, 0.1, 0.6, 0.4], None);
        assert_eq!(best, [0.2, 0.2, 0.6, 0.6]);
        let stable = running(&[0.2, 0.9, 0.6, 0.4], Some(0.5));
        assert_eq!(stable, [0.0, 1.0, 2.0, 2.0]);
        let b = bands(&[vec![1.0, 3.0, 5.0], vec![3.0]]);
        assert_eq!(b.len(), 3);
        assert_eq!(b[0].mean, 2.0);
        // The second run ended at its first attempt with 3: it stays 3.
        assert_eq!(b[2].mean, 4.0);
        assert!((b[2].hi - b[2].lo - 2.0 * 2f64.sqrt()).abs() < 1e-12);
        assert!(bands(&[]).is_empty());
    }

    #[test]
    fn the_figure_draws_every_panel_to_png_and_svg() {
        let dir = tempfile::tempdir().unwrap();
        let curves = ProgressCurves {
            title: "best PFC so far".into(),
            y_desc: "best PFC".into(),
            y_max: Some(1.0),
            panels: ["softball", "book"]
                .iter()
                .map(|o| {
                    let b = bands(&[running(&[0.1, 0.7, 0.3], None)]);
                    (
                        o.to_string(),
                        vec![(Method::Bo, b.clone()), (Method::Antipodal, b)],
                    )
                })
                .collect(),
        };
        let stem = dir.path().join("best-pfc");
        crate::plots::write_png_and_svg(&stem, &curves).unwrap();
        let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
        assert!(svg.contains("softball") && svg.contains("book") && svg.contains("antipodal"));
        assert!(std::fs::metadata(stem.with_extension("png")).unwrap().len() > 1000);
    }
}
