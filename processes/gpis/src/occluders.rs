//! Parts of the object the camera sees apart: a part nearer the camera hides what joins it to
//! the rest (a drill's barrel hides the top of its handle), so in 3D the two clusters lie
//! further apart than the cluster gap, though in the image they touch. Such an occluder
//! belongs to the object; a second object beside it, apart in the image too, does not.

use std::collections::BTreeMap;

use nalgebra::Vector3;

use crate::support::{CLUSTER_GAP_M, CameraView, v};

/// The cluster labels of the object: `chosen` and every cluster that, seen from `view`,
/// lies in front of one already taken where the two meet in the image (two of their points
/// within the cluster gap of each other across the line of sight, the nearer one of the
/// other cluster), taken in turn until none is left.
pub(crate) fn object_labels(
    view: &CameraView,
    points: &[[f64; 3]],
    labels: &[usize],
    chosen: usize,
) -> Vec<usize> {
    let eye = v(&view.eye);
    let rays: Vec<(Vector3<f64>, f64)> = points
        .iter()
        .map(|p| {
            let d = v(p) - eye;
            let range = d.norm().max(1e-9);
            (d / range, range)
        })
        .collect();
    let mut members: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
    for (i, &l) in labels.iter().enumerate() {
        members.entry(l).or_default().push(i);
    }
    let mut taken = vec![chosen];
    let mut others: Vec<usize> = members.keys().copied().filter(|&l| l != chosen).collect();
    // Nearer, and within the gap of the other across the line of sight.
    let hides = |i: usize, j: usize| {
        let (near, far) = (rays[i], rays[j]);
        near.1 < far.1 && (near.0 - far.0).norm() * far.1 <= CLUSTER_GAP_M
    };
    while let Some(k) = others.iter().position(|other| {
        members[other].iter().any(|&i| {
            taken
                .iter()
                .any(|t| members[t].iter().any(|&j| hides(i, j)))
        })
    }) {
        taken.push(others.remove(k));
    }
    taken.sort_unstable();
    taken
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::support::{Plane, segment};

    /// A post 10 cm tall on the table below the camera's axis and, 3 cm above its top, a bar
    /// hanging in front of it towards the camera; and a box 20 cm aside.
    fn scene() -> Vec<[f64; 3]> {
        let mut out = Vec::new();
        for i in 0..10 {
            for k in 0..20 {
                let (a, z) = (-0.02 + 0.004 * f64::from(i), 0.005 * f64::from(k) + 0.005);
                out.push([0.02, a, z]);
                out.push([0.0 + 0.004 * f64::from(i), 0.2 + a, z]);
            }
            for k in 0..10 {
                // The bar's face, 3 to 8 cm nearer the camera than the post, 13-17 cm up.
                let x = 0.05 + 0.005 * f64::from(k);
                out.push([x, -0.02 + 0.004 * f64::from(i), 0.15]);
                out.push([x, -0.02 + 0.004 * f64::from(i), 0.13]);
            }
        }
        out
    }

    #[test]
    fn a_part_in_front_of_the_object_that_hides_its_join_belongs_to_it() {
        let view = CameraView {
            eye: [0.55, 0.0, 0.35],
            forward: [-0.9, 0.0, -0.44],
        };
        let plane = Plane::new([0.0, 0.0, 1.0, 0.0]);
        let s = segment(&scene(), plane, 0.003, Some(&view));
        let (post, bar) = (
            s.object.iter().filter(|p| p[2] < 0.11).count(),
            s.object.iter().filter(|p| p[2] > 0.12).count(),
        );
        assert!(post == 200 && bar == 200, "post {post}, bar {bar}");
        // The box aside stays clutter: apart in the image too.
        assert_eq!(s.clutter_points, 200);
        assert!(s.object.iter().all(|p| p[1] < 0.1));
    }
}
