//! The shape model of Glance: a Gaussian-process implicit surface (GPIS) over the scene box.
//! Camera points and touches are surface points (0), fingertips that found nothing are outside
//! (+1), the scene box is outside and the data's centroid inside, so the zero level set is a
//! closed surface. Observations extend the Cholesky factor in O(n^2) each.

#![warn(missing_docs)]

mod block;
pub mod cholesky;
pub mod com;
pub mod config;
pub mod error;
pub mod kernel;
pub mod mesh;
pub mod metrics;
pub mod model;
pub mod normals;
pub mod observation;
mod occluders;
pub mod ply;
pub mod rays;
pub mod scan;
pub mod scene;
pub mod snapshot;
pub mod support;
pub mod tracked;
pub mod tracker;
pub mod trial_log;

pub use block::Prediction;
pub use com::{CentreOfMass, CentreOfMassGrid, centre_of_mass, centre_of_mass_or_stop};
pub use config::{GpisConfig, Noise, NormalsConfig, RaysConfig, Tangents};
pub use error::GpisError;
pub use mesh::{SurfaceMesh, extract, level_set};
pub use metrics::{SurfaceDistance, surface_distance, trimesh};
pub use model::Gpis;
pub use observation::{Kind, Observation, voxel_downsample};
pub use scan::{Scan, checked_cloud};
pub use scene::SceneBox;
pub use support::{
    CameraView, Plane, Segmented, SupportConfig, SupportMode, segment, support_plane,
};
pub use tracked::{Stopped, TrackedPoints};
pub use tracker::{TrackError, Tracker};
