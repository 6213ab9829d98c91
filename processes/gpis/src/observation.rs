//! What the model learns from: camera points and touches on the surface (target 0), fingertips
//! that closed on nothing (free space, +1), the anchors that close the surface, and the slope
//! of the field at a touch along the directions its normal gives (derivative observations).

use std::collections::BTreeMap;

use crate::config::Noise;
use crate::kernel::ThinPlate;

/// Where an observation came from; sets its target and noise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Kind {
    /// A camera point on the near side: on the surface.
    Camera,
    /// A contact found by touch: on the surface.
    Tactile,
    /// A fingertip that closed without contact: outside the object.
    FreeSpace,
    /// A point a camera ray crossed before its hit: outside the object.
    CameraFreeSpace,
    /// A point on the scene box: outside.
    Boundary,
    /// An inside anchor: the centroid of the camera data, or (where the camera saw through
    /// the centroid) points just behind the seen surface.
    Centroid,
    /// The field's derivative at a touch along one direction of the contact's frame: zero
    /// along the tangents, the field's slope along the outward normal.
    Slope,
}

impl Kind {
    /// The implicit-surface target: -1 inside, 0 on the surface, +1 outside.
    pub fn target(self) -> f64 {
        match self {
            Kind::Camera | Kind::Tactile | Kind::Slope => 0.0,
            Kind::FreeSpace | Kind::CameraFreeSpace | Kind::Boundary => 1.0,
            Kind::Centroid => -1.0,
        }
    }

    /// The noise variance of this kind of point under `noise`.
    pub fn noise(self, noise: &Noise) -> f64 {
        match self {
            Kind::Camera => noise.camera,
            Kind::Tactile => noise.tactile,
            Kind::FreeSpace | Kind::CameraFreeSpace => noise.free_space,
            Kind::Boundary | Kind::Centroid => noise.anchor,
            Kind::Slope => noise.slope,
        }
    }
}

/// One support point of the model.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Observation {
    /// Where, world frame, metres.
    pub point: [f64; 3],
    /// What kind of point.
    pub kind: Kind,
    /// The implicit-surface value the model is fitted to there: the kind's target, or for a
    /// point known to lie at some distance from the surface, that distance in the field's
    /// units ([`Observation::at_distance`]).
    pub target: f64,
    /// For a derivative observation ([`Kind::Slope`]), the unit direction of the derivative;
    /// none for an observation of the field's value.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub along: Option<[f64; 3]>,
}

impl Observation {
    /// A point of `kind` with the kind's target.
    pub fn new(point: [f64; 3], kind: Kind) -> Self {
        Self {
            point,
            kind,
            target: kind.target(),
            along: None,
        }
    }

    /// The field's derivative at `point` along the unit `direction`, fitted to `target`
    /// (target units per metre).
    pub fn slope(point: [f64; 3], direction: [f64; 3], target: f64) -> Self {
        Self {
            point,
            kind: Kind::Slope,
            target,
            along: Some(direction),
        }
    }

    /// The covariance of this observation with the field's value at `q`: the basis function
    /// the mean is a weighted sum of.
    pub fn covariance_at(&self, kernel: &ThinPlate, q: &[f64; 3]) -> f64 {
        kernel.basis(q, &self.point, self.along.as_ref())
    }

    /// The gradient in `q` of [`Observation::covariance_at`].
    pub fn covariance_gradient_at(&self, kernel: &ThinPlate, q: &[f64; 3]) -> [f64; 3] {
        match &self.along {
            None => kernel.gradient(q, &self.point),
            Some(u) => kernel.value_slope_gradient(q, &self.point, u),
        }
    }

    /// The covariance of two observations under `kernel`.
    pub fn covariance(&self, kernel: &ThinPlate, other: &Observation) -> f64 {
        match (&self.along, &other.along) {
            (None, _) => other.covariance_at(kernel, &self.point),
            (Some(_), None) => self.covariance_at(kernel, &other.point),
            (Some(u), Some(v)) => kernel.slope_slope(&self.point, u, &other.point, v),
        }
    }

    /// The prior variance of this observation under `kernel`.
    pub fn prior_variance(&self, kernel: &ThinPlate) -> f64 {
        match self.along {
            None => kernel.prior_variance(),
            Some(_) => kernel.prior_slope_variance(),
        }
    }

    /// A point of `kind` about `distance` from the surface (outside for a positive kind, inside
    /// for a negative one), where `unit` metres make one target unit: the target grows with
    /// the distance up to the kind's full target. The ±1 field's slope is about one unit per
    /// scene margin, so a free point 8 mm off a surface gets a fraction of +1, not all of it.
    pub fn at_distance(point: [f64; 3], kind: Kind, distance: f64, unit: f64) -> Self {
        let full = kind.target();
        Self {
            point,
            kind,
            target: full * (distance / unit).min(1.0),
            along: None,
        }
    }
}

/// Reduces `points` to at most `budget` by a voxel grid: the voxel size grows until the
/// occupied voxels fit, and each voxel keeps the point nearest its points' mean. The result is
/// ordered by voxel, so the same input gives the same output.
pub fn voxel_downsample(points: &[[f64; 3]], budget: usize) -> Vec<[f64; 3]> {
    if points.len() <= budget {
        return points.to_vec();
    }
    let min = points.iter().fold([f64::INFINITY; 3], |m, p| {
        [m[0].min(p[0]), m[1].min(p[1]), m[2].min(p[2])]
    });
    let max = points.iter().fold([f64::NEG_INFINITY; 3], |m, p| {
        [m[0].max(p[0]), m[1].max(p[1]), m[2].max(p[2])]
    });
    let extent = (0..3)
        .map(|a| max[a] - min[a])
        .fold(0.0, f64::max)
        .max(1e-9);
    // Bisect the voxel size (geometrically) for the finest grid whose occupied voxels fit.
    let (mut fine, mut coarse) = (extent / budget as f64, extent * 2.0);
    let mut best = bucket(points, &min, coarse);
    for _ in 0..24 {
        let size = (fine * coarse).sqrt();
        let voxels = bucket(points, &min, size);
        if voxels.len() <= budget {
            coarse = size;
            best = voxels;
        } else {
            fine = size;
        }
    }
    best.values()
        .map(|members| representative(points, members))
        .collect()
}

fn bucket(points: &[[f64; 3]], min: &[f64; 3], size: f64) -> BTreeMap<[i64; 3], Vec<usize>> {
    let mut voxels: BTreeMap<[i64; 3], Vec<usize>> = BTreeMap::new();
    for (i, p) in points.iter().enumerate() {
        let key = [0, 1, 2].map(|a| ((p[a] - min[a]) / size).floor() as i64);
        voxels.entry(key).or_default().push(i);
    }
    voxels
}

fn representative(points: &[[f64; 3]], members: &[usize]) -> [f64; 3] {
    let n = members.len() as f64;
    let mean = members.iter().fold([0.0; 3], |m, &i| {
        [
            m[0] + points[i][0] / n,
            m[1] + points[i][1] / n,
            m[2] + points[i][2] / n,
        ]
    });
    let d2 = |p: &[f64; 3]| (0..3).map(|a| (p[a] - mean[a]).powi(2)).sum::<f64>();
    let best = members
        .iter()
        .copied()
        .min_by(|&a, &b| d2(&points[a]).total_cmp(&d2(&points[b])))
        .expect("a voxel has members");
    points[best]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downsampling_respects_the_budget_and_keeps_input_points() {
        let points: Vec<[f64; 3]> = (0..5000)
            .map(|i| {
                let t = i as f64 * 0.01;
                [t.cos() * 0.05, t.sin() * 0.05, (i % 50) as f64 * 0.002]
            })
            .collect();
        let kept = voxel_downsample(&points, 300);
        assert!(
            kept.len() <= 300 && kept.len() > 250,
            "uses most of the budget: {}",
            kept.len()
        );
        assert!(kept.iter().all(|k| points.contains(k)));
        assert_eq!(kept, voxel_downsample(&points, 300), "deterministic");
    }
}
