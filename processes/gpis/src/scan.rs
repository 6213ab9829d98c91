//! A trial's first model, from what its camera gave: the object's points (checked), the
//! support they stand on and where the camera looked from.

use crate::config::GpisConfig;
use crate::error::GpisError;
use crate::model::Gpis;
use crate::normals::{camera_normals, slope_observations};
use crate::observation::{Kind, Observation, voxel_downsample};
use crate::scene::SceneBox;
use crate::support::{CameraView, Plane};

/// What a trial's camera gave the model: the object's points, the support they stand on and
/// where the camera looked from.
#[derive(Debug, Clone, Copy)]
pub struct Scan<'a> {
    /// The object's camera points (segmented from the support).
    pub object: &'a [[f64; 3]],
    /// The support, when known.
    pub support: Option<Plane>,
    /// The camera, when known: its rays crossed free space before each hit.
    pub camera: Option<CameraView>,
}

fn to_f64(p: &[f32; 3]) -> [f64; 3] {
    [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])]
}

/// Checks a camera cloud and converts it to f64.
pub fn checked_cloud(points: &[[f32; 3]]) -> Result<Vec<[f64; 3]>, GpisError> {
    if points.is_empty() {
        return Err(GpisError::EmptyCloud);
    }
    points
        .iter()
        .enumerate()
        .map(|(index, p)| {
            let point = to_f64(p);
            if point.iter().all(|v| v.is_finite()) {
                Ok(point)
            } else {
                Err(GpisError::NonFinite { index, point })
            }
        })
        .collect()
}

impl Gpis {
    /// The model of an object's camera points alone (no support, no camera rays):
    /// [`Gpis::from_scan`].
    pub fn from_camera(cloud: &[[f64; 3]], config: GpisConfig) -> Result<Self, GpisError> {
        Self::from_scan(
            &Scan {
                object: cloud,
                support: None,
                camera: None,
            },
            config,
        )
    }

    /// The model of a camera scan: scene box around the object's points (its floor under the
    /// support), +1 anchors on the box, a -1 anchor at the data's centroid, the
    /// voxel-downsampled points on the surface, and free-space points along the camera's rays
    /// where the model would otherwise hold the object ([`crate::rays`]).
    pub fn from_scan(scan: &Scan<'_>, config: GpisConfig) -> Result<Self, GpisError> {
        config.check()?;
        let cloud = scan.object;
        if cloud.is_empty() {
            return Err(GpisError::EmptyCloud);
        }
        if let Some((index, p)) = cloud
            .iter()
            .enumerate()
            .find(|(_, p)| p.iter().any(|v| !v.is_finite()))
        {
            return Err(GpisError::NonFinite { index, point: *p });
        }
        let tight = SceneBox::around(cloud, 0.0);
        let [dx, dy, dz] = tight.extent();
        if dx.max(dy).max(dz) <= 1e-9 {
            return Err(GpisError::Degenerate { count: cloud.len() });
        }
        let margin = config.margin_min_m.max(config.margin_ratio * dx.max(dy));
        let mut scene = SceneBox::around(cloud, margin);
        // The floor: under the lowest point, or under the support where the object meets it.
        let centre = [0, 1].map(|a| 0.5 * (tight.min[a] + tight.max[a]));
        let lowest = scan.support.map_or(tight.min[2], |s| {
            s.z_at(centre[0], centre[1]).min(tight.min[2])
        });
        scene.min[2] = scene.min[2].max(lowest - config.floor_margin_m);
        let surface = voxel_downsample(cloud, config.voxel_budget);
        let n = cloud.len() as f64;
        let centroid = cloud.iter().fold([0.0; 3], |c, p| {
            [c[0] + p[0] / n, c[1] + p[1] / n, c[2] + p[2] / n]
        });
        let boundary = match scan.support {
            Some(_) => scene.boundary_points_above_floor(config.boundary_per_edge),
            None => scene.boundary_points(config.boundary_per_edge),
        };
        let mut observations: Vec<Observation> = boundary
            .into_iter()
            .map(|point| Observation::new(point, Kind::Boundary))
            .collect();
        // The -1 anchor at the centroid, unless the camera saw through it (a cavity): then
        // anchors just behind the seen surface.
        let inside = match &scan.camera {
            Some(camera)
                if !scene.contains(&camera.eye)
                    && crate::rays::seen_free(
                        &centroid,
                        &surface,
                        camera,
                        config.rays.clearance_m,
                    ) =>
            {
                crate::rays::inside_anchors(&surface, camera, &config.rays)
            }
            _ => Vec::new(),
        };
        if inside.is_empty() {
            observations.push(Observation::new(centroid, Kind::Centroid));
        }
        observations.extend(inside.into_iter().map(|point| {
            Observation::at_distance(point, Kind::Centroid, config.rays.inside_m, margin)
        }));
        observations.extend(
            surface
                .iter()
                .map(|&point| Observation::new(point, Kind::Camera)),
        );
        let mut model = Self::empty_on(scene, config, scan.support, margin)?;
        if let Some(camera) = &scan.camera {
            let budget = config.normals.camera_budget;
            for (p, n) in camera_normals(cloud, &surface, &camera.eye, budget) {
                let rows = slope_observations(p, n, model.slope(), None, &config.normals);
                observations.extend(rows);
            }
        }
        model.add_all(&observations)?;
        if let Some(camera) = &scan.camera {
            let free = crate::rays::free_space(&model, &surface, camera, &config.rays, margin);
            model.add_all(&free)?;
        }
        Ok(model)
    }
}
