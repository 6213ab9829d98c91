//! A touch's surface normal as derivative observations: in the contact's frame, the field's
//! slope is zero along the two tangents (the surface there is perpendicular to the normal)
//! and, optionally, one target unit per scene margin along the outward normal (the slope the
//! +1 box and the -1 inside give the field).

use nalgebra::{Matrix3, Vector3};

use crate::config::{NormalsConfig, Tangents};
use crate::observation::Observation;

/// Two unit tangents that make a right-handed orthonormal frame with the unit `normal`.
pub fn tangents(normal: &[f64; 3]) -> [[f64; 3]; 2] {
    // Cross with the axis the normal is least aligned with: never near-parallel.
    let axis = (0..3)
        .min_by(|&a, &b| normal[a].abs().total_cmp(&normal[b].abs()))
        .unwrap_or(0);
    let mut e = [0.0; 3];
    e[axis] = 1.0;
    let t1 = unit(&cross(normal, &e));
    let t2 = cross(normal, &t1);
    [t1, t2]
}

/// The derivative observations of a touch at `point` with outward unit `normal`, where
/// `slope` target units per metre is the field's steepness across the surface and `gradient`
/// the model's there before the touch (for [`Tangents::Leaning`]; none: both tangents).
pub fn slope_observations(
    point: [f64; 3],
    normal: [f64; 3],
    slope: f64,
    gradient: Option<[f64; 3]>,
    config: &NormalsConfig,
) -> Vec<Observation> {
    let along: Vec<[f64; 3]> = match (config.tangents, gradient) {
        (Tangents::Leaning, Some(g)) => leaning(&normal, &g).into_iter().collect(),
        _ => tangents(&normal).to_vec(),
    };
    let mut rows: Vec<Observation> = along
        .into_iter()
        .map(|t| Observation::slope(point, t, 0.0))
        .collect();
    if config.along_normal {
        rows.push(Observation::slope(point, normal, slope));
    }
    rows
}

/// The unit tangent (square to `normal`) along which `gradient` leans, or None when it does
/// not lean measurably.
fn leaning(normal: &[f64; 3], gradient: &[f64; 3]) -> Option<[f64; 3]> {
    let along = (0..3).map(|a| normal[a] * gradient[a]).sum::<f64>();
    let lean = [0, 1, 2].map(|a| gradient[a] - along * normal[a]);
    let size = (lean[0] * lean[0] + lean[1] * lean[1] + lean[2] * lean[2]).sqrt();
    let total = (gradient[0].powi(2) + gradient[1].powi(2) + gradient[2].powi(2)).sqrt();
    (size > 1e-6 * total && size > 0.0).then(|| lean.map(|v| v / size))
}

/// `normal` scaled to unit length, or None when it is not a usable direction.
pub fn checked_normal(normal: &[f64; 3]) -> Option<[f64; 3]> {
    let n = (normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]).sqrt();
    (n.is_finite() && n > 1e-9).then(|| normal.map(|v| v / n))
}

/// Neighbours a camera point's normal is fitted to.
const NEIGHBOURS: usize = 12;

/// The seen surface's normals at up to `budget` of the points `at` (evenly spread over them),
/// each the least-spread direction of its nearest `cloud` points, turned towards `eye`. A
/// point whose neighbours do not span a plane (an edge, a corner) gives none.
pub fn camera_normals(
    cloud: &[[f64; 3]],
    at: &[[f64; 3]],
    eye: &[f64; 3],
    budget: usize,
) -> Vec<([f64; 3], [f64; 3])> {
    if budget == 0 || at.is_empty() || cloud.len() < NEIGHBOURS {
        return Vec::new();
    }
    let step = at.len().div_ceil(budget);
    at.iter()
        .step_by(step)
        .filter_map(|p| fitted_normal(cloud, p, eye).map(|n| (*p, n)))
        .collect()
}

fn fitted_normal(cloud: &[[f64; 3]], p: &[f64; 3], eye: &[f64; 3]) -> Option<[f64; 3]> {
    let d2 = |q: &[f64; 3]| (0..3).map(|a| (q[a] - p[a]).powi(2)).sum::<f64>();
    let mut near: Vec<(f64, usize)> = cloud.iter().enumerate().map(|(i, q)| (d2(q), i)).collect();
    near.select_nth_unstable_by(NEIGHBOURS - 1, |a, b| {
        a.0.total_cmp(&b.0).then(a.1.cmp(&b.1))
    });
    let near: Vec<Vector3<f64>> = near[..NEIGHBOURS]
        .iter()
        .map(|&(_, i)| Vector3::from(cloud[i]))
        .collect();
    let mean = near.iter().sum::<Vector3<f64>>() / NEIGHBOURS as f64;
    let scatter: Matrix3<f64> = near
        .iter()
        .map(|q| (q - mean) * (q - mean).transpose())
        .sum();
    let eigen = scatter.symmetric_eigen();
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
    // Planar: the least spread well below the middle one.
    if eigen.eigenvalues[order[0]] > PLANAR * eigen.eigenvalues[order[1]] {
        return None;
    }
    let n: Vector3<f64> = eigen.eigenvectors.column(order[0]).into();
    let towards = Vector3::from(*eye) - Vector3::from(*p);
    let n = if n.dot(&towards) < 0.0 { -n } else { n };
    checked_normal(&[n.x, n.y, n.z])
}

/// The largest ratio of the least to the middle spread of a plane's neighbours.
const PLANAR: f64 = 0.05;

fn cross(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: &[f64; 3]) -> [f64; 3] {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    a.map(|v| v / n)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dot(a: &[f64; 3], b: &[f64; 3]) -> f64 {
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }

    #[test]
    fn tangents_are_an_orthonormal_frame_for_any_normal() {
        for n in [
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.6, 0.0, -0.8],
            [0.577_350_269, 0.577_350_269, 0.577_350_269],
        ] {
            let [t1, t2] = tangents(&n);
            for (a, b) in [(&t1, &n), (&t2, &n), (&t1, &t2)] {
                assert!(dot(a, b).abs() < 1e-9, "{n:?}: {a:?} . {b:?}");
            }
            for t in [&t1, &t2] {
                assert!((dot(t, t) - 1.0).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn camera_normals_face_the_camera_and_skip_edges() {
        // The plane x = 0 seen from +x, and beside it the edge where it meets y = 0.
        let mut cloud = Vec::new();
        for i in 0..20 {
            for j in 0..20 {
                let (u, v) = (f64::from(i) * 0.004, f64::from(j) * 0.004);
                cloud.push([0.0, u, v]);
                cloud.push([-u - 0.004, 0.0, v]);
            }
        }
        let flat = [0.0, 0.06, 0.04];
        let edge = [0.0, 0.0, 0.04];
        let found = camera_normals(&cloud, &[flat, edge], &[0.5, 0.1, 0.04], 2);
        assert_eq!(found.len(), 1, "{found:?}");
        let (p, n) = found[0];
        assert_eq!(p, flat);
        assert!(n[0] > 0.999, "{n:?}");
        assert!(camera_normals(&cloud, &[flat], &[0.5, 0.1, 0.04], 0).is_empty());
    }

    #[test]
    fn the_normal_row_only_when_asked() {
        let mut config = NormalsConfig {
            tactile: true,
            along_normal: false,
            tangents: Tangents::Both,
            camera_budget: 0,
        };
        let rows = slope_observations([0.0; 3], [0.0, 0.0, 1.0], 30.0, None, &config);
        assert_eq!(rows.len(), 2);
        assert!(rows.iter().all(|o| o.target == 0.0));
        config.along_normal = true;
        let rows = slope_observations([0.0; 3], [0.0, 0.0, 1.0], 30.0, None, &config);
        assert_eq!(rows.len(), 3);
        assert_eq!(rows[2].target, 30.0);
        assert_eq!(rows[2].along, Some([0.0, 0.0, 1.0]));
        assert_eq!(checked_normal(&[0.0, 0.0, 2.0]), Some([0.0, 0.0, 1.0]));
        assert_eq!(checked_normal(&[0.0; 3]), None);
        assert_eq!(checked_normal(&[f64::NAN, 0.0, 1.0]), None);
    }
}
