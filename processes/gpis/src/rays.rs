//! Free space from the camera: every ray crossed empty space before its hit, so points along
//! it (a few offsets back from the hit towards the camera, nearer the hit where the surface
//! is in doubt) are outside the object. Only the points the camera model gets wrong (mean
//! below `below_mean`: it holds them inside or on the surface) carry news; the most wrong
//! ones, up to a budget, become free-space observations. This is what carves the cavity of a
//! cup or the opening of a bowl the camera looked into.

use serde::{Deserialize, Serialize};

use crate::error::GpisError;
use crate::model::Gpis;
use crate::observation::{Kind, Observation};
use crate::support::CameraView;

/// Settings of the camera's free space.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RaysConfig {
    /// Free-space points added at most per camera cloud (0: none).
    pub budget: usize,
    /// Distances back from each hit towards the camera, metres.
    pub offsets_m: [f64; 4],
    /// A point along a ray is news when the camera model's mean there is below this (0: the
    /// model holds it inside).
    pub below_mean: f64,
    /// A point nearer than this to any camera point is skipped, metres: it may be the surface
    /// within the depth noise.
    pub clearance_m: f64,
    /// When the camera's rays crossed the cloud's centroid (a bowl's or a cup's, in the
    /// cavity), the -1 anchor there would contradict them: the inside anchors are then points
    /// this far behind the hits along their rays instead, metres (within the material of a
    /// wall a few millimetres thick).
    pub inside_m: f64,
    /// At most this many such inside anchors, spread evenly over the hits.
    pub inside_budget: usize,
}

impl Default for RaysConfig {
    fn default() -> Self {
        Self {
            budget: 0,
            offsets_m: [0.008, 0.016, 0.032, 0.064],
            below_mean: 0.0,
            clearance_m: 0.006,
            inside_m: 0.003,
            inside_budget: 48,
        }
    }
}

impl RaysConfig {
    /// Refuses values that place no point or a point at the hit, naming the field.
    pub fn check(&self) -> Result<(), GpisError> {
        let bad = |field, problem: String| Err(GpisError::Config { field, problem });
        if self.budget > 4096 {
            return bad(
                "rays.budget",
                format!("{} must be at most 4096", self.budget),
            );
        }
        if self.offsets_m.iter().any(|o| !(o.is_finite() && *o > 0.0)) {
            return bad(
                "rays.offsets_m",
                format!("{:?} must be positive distances", self.offsets_m),
            );
        }
        if !self.below_mean.is_finite() {
            return bad(
                "rays.below_mean",
                format!("{} must be finite", self.below_mean),
            );
        }
        if !(self.clearance_m.is_finite() && self.clearance_m >= 0.0) {
            return bad(
                "rays.clearance_m",
                format!("{} must be zero or positive", self.clearance_m),
            );
        }
        if !(self.inside_m.is_finite() && self.inside_m > 0.0) {
            return bad(
                "rays.inside_m",
                format!("{} must be a positive distance", self.inside_m),
            );
        }
        if !(1..=1024).contains(&self.inside_budget) {
            return bad(
                "rays.inside_budget",
                format!("{} must be within 1..=1024", self.inside_budget),
            );
        }
        Ok(())
    }
}

/// The vector from `from` to `to` and its length: each ray's direction and reach.
fn span(from: &[f64; 3], to: &[f64; 3]) -> ([f64; 3], f64) {
    let d = [0, 1, 2].map(|a| to[a] - from[a]);
    (d, d.iter().map(|x| x * x).sum::<f64>().sqrt())
}

/// Whether a ray from `camera` to one of `hits` passed within `clearance` of `q` before
/// reaching its hit (the last `clearance` before the hit does not count: the surface may be
/// there within the noise).
pub fn seen_free(q: &[f64; 3], hits: &[[f64; 3]], camera: &CameraView, clearance: f64) -> bool {
    let e = camera.eye;
    hits.iter().any(|h| {
        let (d, length) = span(&e, h);
        if length <= clearance {
            return false;
        }
        let t = (0..3).map(|a| (q[a] - e[a]) * d[a]).sum::<f64>() / length;
        let t = t.clamp(0.0, length - clearance);
        let nearest: f64 = (0..3)
            .map(|a| (e[a] + d[a] * t / length - q[a]).powi(2))
            .sum();
        nearest < clearance * clearance
    })
}

/// The inside anchors of a scan whose centroid the rays crossed: points `inside_m` behind
/// the hits along their rays that no ray crossed, evenly spread, at most the budget.
pub fn inside_anchors(
    hits: &[[f64; 3]],
    camera: &CameraView,
    config: &RaysConfig,
) -> Vec<[f64; 3]> {
    let behind: Vec<[f64; 3]> = hits
        .iter()
        .filter_map(|h| {
            let (d, length) = span(&camera.eye, h);
            (length > 0.0).then(|| [0, 1, 2].map(|a| h[a] + d[a] * config.inside_m / length))
        })
        .filter(|p| !seen_free(p, hits, camera, config.inside_m))
        .collect();
    let stride = behind.len().div_ceil(config.inside_budget).max(1);
    behind.into_iter().step_by(stride).collect()
}

/// The free-space observations of the rays from `camera` to each of `hits` that `model` (the
/// camera model) gets most wrong, at most the budget, most wrong first, each with a target
/// that grows with its distance from the hit (`unit` metres per target unit, the scene's
/// margin: [`Observation::at_distance`]). None when the camera sits inside the scene box (no
/// real camera does; a driver that sent no pose did).
pub fn free_space(
    model: &Gpis,
    hits: &[[f64; 3]],
    camera: &CameraView,
    config: &RaysConfig,
    unit: f64,
) -> Vec<Observation> {
    if config.budget == 0 || model.scene().contains(&camera.eye) {
        return Vec::new();
    }
    let support = model.support();
    let clear2 = config.clearance_m * config.clearance_m;
    let mut candidates: Vec<(f64, [f64; 3], f64)> = Vec::new();
    for hit in hits {
        let (to_eye, length) = span(hit, &camera.eye);
        if length <= 0.0 {
            continue;
        }
        for offset in config.offsets_m.iter().filter(|&&o| o < length) {
            let p = [0, 1, 2].map(|a| hit[a] + to_eye[a] * offset / length);
            let clear = hits
                .iter()
                .all(|h| (0..3).map(|a| (h[a] - p[a]).powi(2)).sum::<f64>() >= clear2);
            let above = support.is_none_or(|s| s.height(&p) > 0.0);
            if !(clear && above && model.scene().contains(&p)) {
                continue;
            }
            let mean = model.mean(&p);
            if mean < config.below_mean {
                candidates.push((mean, p, *offset));
            }
        }
    }
    // A stable sort: equal means keep the rays' order, so the same cloud gives the same points.
    candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
    candidates
        .into_iter()
        .take(config.budget)
        .map(|(_, point, offset)| {
            Observation::at_distance(point, Kind::CameraFreeSpace, offset, unit)
        })
        .collect()
}
