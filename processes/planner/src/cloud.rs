//! What the samplers know of the object before any touch: the camera cloud, the estimated
//! centre, and from them the seen surface's points and normals, its top and its support.

use nalgebra::{Matrix3, Vector3};

/// Camera points a surface normal is fitted to.
const NORMAL_NEIGHBOURS: usize = 16;

/// A seen point whose normal leans further from horizontal than this (|z| of the unit normal)
/// is no pinch anchor: a pinch at its height closes across the object's top or underside.
const STEEPEST_ANCHOR_NORMAL_Z: f64 = 0.5;

/// Radius of the tube around a line that [`CloudSurface::reach_along`] counts camera points
/// in, metres: about a finger's half width.
const REACH_TUBE_M: f64 = 0.015;

/// A stretch this long without camera points, seen from above along a line across an object
/// lying flat, is free space: its seen top ends there (the inside of a ring, the gap between
/// two legs), metres. Wider than a finger is thick.
const GAP_M: f64 = 0.02;

/// The camera cloud was empty: a sampler has nothing to be near.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the grasp samplers need at least one camera point")]
pub struct NoCameraPoints;

/// The camera cloud and the object's estimated centre.
#[derive(Debug, Clone)]
pub struct CloudSurface {
    points: Vec<[f64; 3]>,
    anchors: Vec<[f64; 3]>,
    centre: [f64; 3],
    /// The highest camera point: the object's top as seen.
    pub top: f64,
    /// The lowest camera point: the support the object stands on.
    pub floor: f64,
}

fn v(p: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

impl CloudSurface {
    /// The surface seen as `camera` around `centre`; refuses an empty cloud.
    pub fn new(camera: Vec<[f64; 3]>, centre: [f64; 3]) -> Result<Self, NoCameraPoints> {
        if camera.is_empty() {
            return Err(NoCameraPoints);
        }
        let top = camera
            .iter()
            .map(|p| p[2])
            .fold(f64::NEG_INFINITY, f64::max);
        let floor = camera.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
        let mut surface = Self {
            points: camera,
            anchors: Vec::new(),
            centre,
            top,
            floor,
        };
        surface.anchors = surface
            .points
            .iter()
            .filter(|p| surface.normal_near(p).z.abs() <= STEEPEST_ANCHOR_NORMAL_Z)
            .copied()
            .collect();
        if surface.anchors.is_empty() {
            surface.anchors = surface.points.clone();
        }
        Ok(surface)
    }

    /// The camera points.
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }

    /// The camera points a pinch may start from: those on surface that faces sideways (all
    /// points when none does).
    pub fn anchors(&self) -> &[[f64; 3]] {
        &self.anchors
    }

    /// The camera point of [`CloudSurface::anchors`] nearest `p`.
    pub fn nearest_anchor(&self, p: &[f64; 3]) -> [f64; 3] {
        nearest_in(&self.anchors, p)
    }

    /// How far the seen surface reaches from `p` along `dir` and against it, the shorter of
    /// the two, metres: over the camera points in a finger-wide tube around the line through
    /// `p` along `dir` (unit). It tells whether two fingers side by side along `dir` both
    /// land on the object.
    pub fn reach_along(&self, p: &[f64; 3], dir: &Vector3<f64>) -> f64 {
        let (mut ahead, mut behind) = (0.0f64, 0.0f64);
        for q in &self.points {
            let d = v(q) - v(p);
            let along = d.dot(dir);
            let off = d - dir * along;
            if off.norm() <= REACH_TUBE_M {
                ahead = ahead.max(along);
                behind = behind.max(-along);
            }
        }
        ahead.min(behind)
    }

    /// The camera points nearest `p`, nearest first.
    fn nearest_k(&self, p: &[f64; 3], k: usize) -> Vec<[f64; 3]> {
        let mut by_distance: Vec<(f64, [f64; 3])> = self
            .points
            .iter()
            .map(|q| ((v(q) - v(p)).norm_squared(), *q))
            .collect();
        let k = k.min(by_distance.len());
        by_distance.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0));
        by_distance.truncate(k);
        by_distance.sort_by(|a, b| a.0.total_cmp(&b.0));
        by_distance.into_iter().map(|(_, q)| q).collect()
    }

    /// The camera point nearest `p`: where a point near the cloud lands on the seen surface.
    pub fn nearest(&self, p: &[f64; 3]) -> [f64; 3] {
        nearest_in(&self.points, p)
    }

    /// The outward normal of the seen surface near `p`: the least-spread direction of its
    /// nearest camera points, turned away from the centre (straight out from the centre when
    /// the points do not span a plane).
    pub fn normal_near(&self, p: &[f64; 3]) -> Vector3<f64> {
        let near: Vec<Vector3<f64>> = self.nearest_k(p, NORMAL_NEIGHBOURS).iter().map(v).collect();
        let mean = near.iter().sum::<Vector3<f64>>() / near.len() as f64;
        let outward = (mean - v(&self.centre))
            .try_normalize(1e-9)
            .unwrap_or_else(Vector3::z);
        if near.len() < 3 {
            return outward;
        }
        let mut scatter = Matrix3::zeros();
        for q in &near {
            let d = q - mean;
            scatter += d * d.transpose();
        }
        let eigen = scatter.symmetric_eigen();
        let least = eigen.eigenvalues.imin();
        let normal: Vector3<f64> = eigen.eigenvectors.column(least).into();
        if normal.dot(&outward) < 0.0 {
            -normal
        } else {
            normal
        }
    }

    /// Where a pinch from the seen point `p` into the surface there meets the far side: `p`
    /// mirrored in the vertical plane through the centre square to the surface's horizontal
    /// normal at `p`, at its own height. On a round object that is the point across the
    /// centre; on a box face it is straight through, not diagonally to an edge.
    pub fn opposite(&self, p: &[f64; 3]) -> [f64; 3] {
        self.through(p, |_, mirrored| mirrored)
    }

    /// [`CloudSurface::opposite`] on an object lying flat, whose top the camera sees whole:
    /// no further than the seen top runs from `p` along the pinch's line. On a curved bar
    /// that is across the bar, where the mirror through the centre would reach across the
    /// ring.
    pub fn opposite_on_flat(&self, p: &[f64; 3]) -> [f64; 3] {
        self.through(p, |into, mirrored| {
            self.run_along(p, into).clamp(0.0, mirrored.max(0.0))
        })
    }

    /// The point `depth(into, mirrored)` from `p` into the surface along its horizontal
    /// normal, at `p`'s height, `mirrored` being the depth of the mirror through the centre.
    fn through(&self, p: &[f64; 3], depth: impl Fn(&Vector3<f64>, f64) -> f64) -> [f64; 3] {
        let n = self.normal_near(p);
        let Some(h) = Vector3::new(n.x, n.y, 0.0).try_normalize(1e-3) else {
            return self.across(p);
        };
        let mirrored = 2.0 * (v(p) - v(&self.centre)).dot(&h);
        let q = v(p) - h * depth(&-h, mirrored);
        [q.x, q.y, p[2]]
    }

    /// How far the seen surface runs from `p` along the horizontal unit `dir` without a gap
    /// of [`GAP_M`], metres, seen from above: over the camera points in a finger-wide strip
    /// along the line, at any height.
    pub fn run_along(&self, p: &[f64; 3], dir: &Vector3<f64>) -> f64 {
        let mut ahead: Vec<f64> = self
            .points
            .iter()
            .filter_map(|q| {
                let d = v(q) - v(p);
                let flat = Vector3::new(d.x, d.y, 0.0);
                let along = flat.dot(dir);
                (along > 0.0 && (flat - dir * along).norm() <= REACH_TUBE_M).then_some(along)
            })
            .collect();
        ahead.sort_by(f64::total_cmp);
        let mut reach = 0.0;
        for along in ahead {
            if along - reach > GAP_M {
                break;
            }
            reach = along;
        }
        reach
    }

    /// `p` mirrored through the vertical line through the centre, at its own height: where
    /// a pinch from `p` through the centre meets the far side of a symmetric object.
    pub fn across(&self, p: &[f64; 3]) -> [f64; 3] {
        [
            2.0 * self.centre[0] - p[0],
            2.0 * self.centre[1] - p[1],
            p[2],
        ]
    }
}

/// The point of `points` (not empty) nearest `p`, the first of equally near ones.
fn nearest_in(points: &[[f64; 3]], p: &[f64; 3]) -> [f64; 3] {
    *points
        .iter()
        .min_by(|a, b| {
            (v(a) - v(p))
                .norm_squared()
                .total_cmp(&(v(b) - v(p)).norm_squared())
        })
        .expect("a cloud surface has at least one point")
}

/// `n` mirrored as [`CloudSurface::across`] and [`CloudSurface::opposite`] mirror points:
/// the far side's normal.
pub fn mirrored_normal(n: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(-n.x, -n.y, n.z)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    #[test]
    fn a_seen_hemisphere_gives_outward_normals_and_its_mirror_the_far_side() {
        // The half of a 5 cm sphere facing +x.
        let centre = [0.0, 0.0, 0.1];
        let cloud: Vec<[f64; 3]> = (0..30)
            .flat_map(|i| {
                (0..30).map(move |j| {
                    let a = (i as f64 / 29.0 - 0.5) * std::f64::consts::PI;
                    let e = (j as f64 / 29.0 - 0.5) * std::f64::consts::PI;
                    [
                        0.05 * e.cos() * a.cos(),
                        0.05 * e.cos() * a.sin(),
                        0.1 + 0.05 * e.sin(),
                    ]
                })
            })
            .collect();
        let surface = CloudSurface::new(cloud, centre).unwrap();
        let p = [0.05 * 0.5f64.cos(), 0.0, 0.1 + 0.05 * 0.5f64.sin()];
        let n = surface.normal_near(&p);
        let want = Vector3::new(0.5f64.cos(), 0.0, 0.5f64.sin());
        assert!(n.dot(&want) > 0.99, "normal {n:?}, want {want:?}");
        let far = surface.across(&p);
        assert!((far[0] + p[0]).abs() < 1e-12 && far[2] == p[2]);
        assert!(mirrored_normal(&n).x < -0.8);
        assert!(
            (v(&surface.nearest(&[0.08, 0.0, 0.1])) - Vector3::new(0.05, 0.0, 0.1)).norm() < 0.004
        );
        assert!((surface.top - 0.15).abs() < 1e-9 && (surface.floor - 0.05).abs() < 1e-9);
        let opposite = surface.opposite(&p);
        assert!(
            (v(&opposite) - v(&far)).norm() < 0.003,
            "{opposite:?} vs {far:?}"
        );
        assert!(CloudSurface::new(vec![], centre).is_err());
    }

    #[test]
    fn a_box_face_is_pinched_straight_through_and_its_top_is_no_anchor() {
        // The +x face and the top of a box 8 cm deep (x), 16 cm wide (y), 10 cm tall.
        let mut cloud: Vec<[f64; 3]> = (0..17)
            .flat_map(|i| (0..11).map(move |j| [0.04, -0.08 + 0.01 * i as f64, 0.01 * j as f64]))
            .collect();
        cloud.extend((0..9).flat_map(|i| {
            (0..17).map(move |j| [-0.04 + 0.01 * i as f64, -0.08 + 0.01 * j as f64, 0.1])
        }));
        let surface = CloudSurface::new(cloud, [0.0, 0.0, 0.05]).unwrap();
        let p = [0.04, 0.05, 0.05];
        let opposite = surface.opposite(&p);
        assert!(
            (v(&opposite) - Vector3::new(-0.04, 0.05, 0.05)).norm() < 0.002,
            "{opposite:?}: not straight through"
        );
        // The point across the centre would be the diagonal one.
        assert!((v(&surface.across(&p)) - Vector3::new(-0.04, -0.05, 0.05)).norm() < 1e-12);
        assert!(
            surface
                .anchors()
                .iter()
                .all(|a| a[2] < 0.1 - 1e-9 || a[0] > 0.035)
        );
        assert!(surface.anchors().iter().any(|a| a[2] > 0.05));
        // 3 cm to the face's edge one way, 13 cm the other.
        let a = surface.reach_along(&p, &Vector3::y());
        assert!((a - 0.03).abs() < 1e-9, "reach {a}");
    }

    /// What a camera on +x sees of a bar 30 mm wide and 34 mm tall lying flat, curved
    /// through 110 degrees about the z axis at radii 75 to 105 mm: its top and its outer wall
    /// on the camera's side, and their mean (the centre as the pipeline estimates it).
    pub(crate) fn flat_bar() -> (Vec<[f64; 3]>, [f64; 3]) {
        let (inner, outer, height) = (0.075, 0.105, 0.034);
        let at = |r: f64, a: f64, z: f64| [r * a.cos(), r * a.sin(), z];
        let arc = |k: usize| (k as f64 / 59.0 - 0.5) * 110f64.to_radians();
        let mut cloud: Vec<[f64; 3]> = (0..60)
            .flat_map(|k| {
                (0..8).map(move |i| at(inner + (outer - inner) * i as f64 / 7.0, arc(k), height))
            })
            .collect();
        cloud.extend(
            (0..60).flat_map(|k| {
                (0..8).map(move |j| at(outer, arc(k), 0.004 + 0.028 * j as f64 / 7.0))
            }),
        );
        let n = cloud.len() as f64;
        let centre = [0, 1, 2].map(|d| cloud.iter().map(|p| p[d]).sum::<f64>() / n);
        (cloud, centre)
    }

    #[test]
    fn across_a_bar_lying_flat_the_pinch_ends_where_its_seen_top_does() {
        let (cloud, centre) = flat_bar();
        let surface = CloudSurface::new(cloud, centre).unwrap();
        // The outer wall's middle, and near one end of the bar.
        for a in [0.0, 0.9f64] {
            let p = surface.nearest(&[0.105 * a.cos(), 0.105 * a.sin(), 0.018]);
            let far = surface.opposite_on_flat(&p);
            let width = (v(&far) - v(&p)).norm();
            assert!(
                (0.025..0.035).contains(&width),
                "{p:?} -> {far:?}: {width} m across"
            );
            // The mirror through the centre reaches past the inner wall.
            let mirrored = (v(&surface.opposite(&p)) - v(&p)).norm();
            assert!(mirrored > width + 0.01, "{mirrored} vs {width}");
        }
    }
}
