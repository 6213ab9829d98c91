//! How close the model is to the truth: symmetric Hausdorff and mean distance between the
//! model's mesh and a ground-truth triangle mesh (parry3d point queries).

use parry3d::math::Vec3;
use parry3d::query::PointQuery;
use parry3d::shape::TriMesh;

use crate::mesh::SurfaceMesh;

/// Distances between two surfaces, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceDistance {
    /// Largest distance from a point of either surface to the other.
    pub hausdorff: f64,
    /// Mean of the two directed mean distances.
    pub mean: f64,
}

/// Could not build a triangle mesh for the distance queries.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("cannot build a triangle mesh of {what}: {detail}")]
pub struct MeshError {
    /// Which mesh.
    pub what: &'static str,
    /// parry's reason.
    pub detail: String,
}

fn vec3(p: &[f64; 3]) -> Vec3 {
    Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32)
}

/// A parry triangle mesh from vertices and triangles.
pub fn trimesh(
    what: &'static str,
    vertices: &[[f64; 3]],
    triangles: &[[u32; 3]],
) -> Result<TriMesh, MeshError> {
    TriMesh::new(vertices.iter().map(vec3).collect(), triangles.to_vec()).map_err(|e| MeshError {
        what,
        detail: format!("{e:?}"),
    })
}

/// Samples of a mesh for directed distances: its vertices and triangle centroids.
fn samples(mesh: &TriMesh) -> Vec<Vec3> {
    let v = mesh.vertices();
    let mut out: Vec<Vec3> = v.to_vec();
    out.extend(
        mesh.indices()
            .iter()
            .map(|t| (v[t[0] as usize] + v[t[1] as usize] + v[t[2] as usize]) / 3.0),
    );
    out
}

fn directed(from: &[Vec3], to: &TriMesh) -> (f64, f64) {
    let mut max = 0.0f64;
    let mut sum = 0.0f64;
    for p in from {
        let d = f64::from(to.distance_to_local_point(*p, false));
        max = max.max(d);
        sum += d;
    }
    (max, sum / from.len().max(1) as f64)
}

/// Symmetric distances between the model's mesh and the true mesh.
pub fn surface_distance(
    model: &SurfaceMesh,
    truth: &TriMesh,
) -> Result<SurfaceDistance, MeshError> {
    let model_mesh = trimesh("the model surface", &model.vertices, &model.triangles)?;
    let (h1, m1) = directed(&samples(&model_mesh), truth);
    let (h2, m2) = directed(&samples(truth), &model_mesh);
    Ok(SurfaceDistance {
        hausdorff: h1.max(h2),
        mean: 0.5 * (m1 + m2),
    })
}
