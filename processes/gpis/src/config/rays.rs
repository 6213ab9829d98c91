//! Settings of the camera's free space ([`crate::rays`]).

use serde::{Deserialize, Serialize};

use crate::error::GpisError;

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
