//! Ferrari-Canny quality: the radius of the largest origin-centred ball inside the convex hull
//! of the grasp wrenches (qhull in 6-D). Zero when the origin is outside; a wrench set that
//! spans fewer than 6 dimensions (a flat hull) means the grasp is not force closure.

use nalgebra::DMatrix;
use qhull::Qh;

/// Below this (relative to the wrenches' scale) epsilon counts as zero: the origin is on the
/// hull's boundary, within qhull's joggle.
const BOUNDARY: f64 = 1e-9;

/// Whether the wrenches span fewer than 6 dimensions.
fn is_flat(wrenches: &[[f64; 6]]) -> bool {
    let m = DMatrix::from_fn(6, wrenches.len(), |r, c| wrenches[c][r]);
    let sv = m.singular_values();
    let largest = sv.max();
    largest <= 0.0 || sv.iter().filter(|&&s| s > 1e-9 * largest).count() < 6
}

/// One facet of a hull: n.x = distance on the plane, n the outward unit normal.
#[derive(Debug, Clone, PartialEq)]
pub struct HullFacet {
    /// Outward unit normal.
    pub normal: [f64; 6],
    /// Signed distance of the plane from the origin (negative: the origin is outside it).
    pub distance: f64,
    /// Indices of its vertices in the wrench set.
    pub vertices: Vec<usize>,
}

/// A wrench set's hull as seen from the origin.
#[derive(Debug, Clone, PartialEq)]
pub struct HullView {
    /// Ferrari-Canny epsilon ([`ferrari_canny`]).
    pub epsilon: f64,
    /// Every facet, nearest the origin first.
    pub facets: Vec<HullFacet>,
}

/// The qhull hull of a wrench set and the set's largest coordinate, or None when the set spans
/// fewer than 6 dimensions or qhull builds no hull (no 6-D hull around the origin).
fn hull(wrenches: &[[f64; 6]]) -> Option<(Qh<'static>, f64)> {
    if wrenches.len() < 7 || is_flat(wrenches) {
        return None;
    }
    let scale = wrenches
        .iter()
        .flatten()
        .fold(0.0f64, |m, v| m.max(v.abs()));
    let coords: Vec<f64> = wrenches.iter().flatten().copied().collect();
    // QJ (joggled input) avoids qhull's facet merging, which the coplanar cone edges of each
    // contact otherwise trigger: half the time, epsilon within ~1e-11.
    let built = Qh::builder()
        .capture_stdout(true)
        .capture_stderr(true)
        .qhull_args(["QJ"])
        .map(|b| b.build_managed(6, coords));
    match built {
        Ok(Ok(qh)) => Some((qh, scale)),
        _ => None,
    }
}

/// Epsilon from the nearest facet's signed distance: 0 within [`BOUNDARY`] of the origin or
/// beyond it. Facet hyperplanes are n.x + offset = 0 with outward unit n: the origin is inside
/// iff every offset is negative, and its distance to the facet is then -offset.
fn epsilon_of(nearest: f64, scale: f64) -> f64 {
    if nearest <= BOUNDARY * scale {
        0.0
    } else {
        nearest
    }
}

/// The hull of a wrench set seen from the origin, or None where [`ferrari_canny`] gives 0
/// without a hull (a flat set, or no hull built) or a facet cannot be read whole.
pub fn hull_view(wrenches: &[[f64; 6]]) -> Option<HullView> {
    let (qh, scale) = hull(wrenches)?;
    // Every facet with a normal, or none: the PFC's bounds need them all.
    let mut facets = Vec::new();
    for facet in qh.facets() {
        let Some(normal) = facet.normal() else {
            continue;
        };
        let vertices = facet
            .vertices()?
            .iter()
            .map(|v| v.point_id(&qh).ok().and_then(|i| usize::try_from(i).ok()))
            .collect::<Option<Vec<usize>>>()?;
        facets.push(HullFacet {
            normal: normal.try_into().ok()?,
            distance: -facet.offset(),
            vertices,
        });
    }
    facets.sort_by(|a, b| a.distance.total_cmp(&b.distance));
    let nearest = facets.first()?.distance;
    Some(HullView {
        epsilon: epsilon_of(nearest, scale),
        facets,
    })
}

/// Epsilon of a wrench set, 0 when not force closure. Never fails: flat sets are caught by a
/// rank check, and any qhull error means there is no 6-D hull around the origin. Only the
/// nearest facet's distance is kept (no [`HullView`]): this is the PFC's hot path.
pub fn ferrari_canny(wrenches: &[[f64; 6]]) -> f64 {
    let Some((qh, scale)) = hull(wrenches) else {
        return 0.0;
    };
    let nearest = qh
        .facets()
        .filter(|facet| facet.normal().is_some())
        .map(|facet| -facet.offset())
        .fold(f64::INFINITY, f64::min);
    if nearest.is_finite() {
        epsilon_of(nearest, scale)
    } else {
        0.0
    }
}
