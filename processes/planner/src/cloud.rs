//! What the samplers know of the object before any touch: the camera cloud, the estimated
//! centre, and from them the seen surface's points and normals, its top and its support.

use nalgebra::{Matrix3, Vector3};

/// Camera points a surface normal is fitted to.
const NORMAL_NEIGHBOURS: usize = 16;

/// The camera cloud was empty: a sampler has nothing to be near.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the grasp samplers need at least one camera point")]
pub struct NoCameraPoints;

/// The camera cloud and the object's estimated centre.
#[derive(Debug, Clone)]
pub struct CloudSurface {
    points: Vec<[f64; 3]>,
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
        Ok(Self {
            points: camera,
            centre,
            top,
            floor,
        })
    }

    /// The camera points.
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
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
        self.nearest_k(p, 1)[0]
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

/// `n` mirrored as [`CloudSurface::across`] mirrors points: the far side's normal.
pub fn mirrored_normal(n: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(-n.x, -n.y, n.z)
}

#[cfg(test)]
mod tests {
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
        assert!(CloudSurface::new(vec![], centre).is_err());
    }
}
