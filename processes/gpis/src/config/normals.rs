//! Settings of a touch's normal in the model ([`crate::normals`]).

use serde::{Deserialize, Serialize};

/// Which derivative observations a touch's normal gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NormalsConfig {
    /// Take each touch's normal (the pad's, turned out of the object) into the model.
    pub tactile: bool,
    /// Also fit the slope along the normal (one target unit per scene margin); off: only the
    /// normal's direction (the tangent slopes are zero), whatever the field's steepness.
    pub along_normal: bool,
    /// Which tangent slopes a touch's normal gives.
    pub tangents: Tangents,
    /// Camera points whose normal (fitted to their nearest camera points, turned towards the
    /// camera) enters the model the same way, spread over the seen surface (0: none).
    pub camera_budget: usize,
}

/// The tangent slopes a touch's normal gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Tangents {
    /// Both: the surface's whole orientation (two rows).
    Both,
    /// The one tangent along which the model's gradient at the touch leans off the normal, as
    /// the model stood before the touch (one row: what the model has wrong, at half the cost).
    Leaning,
}

impl Default for NormalsConfig {
    /// The leaning tangent of each touch, no slope along the normal, no camera normals: on the
    /// built-in objects that kept most of the F-score the normals gave at a third of their
    /// cost in the update, and the slope along the normal lowered it (docs/design.md).
    fn default() -> Self {
        Self {
            tactile: true,
            along_normal: false,
            tangents: Tangents::Leaning,
            camera_budget: 0,
        }
    }
}
