//! A picture of one model snapshot: two cross-sections (across the object at mid-height, and
//! upright through it along the camera's view) of the model's surface coloured by variance,
//! with the true surface's section and the contacts found, so a reader sees at a glance how
//! touch filled in the side the camera could not see.

use std::path::Path;

use glance_gpis::ply::colour;
use plotters::prelude::*;

use super::ReportError;
use super::evolution::{Snapshot, Truth};

/// Contacts this close to a section plane are drawn on it, metres.
const NEAR_SECTION_M: f64 = 0.02;

/// A segment of a section, in the section plane's two coordinates, with its variance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// One end.
    pub a: (f64, f64),
    /// The other end.
    pub b: (f64, f64),
    /// The variance there.
    pub value: f64,
}

/// The plane `p[axis] = offset`, seen along `axis` with coordinates `(u, v)`.
#[derive(Debug, Clone, Copy)]
pub struct Plane {
    /// The axis the plane is normal to.
    pub axis: usize,
    /// Where it cuts that axis, metres.
    pub offset: f64,
    /// The axis drawn across.
    pub u: usize,
    /// The axis drawn up.
    pub v: usize,
}

/// Where a triangle mesh crosses `plane`: one segment per crossing triangle, with the
/// per-vertex `values` (or 0) interpolated along it.
pub fn section(
    vertices: &[[f64; 3]],
    triangles: &[[u32; 3]],
    values: Option<&[f64]>,
    plane: Plane,
) -> Vec<Segment> {
    let mut out = Vec::new();
    for t in triangles {
        let p = t.map(|i| vertices[i as usize]);
        let val = t.map(|i| values.map_or(0.0, |v| v[i as usize]));
        // A vertex exactly on the plane counts as above it, so each crossing is found once.
        let d = p.map(|q| q[plane.axis] - plane.offset);
        let mut hits = Vec::with_capacity(2);
        for (i, j) in [(0, 1), (1, 2), (2, 0)] {
            if (d[i] < 0.0) != (d[j] < 0.0) {
                let s = d[i] / (d[i] - d[j]);
                let at = |k: usize| p[i][k] + s * (p[j][k] - p[i][k]);
                hits.push(((at(plane.u), at(plane.v)), val[i] + s * (val[j] - val[i])));
            }
        }
        if let [(a, va), (b, vb)] = hits[..] {
            out.push(Segment {
                a,
                b,
                value: 0.5 * (va + vb),
            });
        }
    }
    out
}

/// A square window around every segment and point, with a margin, in millimetres.
fn window(segments: &[&[Segment]], points: &[(f64, f64)]) -> (f64, f64, f64) {
    let mut lo = (f64::INFINITY, f64::INFINITY);
    let mut hi = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    let all = segments
        .iter()
        .flat_map(|s| s.iter().flat_map(|s| [s.a, s.b]))
        .chain(points.iter().copied());
    for (x, y) in all {
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    if !lo.0.is_finite() {
        return (0.0, 0.0, 100.0);
    }
    let span = (hi.0 - lo.0).max(hi.1 - lo.1).max(0.01) * 1.15;
    (
        1000.0 * 0.5 * (lo.0 + hi.0),
        1000.0 * 0.5 * (lo.1 + hi.1),
        1000.0 * span,
    )
}

fn mm(p: (f64, f64)) -> (f64, f64) {
    (1000.0 * p.0, 1000.0 * p.1)
}

/// What one panel shows.
struct Panel {
    title: String,
    labels: (&'static str, &'static str),
    model: Vec<Segment>,
    truth: Vec<Segment>,
    contacts: Vec<(f64, f64)>,
    range: (f64, f64),
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    panel: &Panel,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (cx, cy, span) = window(&[&panel.model, &panel.truth], &panel.contacts);
    let h = span / 2.0;
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(48)
        .build_cartesian_2d((cx - h)..(cx + h), (cy - h)..(cy + h))?;
    chart
        .configure_mesh()
        .x_desc(panel.labels.0)
        .y_desc(panel.labels.1)
        .light_line_style(WHITE.mix(0.0))
        .draw()?;
    let (lo, hi) = panel.range;
    let span_v = if hi > lo { hi - lo } else { 1.0 };
    chart
        .draw_series(
            panel
                .truth
                .iter()
                .map(|s| PathElement::new(vec![mm(s.a), mm(s.b)], BLACK.stroke_width(1))),
        )?
        .label("true surface")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], BLACK));
    chart
        .draw_series(panel.model.iter().map(|s| {
            let [r, g, b] = colour((s.value - lo) / span_v);
            PathElement::new(vec![mm(s.a), mm(s.b)], RGBColor(r, g, b).stroke_width(3))
        }))?
        .label("model surface (variance: blue low, red high)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], RGBColor(128, 0, 128)));
    chart
        .draw_series(
            panel
                .contacts
                .iter()
                .map(|&p| Circle::new(mm(p), 4, RGBColor(0, 160, 0).filled())),
        )?
        .label("contacts so far, within 20 mm of the section")
        .legend(|(x, y)| Circle::new((x + 9, y), 4, RGBColor(0, 160, 0).filled()));
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()?;
    Ok(())
}

/// Writes the picture of `snapshot` as PNG. `range` is the variance range shared by the
/// trial's pictures, so their colours compare; the camera looks from +x.
pub fn write(
    path: &Path,
    title: &str,
    snapshot: &Snapshot,
    truth: Option<&Truth>,
    range: (f64, f64),
) -> Result<(), ReportError> {
    // The sections cut through the middle of the true surface, else of the model.
    let reference = truth.map_or(&snapshot.mesh.vertices, |t| &t.vertices);
    let around = glance_gpis::SceneBox::around(reference, 0.0);
    let mid = |k: usize| 0.5 * (around.min[k] + around.max[k]);
    let across = Plane {
        axis: 2,
        offset: mid(2),
        u: 0,
        v: 1,
    };
    let upright = Plane {
        axis: 1,
        offset: mid(1),
        u: 0,
        v: 2,
    };
    let m = &snapshot.mesh;
    let panel = |plane: Plane, title: String, labels| Panel {
        title,
        labels,
        model: section(&m.vertices, &m.triangles, Some(&m.variance), plane),
        truth: truth.map_or_else(Vec::new, |t| {
            section(&t.vertices, &t.triangles, None, plane)
        }),
        contacts: snapshot
            .contacts
            .iter()
            .filter(|c| (c[plane.axis] - plane.offset).abs() <= NEAR_SECTION_M)
            .map(|c| (c[plane.u], c[plane.v]))
            .collect(),
        range,
    };
    let panels = [
        panel(
            across,
            format!(
                "across at z = {:.0} mm, from above; camera at right",
                1000.0 * across.offset
            ),
            ("x (mm)", "y (mm)"),
        ),
        panel(
            upright,
            format!(
                "upright at y = {:.0} mm, from the side; camera at right",
                1000.0 * upright.offset
            ),
            ("x (mm)", "z (mm)"),
        ),
    ];
    // plotters' errors are generic over the backend: the message is what is kept.
    let plot = |e: DrawingAreaErrorKind<_>| ReportError::Plot {
        path: path.to_owned(),
        detail: format!("{e:?}"),
    };
    let root = BitMapBackend::new(path, (1200, 640)).into_drawing_area();
    root.fill(&WHITE).map_err(plot)?;
    let (head, body) = root.split_vertically(40);
    head.titled(title, ("sans-serif", 22)).map_err(plot)?;
    let areas = body.split_evenly((1, 2));
    for (area, panel) in areas.iter().zip(&panels) {
        draw_panel(area, panel).map_err(plot)?;
    }
    root.present().map_err(plot)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plane_through_a_tetrahedron_cuts_three_faces() {
        let v = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let t = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
        let plane = Plane {
            axis: 2,
            offset: 0.5,
            u: 0,
            v: 1,
        };
        let values = [0.0, 0.0, 0.0, 2.0];
        let cut = section(&v, &t, Some(&values), plane);
        assert_eq!(cut.len(), 3, "{cut:?}");
        for s in &cut {
            assert!((s.value - 1.0).abs() < 1e-12, "half way up, half the value");
            for (x, y) in [s.a, s.b] {
                assert!(x >= -1e-12 && y >= -1e-12 && x + y <= 0.5 + 1e-12);
            }
        }
        let above = Plane {
            offset: 2.0,
            ..plane
        };
        assert!(section(&v, &t, None, above).is_empty());
    }
}
