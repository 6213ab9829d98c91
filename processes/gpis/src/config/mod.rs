//! Settings of the shape model, every value with its unit.

use serde::{Deserialize, Serialize};

mod normals;
mod rays;

pub use normals::{NormalsConfig, Tangents};
pub use rays::RaysConfig;

use crate::error::GpisError;
use crate::support::SupportConfig;

/// Observation noise variances, in squared target units (targets are -1, 0, +1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Noise {
    /// Noise variance of camera points.
    pub camera: f64,
    /// Noise variance of tactile contacts.
    pub tactile: f64,
    /// Noise variance of free-space points.
    pub free_space: f64,
    /// The +1 points on the scene box and the -1 centroid point.
    pub anchor: f64,
    /// Derivative observations from a touch's normal, relative to the square of the field's
    /// slope (one target unit per scene margin): 1e-4 is a slope sd of 1 % of it. Tighter than
    /// the simulated pads' normals (a median 2-4 degrees off the truth), and as good as 1e-3
    /// on the built-in objects, but the model's normal at a touch then follows the touch's.
    pub slope: f64,
}

/// How the model is built. A settings file may give any part of it: what it leaves out keeps
/// its default.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GpisConfig {
    /// Observation noise per kind of point.
    pub noise: Noise,
    /// Camera points kept after voxel downsampling, at most.
    pub voxel_budget: usize,
    /// Scene box margin around the camera cloud, metres: at least `margin_min_m`, and
    /// `margin_ratio` times the cloud's largest horizontal extent (the hidden side lies behind
    /// the seen one and can be about as deep as the object is wide; its height is seen).
    pub margin_min_m: f64,
    /// See `margin_min_m`.
    pub margin_ratio: f64,
    /// The box ends this far below the lowest camera point, metres: the object stands on a
    /// support there and nothing below it is the object, so the model must not put any there.
    pub floor_margin_m: f64,
    /// +1 points per box edge (a grid of this many squared on each face).
    pub boundary_per_edge: usize,
    /// Cells per axis of the centre-of-mass grid.
    pub com_grid: usize,
    /// Cells per axis of the mesh grid.
    pub mesh_grid: usize,
    /// Most support points the model may hold (the `gpis/model` payload capacity).
    pub capacity: usize,
    /// The support the object stands on, and the object's segmentation from it.
    pub support: SupportConfig,
    /// Free space along the camera's rays.
    pub rays: RaysConfig,
    /// A touch's normal as derivative observations.
    pub normals: NormalsConfig,
}

impl Default for Noise {
    fn default() -> Self {
        Self {
            camera: 1e-4,
            tactile: 1e-6,
            free_space: 1e-4,
            anchor: 1e-3,
            slope: 1e-4,
        }
    }
}

impl Default for GpisConfig {
    fn default() -> Self {
        Self {
            noise: Noise::default(),
            voxel_budget: 400,
            margin_min_m: 0.03,
            margin_ratio: 0.6,
            floor_margin_m: 0.01,
            boundary_per_edge: 5,
            com_grid: 16,
            mesh_grid: 40,
            capacity: shared_types::gpis::GPIS_CAPACITY,
            support: SupportConfig::default(),
            rays: RaysConfig::default(),
            normals: NormalsConfig::default(),
        }
    }
}

impl GpisConfig {
    /// Refuses values the model cannot work with.
    pub fn check(&self) -> Result<(), GpisError> {
        let bad = |field, problem: String| Err(GpisError::Config { field, problem });
        for (field, v) in [
            ("noise.camera", self.noise.camera),
            ("noise.tactile", self.noise.tactile),
            ("noise.free_space", self.noise.free_space),
            ("noise.anchor", self.noise.anchor),
            ("noise.slope", self.noise.slope),
        ] {
            if v.is_nan() || v <= 0.0 || v.is_infinite() {
                return bad(field, format!("{v} must be a positive variance"));
            }
        }
        if !(self.margin_min_m > 0.0 && self.margin_min_m.is_finite()) {
            return bad(
                "margin_min_m",
                format!("{} must be positive", self.margin_min_m),
            );
        }
        if !(self.margin_ratio >= 0.0 && self.margin_ratio.is_finite()) {
            return bad(
                "margin_ratio",
                format!("{} must be zero or positive", self.margin_ratio),
            );
        }
        if !(self.floor_margin_m >= 0.0 && self.floor_margin_m.is_finite()) {
            return bad(
                "floor_margin_m",
                format!("{} must be zero or positive", self.floor_margin_m),
            );
        }
        if self.voxel_budget == 0 {
            return bad("voxel_budget", "must be at least 1".into());
        }
        if self.boundary_per_edge < 2 {
            return bad(
                "boundary_per_edge",
                "must be at least 2 (the corners)".into(),
            );
        }
        for (field, v) in [("com_grid", self.com_grid), ("mesh_grid", self.mesh_grid)] {
            if !(4..=256).contains(&v) {
                return bad(field, format!("{v} must be within 4..=256"));
            }
        }
        // The box anchors: the n^3 lattice less its inside (n-2)^3, and the centroid point.
        let n = self.boundary_per_edge;
        let anchors = n.pow(3) - (n - 2).pow(3) + self.rays.inside_budget;
        let first = self.voxel_budget + anchors + self.rays.budget;
        if self.capacity < first {
            return bad(
                "capacity",
                format!(
                    "{} cannot hold a camera cloud of voxel_budget = {} points, the {anchors} \
                     box anchors and rays.budget = {} free-space points: it must be at least \
                     {first}",
                    self.capacity, self.voxel_budget, self.rays.budget
                ),
            );
        }
        self.support.check()?;
        self.rays.check()?;
        if self.capacity == 0 || self.capacity > shared_types::gpis::GPIS_CAPACITY {
            return bad(
                "capacity",
                format!(
                    "{} must be within 1..={}",
                    self.capacity,
                    shared_types::gpis::GPIS_CAPACITY
                ),
            );
        }
        Ok(())
    }
}

impl glance_runtime::Settings for GpisConfig {
    type Error = GpisError;
    fn check(&self) -> Result<(), GpisError> {
        GpisConfig::check(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_config_is_the_default() {
        let text = include_str!("../../../../configs/gpis.toml");
        let parsed: GpisConfig = toml::from_str(text).unwrap();
        assert_eq!(parsed, GpisConfig::default());
        parsed.check().unwrap();
    }

    #[test]
    fn bad_values_name_their_field() {
        let mut c = GpisConfig::default();
        c.noise.tactile = -1.0;
        assert!(c.check().unwrap_err().to_string().contains("noise.tactile"));
        let c = GpisConfig {
            mesh_grid: 2,
            ..GpisConfig::default()
        };
        assert!(c.check().unwrap_err().to_string().contains("mesh_grid"));
        let c = GpisConfig {
            capacity: 300,
            ..GpisConfig::default()
        };
        let e = c.check().unwrap_err().to_string();
        assert!(e.contains("capacity") && e.contains("voxel_budget"), "{e}");
        let partial: GpisConfig = toml::from_str("[noise]\ncamera = 2e-4").unwrap();
        assert_eq!(partial.noise.tactile, GpisConfig::default().noise.tactile);
        assert_eq!(partial.mesh_grid, GpisConfig::default().mesh_grid);
        let e = toml::from_str::<GpisConfig>("colour = 1")
            .unwrap_err()
            .to_string();
        assert!(e.contains("colour"), "{e}");
    }
}
