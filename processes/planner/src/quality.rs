//! Ferrari-Canny quality: the radius of the largest origin-centred ball inside the convex hull
//! of the grasp wrenches (qhull in 6-D). Zero when the origin is outside; a hull that is flat
//! (fewer than 6 independent directions) means the grasp is not force closure.

use qhull::Qh;

/// Epsilon of a wrench set, 0 when not force closure. Never fails: qhull errors on
/// degenerate (flat, repeated) input mean there is no 6-D hull around the origin.
pub fn ferrari_canny(wrenches: &[[f64; 6]]) -> f64 {
    if wrenches.len() < 7 {
        return 0.0;
    }
    let coords: Vec<f64> = wrenches.iter().flatten().copied().collect();
    let Ok(qh) = Qh::builder()
        .capture_stdout(true)
        .capture_stderr(true)
        .build_managed(6, coords)
    else {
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
        if distance <= 0.0 {
            return 0.0;
        }
        epsilon = epsilon.min(distance);
    }
    if epsilon.is_finite() { epsilon } else { 0.0 }
}
