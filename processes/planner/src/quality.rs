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

/// Epsilon of a wrench set, 0 when not force closure. Never fails: flat sets are caught by a
/// rank check, and any qhull error means there is no 6-D hull around the origin.
pub fn ferrari_canny(wrenches: &[[f64; 6]]) -> f64 {
    if wrenches.len() < 7 || is_flat(wrenches) {
        return 0.0;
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
        return 0.0;
    };
    let mut epsilon = f64::INFINITY;
    for facet in qh.facets() {
        if facet.normal().is_none() {
            continue;
        }
        // Facet hyperplanes are n.x + offset = 0 with outward unit n: the origin is inside iff
        // every offset is negative, and its distance to the facet is then -offset.
        let distance = -facet.offset();
        if distance <= BOUNDARY * scale {
            return 0.0;
        }
        epsilon = epsilon.min(distance);
    }
    if epsilon.is_finite() { epsilon } else { 0.0 }
}
