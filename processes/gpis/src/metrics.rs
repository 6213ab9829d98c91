//! How close the model is to the truth, in the field's terms: Chamfer distance and F-score
//! at 2, 5 and 10 mm from seeded, area-weighted surface samples of both meshes (as in
//! NeuralFeels and the 3D-reconstruction benchmarks), beside the symmetric Hausdorff
//! distance, the worst point (parry3d point queries against each mesh).

use parry3d::math::Vec3;
use parry3d::query::PointQuery;
use parry3d::shape::TriMesh;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::mesh::SurfaceMesh;

/// Surface samples drawn on each mesh: 20 000 keeps the F-score's sampling error under
/// half a percentage point.
pub const SAMPLES: usize = 20_000;

/// The seed of the samples, so the same meshes always give the same figures.
pub const SAMPLE_SEED: u64 = 0x5eed_c4a3;

/// The F-score thresholds, metres.
pub const FSCORE_THRESHOLDS_M: [f64; 3] = [0.002, 0.005, 0.010];

/// Distances between two surfaces, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceDistance {
    /// Largest distance from a point of either surface to the other.
    pub hausdorff: f64,
    /// Chamfer distance: the mean of the two directed mean distances (L1 Chamfer), metres.
    pub chamfer: f64,
    /// F-score at each of [`FSCORE_THRESHOLDS_M`], 0 to 1: the harmonic mean of precision
    /// (the model's samples within the threshold of the truth) and recall (the truth's
    /// samples within it of the model).
    pub fscore: [f64; 3],
}

impl SurfaceDistance {
    /// The F-score at 5 mm, the headline figure.
    pub fn fscore_5mm(&self) -> f64 {
        self.fscore[1]
    }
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

/// `n` points spread over the mesh's area: a triangle drawn by area (binary search in the
/// cumulative areas), a point in it uniformly (the square-root rule).
pub fn area_samples(mesh: &TriMesh, n: usize, seed: u64) -> Vec<Vec3> {
    let v = mesh.vertices();
    let corners = |t: &[u32; 3]| t.map(|i| v[i as usize]);
    let mut cumulative = Vec::with_capacity(mesh.indices().len());
    let mut total = 0.0f64;
    for t in mesh.indices() {
        let [a, b, c] = corners(t);
        total += 0.5 * f64::from((b - a).cross(c - a).length());
        cumulative.push(total);
    }
    if total <= 0.0 {
        return v.to_vec();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let at = rng.random::<f64>() * total;
            let i = cumulative
                .partition_point(|&c| c < at)
                .min(cumulative.len() - 1);
            let [a, b, c] = corners(&mesh.indices()[i]);
            let (r1, r2) = (rng.random::<f32>().sqrt(), rng.random::<f32>());
            a * (1.0 - r1) + b * (r1 * (1.0 - r2)) + c * (r1 * r2)
        })
        .collect()
}

/// Distances from each sample to the mesh.
fn distances(from: &[Vec3], to: &TriMesh) -> Vec<f64> {
    from.iter()
        .map(|p| f64::from(to.distance_to_local_point(*p, false)))
        .collect()
}

fn fraction_within(d: &[f64], threshold: f64) -> f64 {
    d.iter().filter(|&&x| x <= threshold).count() as f64 / d.len().max(1) as f64
}

/// Symmetric distances between the model's mesh and the true mesh.
pub fn surface_distance(
    model: &SurfaceMesh,
    truth: &TriMesh,
) -> Result<SurfaceDistance, MeshError> {
    let model_mesh = trimesh("the model surface", &model.vertices, &model.triangles)?;
    let to_truth = distances(&area_samples(&model_mesh, SAMPLES, SAMPLE_SEED), truth);
    let to_model = distances(&area_samples(truth, SAMPLES, SAMPLE_SEED + 1), &model_mesh);
    // The Hausdorff distance also looks at the vertices: a spike thinner than the samples'
    // spacing still counts as the worst point.
    let worst = |mesh: &TriMesh, other: &TriMesh, d: &[f64]| {
        distances(mesh.vertices(), other)
            .into_iter()
            .chain(d.iter().copied())
            .fold(0.0f64, f64::max)
    };
    let mean = |d: &[f64]| d.iter().sum::<f64>() / d.len().max(1) as f64;
    let fscore = FSCORE_THRESHOLDS_M.map(|t| {
        let (precision, recall) = (fraction_within(&to_truth, t), fraction_within(&to_model, t));
        if precision + recall > 0.0 {
            2.0 * precision * recall / (precision + recall)
        } else {
            0.0
        }
    });
    Ok(SurfaceDistance {
        hausdorff: worst(&model_mesh, truth, &to_truth).max(worst(truth, &model_mesh, &to_model)),
        chamfer: 0.5 * (mean(&to_truth) + mean(&to_model)),
        fscore,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d::shape::Ball;

    fn ball(radius: f32, centre: [f64; 3]) -> SurfaceMesh {
        let (v, i) = Ball::new(radius).to_trimesh(48, 24);
        SurfaceMesh {
            vertices: v
                .iter()
                .map(|p| [0, 1, 2].map(|a| f64::from(p[a]) + centre[a]))
                .collect(),
            triangles: i,
            variance: Vec::new(),
        }
    }

    fn truth(mesh: &SurfaceMesh) -> TriMesh {
        trimesh("truth", &mesh.vertices, &mesh.triangles).unwrap()
    }

    #[test]
    fn a_surface_against_itself_scores_full_marks() {
        let b = ball(0.05, [0.0; 3]);
        let d = surface_distance(&b, &truth(&b)).unwrap();
        assert!(d.chamfer < 1e-6 && d.hausdorff < 1e-6, "{d:?}");
        assert_eq!(d.fscore, [1.0; 3]);
    }

    #[test]
    fn a_shifted_surface_passes_the_thresholds_above_its_offset_only() {
        // Shifted 4 mm along x: every point of either sphere is 0 to 4 mm from the other.
        let (a, b) = (ball(0.05, [0.0; 3]), ball(0.05, [0.004, 0.0, 0.0]));
        let d = surface_distance(&b, &truth(&a)).unwrap();
        assert!(d.chamfer > 0.001 && d.chamfer < 0.004, "{d:?}");
        assert!(d.fscore[0] < 0.7, "{d:?}");
        assert!(d.fscore[1] > 0.99 && d.fscore[2] > 0.99, "{d:?}");
        assert!((d.hausdorff - 0.004).abs() < 5e-4, "{d:?}");
        assert_eq!(d, surface_distance(&b, &truth(&a)).unwrap(), "seeded");
    }

    #[test]
    fn samples_spread_by_area() {
        // Two triangles, one with nine times the other's area, get samples in that ratio.
        let mesh = trimesh(
            "two",
            &[
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [5.0, 0.0, 0.0],
                [8.0, 0.0, 0.0],
                [5.0, 3.0, 0.0],
            ],
            &[[0, 1, 2], [3, 4, 5]],
        )
        .unwrap();
        let s = area_samples(&mesh, 10_000, 3);
        let big = s.iter().filter(|p| p.x >= 5.0).count();
        assert!((8800..=9200).contains(&big), "{big}");
    }
}
