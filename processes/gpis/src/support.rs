//! The support the object stands on. A depth camera sees the table as well as the object:
//! the support is the plane a seeded RANSAC finds in the raw camera cloud (the largest plane
//! within a tilt of the world's up that nothing of the cloud lies below), refined by least
//! squares; the object is the cluster of points above it that the camera centres on. A
//! contact on that plane is a touch of the support, not of the object.

use std::collections::HashMap;

use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::GpisError;

/// Points closer than this to each other belong to one cluster, metres: a gap wider than a
/// finger's half width separates two objects.
pub const CLUSTER_GAP_M: f64 = 0.015;

/// How the support is known.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SupportMode {
    /// Found in each trial's camera cloud.
    Fit,
    /// The plane of the settings (`plane`), whatever the cloud shows.
    Given,
    /// None: every camera point is the object's, every contact an object contact.
    Off,
}

/// Settings of the support and of the object's segmentation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SupportConfig {
    /// `fit`, `given` or `off`.
    pub mode: SupportMode,
    /// With `given`: the unit normal (upwards) and the offset d of the plane n . p = d.
    pub plane: [f64; 4],
    /// A camera point at most this far from the plane is the support's, metres (two and a
    /// half standard deviations of the depth noise).
    pub inlier_m: f64,
    /// A contact at most this high above the plane is a touch of the support, metres.
    pub contact_m: f64,
    /// The support's normal leans at most this far from the world's up, degrees.
    pub max_tilt_deg: f64,
    /// RANSAC hypotheses.
    pub iterations: usize,
    /// Seed of the hypotheses' draws.
    pub seed: u64,
    /// Fewest inliers a plane needs to be the support.
    pub min_points: usize,
}

impl Default for SupportConfig {
    fn default() -> Self {
        Self {
            mode: SupportMode::Fit,
            plane: [0.0, 0.0, 1.0, 0.0],
            inlier_m: 0.005,
            contact_m: 0.005,
            max_tilt_deg: 30.0,
            iterations: 256,
            seed: 1,
            min_points: 50,
        }
    }
}

impl SupportConfig {
    /// Refuses values the fit cannot work with, naming the field.
    pub fn check(&self) -> Result<(), GpisError> {
        let bad = |field, problem: String| Err(GpisError::Config { field, problem });
        for (field, v) in [
            ("support.inlier_m", self.inlier_m),
            ("support.contact_m", self.contact_m),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(field, format!("{v} must be a positive distance"));
            }
        }
        if !(0.0..90.0).contains(&self.max_tilt_deg) {
            return bad(
                "support.max_tilt_deg",
                format!("{} must be within 0..90", self.max_tilt_deg),
            );
        }
        if !(1..=100_000).contains(&self.iterations) {
            return bad(
                "support.iterations",
                format!("{} must be within 1..=100000", self.iterations),
            );
        }
        if self.min_points < 3 {
            return bad("support.min_points", "must be at least 3".into());
        }
        if self.mode == SupportMode::Given && Plane::new(self.plane).is_none() {
            return bad(
                "support.plane",
                format!("{:?} needs a finite, non-zero normal", self.plane),
            );
        }
        Ok(())
    }
}

/// A plane n . p = d with a unit normal n pointing up, away from the support.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Plane {
    /// Unit normal, upwards.
    pub normal: [f64; 3],
    /// Offset d, metres.
    pub offset: f64,
}

impl Plane {
    /// From (normal, offset), the normal made unit and turned up; none for a zero or
    /// non-finite normal.
    pub fn new([a, b, c, d]: [f64; 4]) -> Option<Self> {
        let n = Vector3::new(a, b, c);
        let len = n.norm();
        if !(len.is_finite() && len > 1e-12 && d.is_finite()) {
            return None;
        }
        let sign = if c < 0.0 { -1.0 } else { 1.0 };
        let u = n * (sign / len);
        Some(Self {
            normal: [u.x, u.y, u.z],
            offset: d * sign / len,
        })
    }

    /// Signed height of `p` above the plane, metres.
    pub fn height(&self, p: &[f64; 3]) -> f64 {
        (0..3).map(|a| self.normal[a] * p[a]).sum::<f64>() - self.offset
    }

    /// The plane's height at (x, y): where a vertical line meets it (the normal's z is at
    /// least cos(max tilt), so never zero).
    pub fn z_at(&self, x: f64, y: f64) -> f64 {
        (self.offset - self.normal[0] * x - self.normal[1] * y) / self.normal[2]
    }

    /// As the `gpis/model` payload carries it.
    pub fn to_array(&self) -> [f64; 4] {
        [self.normal[0], self.normal[1], self.normal[2], self.offset]
    }
}

/// Where the camera was and where it looked: what picks the object's cluster and casts the
/// free-space rays.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CameraView {
    /// The camera's position, metres.
    pub eye: [f64; 3],
    /// Its unit view direction.
    pub forward: [f64; 3],
}

impl CameraView {
    /// The view of a payload's camera pose (z along the view).
    pub fn from_pose(pose: &shared_types::Pose) -> Self {
        let [x, y, z, w] = pose.orientation;
        // The rotation's third column: the camera's z axis in the world.
        let forward = [
            2.0 * (x * z + w * y),
            2.0 * (y * z - w * x),
            1.0 - 2.0 * (x * x + y * y),
        ];
        Self {
            eye: pose.position,
            forward,
        }
    }
}

/// A contact at most `contact_m` above `plane` touched the support, not the object.
pub fn touches_support(plane: &Plane, contact_m: f64, point: &[f64; 3]) -> bool {
    plane.height(point) <= contact_m
}

/// The camera cloud split into the object and its support.
#[derive(Debug, Clone, PartialEq)]
pub struct Segmented {
    /// The object's points.
    pub object: Vec<[f64; 3]>,
    /// The support, when one was found or given.
    pub plane: Option<Plane>,
    /// Points on the support.
    pub support_points: usize,
    /// Points above the support in other clusters than the object's.
    pub clutter_points: usize,
}

/// `p` as a vector.
pub(crate) fn v(p: &[f64; 3]) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

/// The support plane of `cloud` under `config`: the given one, the fitted one, or none (off,
/// or no plane with enough points that the rest of the cloud stands on).
pub fn support_plane(cloud: &[[f64; 3]], config: &SupportConfig) -> Option<Plane> {
    match config.mode {
        SupportMode::Off => None,
        SupportMode::Given => Plane::new(config.plane),
        SupportMode::Fit => fit(cloud, config),
    }
}

/// Inliers of `plane` and whether it can be the support (at most 2 % of the cloud below it).
fn score(cloud: &[[f64; 3]], plane: &Plane, tolerance: f64) -> Option<usize> {
    let (mut inliers, mut below) = (0, 0);
    for p in cloud {
        let h = plane.height(p);
        if h.abs() <= tolerance {
            inliers += 1;
        } else if h < 0.0 {
            below += 1;
        }
    }
    (below * 50 <= cloud.len()).then_some(inliers)
}

/// Seeded RANSAC over near-horizontal planes, then a least-squares refit to the inliers.
fn fit(cloud: &[[f64; 3]], config: &SupportConfig) -> Option<Plane> {
    if cloud.len() < config.min_points {
        return None;
    }
    let min_up = config.max_tilt_deg.to_radians().cos();
    let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
    let mut best: Option<(usize, Plane)> = None;
    for _ in 0..config.iterations {
        let [a, b, c] = [(); 3].map(|_| v(&cloud[rng.random_range(0..cloud.len())]));
        let n = (b - a).cross(&(c - a));
        let Some(plane) = Plane::new([n.x, n.y, n.z, n.dot(&a)]) else {
            continue;
        };
        if plane.normal[2] < min_up {
            continue;
        }
        if let Some(inliers) = score(cloud, &plane, config.inlier_m)
            && best.is_none_or(|(most, _)| inliers > most)
        {
            best = Some((inliers, plane));
        }
    }
    let (_, rough) = best?;
    let inliers: Vec<Vector3<f64>> = cloud
        .iter()
        .filter(|p| rough.height(p).abs() <= config.inlier_m)
        .map(v)
        .collect();
    let centre = inliers.iter().sum::<Vector3<f64>>() / inliers.len() as f64;
    let scatter = inliers
        .iter()
        .map(|p| (p - centre) * (p - centre).transpose())
        .sum::<Matrix3<f64>>();
    let eigen = SymmetricEigen::new(scatter);
    let (smallest, _) = eigen
        .eigenvalues
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    let n = eigen.eigenvectors.column(smallest).into_owned();
    let refined = Plane::new([n.x, n.y, n.z, n.dot(&centre)]).filter(|p| p.normal[2] >= min_up);
    let plane = refined.unwrap_or(rough);
    let count = score(cloud, &plane, config.inlier_m)?;
    (count >= config.min_points).then_some(plane)
}

/// Splits `cloud` at `plane`: the points more than `inlier_m` above it, clustered with
/// [`CLUSTER_GAP_M`]; the object is the cluster with the point nearest the camera's axis and
/// the parts in front of it that hide what joins them (`occluders`); the largest cluster
/// without a camera. Without a plane, the whole cloud is the object.
pub fn segment(
    cloud: &[[f64; 3]],
    plane: Option<Plane>,
    inlier_m: f64,
    camera: Option<&CameraView>,
) -> Segmented {
    let Some(plane) = plane else {
        return Segmented {
            object: cloud.to_vec(),
            plane: None,
            support_points: 0,
            clutter_points: 0,
        };
    };
    let above: Vec<[f64; 3]> = cloud
        .iter()
        .filter(|p| plane.height(p) > inlier_m)
        .copied()
        .collect();
    let support_points = cloud
        .iter()
        .filter(|p| plane.height(p).abs() <= inlier_m)
        .count();
    let labels = clusters(&above, CLUSTER_GAP_M);
    let chosen = match camera {
        Some(view) => above
            .iter()
            .zip(&labels)
            .min_by(|a, b| off_axis(view, a.0).total_cmp(&off_axis(view, b.0)))
            .map(|(_, &l)| l),
        None => largest(&labels),
    };
    let kept = match (camera, chosen) {
        (Some(view), Some(chosen)) => {
            crate::occluders::object_labels(view, &above, &labels, chosen)
        }
        _ => chosen.into_iter().collect(),
    };
    let object: Vec<[f64; 3]> = above
        .iter()
        .zip(&labels)
        .filter(|(_, l)| kept.contains(l))
        .map(|(p, _)| *p)
        .collect();
    Segmented {
        clutter_points: above.len() - object.len(),
        object,
        plane: Some(plane),
        support_points,
    }
}

/// Distance of `p` from the camera's optical axis, metres.
fn off_axis(view: &CameraView, p: &[f64; 3]) -> f64 {
    let d = v(p) - v(&view.eye);
    let f = v(&view.forward);
    (d - f * d.dot(&f)).norm()
}

fn largest(labels: &[usize]) -> Option<usize> {
    let mut counts: HashMap<usize, usize> = HashMap::new();
    for &l in labels {
        *counts.entry(l).or_default() += 1;
    }
    // Ties go to the lower label, so the choice does not depend on the map's order.
    counts
        .into_iter()
        .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))
        .map(|(l, _)| l)
}

/// Euclidean clusters: points within `gap` of each other share a label (a union-find over
/// the neighbours found in a hash grid of `gap` cells). Labels are the smallest index of each
/// cluster, so they do not depend on the order of the grid's map.
fn clusters(points: &[[f64; 3]], gap: f64) -> Vec<usize> {
    let cell = |p: &[f64; 3]| p.map(|x| (x / gap).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (i, p) in points.iter().enumerate() {
        grid.entry(cell(p)).or_default().push(i);
    }
    let mut parent: Vec<usize> = (0..points.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    let gap2 = gap * gap;
    for (i, p) in points.iter().enumerate() {
        let c = cell(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let Some(near) = grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz]) else {
                        continue;
                    };
                    for &j in near.iter().filter(|&&j| j > i) {
                        let d2: f64 = (0..3).map(|a| (p[a] - points[j][a]).powi(2)).sum();
                        if d2 <= gap2 {
                            let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
                            parent[ri.max(rj)] = ri.min(rj);
                        }
                    }
                }
            }
        }
    }
    (0..points.len()).map(|i| root(&mut parent, i)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A table (z = 0, 0.6 m square, 2 mm noise), a 10 cm box on it and a second one aside.
    fn scene() -> Vec<[f64; 3]> {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut noise = || (rng.random::<f64>() - 0.5) * 0.004;
        let mut out = Vec::new();
        for i in 0..60 {
            for j in 0..60 {
                let (x, y) = (-0.3 + 0.01 * f64::from(i), -0.3 + 0.01 * f64::from(j));
                out.push([x, y, noise()]);
            }
        }
        for i in 0..20 {
            for k in 1..20 {
                let (a, z) = (-0.05 + 0.005 * f64::from(i), 0.005 * f64::from(k));
                out.push([0.05 + noise(), a, z]);
                out.push([0.2 + noise(), 0.2 + a * 0.3, z * 0.5]);
            }
        }
        out
    }

    #[test]
    fn the_table_is_found_and_the_object_is_the_cluster_on_the_axis() {
        let cloud = scene();
        let config = SupportConfig::default();
        let plane = support_plane(&cloud, &config).expect("a support");
        assert!(
            plane.normal[2] > 0.999 && plane.offset.abs() < 0.001,
            "{plane:?}"
        );
        let view = CameraView {
            eye: [0.6, 0.0, 0.3],
            forward: [-0.894, 0.0, -0.447],
        };
        let s = segment(&cloud, Some(plane), config.inlier_m, Some(&view));
        assert!(s.support_points >= 3600, "{}", s.support_points);
        assert!(
            s.object.iter().all(|p| (p[0] - 0.05).abs() < 0.01),
            "the box on the axis"
        );
        assert!(s.object.len() > 300 && s.clutter_points > 300, "{s:?}");
        assert_eq!(
            s,
            segment(&cloud, Some(plane), config.inlier_m, Some(&view))
        );
    }

    #[test]
    fn an_object_alone_has_no_support_and_is_kept_whole() {
        // A box's top seen alone is a large plane, but the rest of the box lies below it.
        let cloud: Vec<[f64; 3]> = scene().into_iter().filter(|p| p[2] > 0.004).collect();
        let plane = support_plane(&cloud, &SupportConfig::default());
        assert!(plane.is_none(), "{plane:?}");
        assert_eq!(segment(&cloud, None, 0.006, None).object, cloud);
        let given = SupportConfig {
            mode: SupportMode::Given,
            plane: [0.0, 0.0, -2.0, 0.0],
            ..SupportConfig::default()
        };
        let up = support_plane(&cloud, &given).unwrap();
        assert_eq!(up.normal, [0.0, 0.0, 1.0], "turned up and made unit");
        let bad = SupportConfig {
            plane: [0.0; 4],
            ..given
        };
        assert!(
            bad.check()
                .unwrap_err()
                .to_string()
                .contains("support.plane")
        );
    }
}
