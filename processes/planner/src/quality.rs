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

/// The hull of a wrench set, or None when the set spans fewer than 6 dimensions or qhull
/// builds no hull (no 6-D hull around the origin: epsilon 0).
pub fn hull_view(wrenches: &[[f64; 6]]) -> Option<HullView> {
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
    let Ok(Ok(qh)) = built else {
        return None;
    };
    // Facet hyperplanes are n.x + offset = 0 with outward unit n: the origin is inside iff
    // every offset is negative, and its distance to the facet is then -offset.
    let mut facets: Vec<HullFacet> = qh
        .facets()
        .filter_map(|facet| {
            let normal: [f64; 6] = facet.normal()?.try_into().ok()?;
            let vertices = facet
                .vertices()?
                .iter()
                .map(|v| v.point_id(&qh).ok().and_then(|i| usize::try_from(i).ok()))
                .collect::<Option<Vec<usize>>>()?;
            Some(HullFacet {
                normal,
                distance: -facet.offset(),
                vertices,
            })
        })
        .collect();
    facets.sort_by(|a, b| a.distance.total_cmp(&b.distance));
    let nearest = facets.first()?.distance;
    Some(HullView {
        epsilon: if nearest <= BOUNDARY * scale {
            0.0
        } else {
            nearest
        },
        facets,
    })
}

/// Epsilon of a wrench set, 0 when not force closure. Never fails: flat sets are caught by a
/// rank check, and any qhull error means there is no 6-D hull around the origin.
pub fn ferrari_canny(wrenches: &[[f64; 6]]) -> f64 {
    hull_view(wrenches).map_or(0.0, |h| h.epsilon)
}
