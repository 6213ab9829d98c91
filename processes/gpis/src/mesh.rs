//! The zero level set as a triangle mesh with per-vertex variance, by surface nets.
//!
//! Surface nets written here rather than taken from `fast-surface-nets` (it brings a second
//! glam version, which the project avoids) or `mcubes` (an unwelded triangle soup, so neither
//! closedness nor shared vertices). The grid is padded with an outside layer, so the mesh is
//! closed even where the surface meets the scene box.

use std::collections::HashMap;

use crate::model::Gpis;
use crate::scene::SceneBox;

/// A triangle mesh with the model's variance at each vertex.
#[derive(Debug, Clone, Default)]
pub struct SurfaceMesh {
    /// Vertices, metres.
    pub vertices: Vec<[f64; 3]>,
    /// Triangles as indices into `vertices`, outward winding.
    pub triangles: Vec<[u32; 3]>,
    /// Posterior variance at each vertex.
    pub variance: Vec<f64>,
}

impl SurfaceMesh {
    /// True when every edge is shared by an even, non-zero number of triangles (no holes).
    pub fn is_closed(&self) -> bool {
        let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
        for t in &self.triangles {
            for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
                *edges.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        !edges.is_empty() && edges.values().all(|&n| n % 2 == 0)
    }

    /// Each vertex's variance within the mesh's own range, 0 (lowest) to 1 (highest): what the
    /// variance colours span.
    pub fn variance_shades(&self) -> Vec<f64> {
        let (lo, hi) = self
            .variance
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
        let span = if hi > lo { hi - lo } else { 1.0 };
        self.variance.iter().map(|v| (v - lo) / span).collect()
    }

    /// Mean of the per-vertex variance.
    pub fn mean_variance(&self) -> f64 {
        if self.variance.is_empty() {
            return 0.0;
        }
        self.variance.iter().sum::<f64>() / self.variance.len() as f64
    }
}

/// Value given to the padding layer: clearly outside.
const OUTSIDE: f64 = 1.0;

/// Extracts the zero level set of the mean, cut at the support ([`Gpis::clipped_mean`]), on an
/// `n`^3 grid over the scene box, with the model's variance at each vertex.
pub fn extract(model: &Gpis, n: usize) -> SurfaceMesh {
    let grid = match model.support() {
        Some(plane) => on_support(model.scene(), n, &plane),
        None => *model.scene(),
    };
    let mut mesh = level_set(&grid, n, |p| model.clipped_mean(p));
    mesh.variance = model
        .predict_batch(&mesh.vertices)
        .into_iter()
        .map(|p| p.variance)
        .collect();
    mesh
}

/// The grid box of `scene` lowered so that one layer of an `n`^3 grid lies on the support
/// (where it meets the box's vertical axis): there the cut mean is exactly zero, so the
/// mesh's bottom lies on the plane instead of up to a cell above it.
fn on_support(scene: &SceneBox, n: usize, plane: &crate::support::Plane) -> SceneBox {
    let centre = [0, 1].map(|a| 0.5 * (scene.min[a] + scene.max[a]));
    let z = plane.z_at(centre[0], centre[1]);
    let step = (scene.max[2] - scene.min[2]) / (n - 1) as f64;
    let below = ((z - scene.min[2]) / step).ceil().max(1.0);
    if !z.is_finite() || z >= scene.max[2] || below >= (n - 2) as f64 {
        return *scene;
    }
    let step = (scene.max[2] - z) / ((n - 1) as f64 - below);
    let mut grid = *scene;
    grid.min[2] = z - below * step;
    grid
}

/// The zero level set of `value` sampled on an `n`^3 grid over `scene`, without variance: what
/// a consumer that has only the mean (the `gpis/model` payload) can draw.
pub fn level_set(scene: &SceneBox, n: usize, value: impl Fn(&[f64; 3]) -> f64) -> SurfaceMesh {
    let step = scene.extent().map(|e| e / (n - 1) as f64);
    // Padded grid of (n + 2)^3 samples; index 0 and n + 1 are the outside layer.
    let m = n + 2;
    let idx = |i: usize, j: usize, k: usize| (i * m + j) * m + k;
    let position = |i: usize, j: usize, k: usize| {
        [
            scene.min[0] + (i as f64 - 1.0) * step[0],
            scene.min[1] + (j as f64 - 1.0) * step[1],
            scene.min[2] + (k as f64 - 1.0) * step[2],
        ]
    };
    let mut values = vec![OUTSIDE; m * m * m];
    for i in 1..=n {
        for j in 1..=n {
            for k in 1..=n {
                values[idx(i, j, k)] = value(&position(i, j, k));
            }
        }
    }

    // One vertex per cell whose corners change sign, at the mean of its edge crossings.
    let cells = m - 1;
    let cidx = |i: usize, j: usize, k: usize| (i * cells + j) * cells + k;
    let mut cell_vertex = vec![u32::MAX; cells * cells * cells];
    let mut vertices = Vec::new();
    const CORNERS: [[usize; 3]; 8] = [
        [0, 0, 0],
        [1, 0, 0],
        [0, 1, 0],
        [1, 1, 0],
        [0, 0, 1],
        [1, 0, 1],
        [0, 1, 1],
        [1, 1, 1],
    ];
    const EDGES: [(usize, usize); 12] = [
        (0, 1),
        (2, 3),
        (4, 5),
        (6, 7),
        (0, 2),
        (1, 3),
        (4, 6),
        (5, 7),
        (0, 4),
        (1, 5),
        (2, 6),
        (3, 7),
    ];
    for i in 0..cells {
        for j in 0..cells {
            for k in 0..cells {
                let corner = |c: usize| {
                    let [di, dj, dk] = CORNERS[c];
                    (
                        values[idx(i + di, j + dj, k + dk)],
                        position(i + di, j + dj, k + dk),
                    )
                };
                let samples: [(f64, [f64; 3]); 8] = std::array::from_fn(corner);
                let inside = samples.iter().filter(|(v, _)| *v < 0.0).count();
                if inside == 0 || inside == 8 {
                    continue;
                }
                let (mut sum, mut crossings) = ([0.0; 3], 0.0);
                for (a, b) in EDGES {
                    let ((va, pa), (vb, pb)) = (samples[a], samples[b]);
                    if (va < 0.0) != (vb < 0.0) {
                        let t = va / (va - vb);
                        for ax in 0..3 {
                            sum[ax] += pa[ax] + t * (pb[ax] - pa[ax]);
                        }
                        crossings += 1.0;
                    }
                }
                cell_vertex[cidx(i, j, k)] = vertices.len() as u32;
                vertices.push(sum.map(|s| s / crossings));
            }
        }
    }

    // One quad per grid edge that changes sign, joining the four cells around it.
    let mut triangles = Vec::new();
    for i in 0..m {
        for j in 0..m {
            for k in 0..m {
                let here = values[idx(i, j, k)] < 0.0;
                for axis in 0..3 {
                    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
                    let mut next = [i, j, k];
                    next[axis] += 1;
                    if next[axis] >= m {
                        continue;
                    }
                    let there = values[idx(next[0], next[1], next[2])] < 0.0;
                    if here == there {
                        continue;
                    }
                    let base = [i, j, k];
                    // Edges on the padding layer never change sign; these guards keep the
                    // four neighbouring cells inside the grid regardless.
                    if base[u] == 0 || base[v] == 0 || base[u] >= cells || base[v] >= cells {
                        continue;
                    }
                    let cell = |du: usize, dv: usize| {
                        let mut c = base;
                        c[u] -= du;
                        c[v] -= dv;
                        cell_vertex[cidx(c[0], c[1], c[2])]
                    };
                    let quad = [cell(1, 1), cell(0, 1), cell(0, 0), cell(1, 0)];
                    let quad = if here {
                        quad
                    } else {
                        [quad[0], quad[3], quad[2], quad[1]]
                    };
                    triangles.push([quad[0], quad[1], quad[2]]);
                    triangles.push([quad[0], quad[2], quad[3]]);
                }
            }
        }
    }
    SurfaceMesh {
        vertices,
        triangles,
        variance: Vec::new(),
    }
}
