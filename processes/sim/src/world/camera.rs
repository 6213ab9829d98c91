//! The fixed depth camera: a pinhole ray grid cast through the scene (rapier's query
//! pipeline, so the hand or table occlude), with Gaussian depth noise along each ray. Like a
//! real depth camera it returns every hit within its range, the table's too (`keep =
//! "scene"`); `keep = "object"` keeps the hits on the object's exact mesh alone, a depth image
//! with its segmentation, as the simulator did before the pipeline segmented the cloud.

use rand_distr::{Distribution, Normal};
use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::*;
use shared_types::point_cloud::CLOUD_CAPACITY;

use super::SimWorld;
use crate::config::CameraKeep;

/// Camera pose looking from `eye` at `target` (z up), in the payload convention: x right,
/// y down, z along the view.
pub fn camera_pose(eye: Vector, target: Vector) -> Pose {
    let forward = (target - eye).normalize();
    let up = if forward.cross(Vector::Z).length() < 1e-3 {
        Vector::Y
    } else {
        Vector::Z
    };
    let right = forward.cross(up).normalize();
    let down = forward.cross(right);
    let rotation = rapier3d::math::Rotation::from_mat3(&rapier3d::glamx::Mat3::from_cols(
        right, down, forward,
    ));
    Pose::from_parts(eye, rotation)
}

impl SimWorld {
    /// The camera's points (at most the cloud capacity, evenly thinned) and its pose.
    pub fn capture(&mut self) -> (Vec<[f32; 3]>, nalgebra::Isometry3<f64>) {
        let c = self.config.camera;
        let eye = Vector::from(c.position);
        let pose = camera_pose(eye, Vector::from(c.target));
        let focal = (c.width as f32 / 2.0) / (c.fov_deg.to_radians() / 2.0).tan();
        let noise = Normal::new(0.0, c.noise_sd).expect("checked config");
        let query = self
            .physics
            .query_pipeline_with_filter(QueryFilter::new().exclude_collider(self.object_collider));
        let mut hits = Vec::new();
        for v in 0..c.height {
            for u in 0..c.width {
                let dir = Vector::new(
                    u as f32 + 0.5 - c.width as f32 / 2.0,
                    v as f32 + 0.5 - c.height as f32 / 2.0,
                    focal,
                )
                .normalize();
                let ray = Ray::new(eye, pose.rotation * dir);
                if let Some((h, toi)) = query.cast_ray(&ray, c.max_range_m, true)
                    && (h == self.object_mesh_collider
                        || (c.keep == CameraKeep::Scene && h == self.table_collider))
                {
                    hits.push((ray, toi));
                }
            }
        }
        let stride = hits.len().div_ceil(CLOUD_CAPACITY).max(1);
        let points = hits
            .iter()
            .step_by(stride)
            .map(|(ray, toi)| {
                let depth = toi + noise.sample(&mut self.rng);
                (ray.origin + ray.dir * depth).to_array()
            })
            .collect();
        (points, crate::convert::to_isometry(&pose))
    }
}
