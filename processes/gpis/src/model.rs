//! The Gaussian-process implicit surface: a GP over the scene box whose zero level set is the
//! object's surface. Observations extend the Cholesky factor one row at a time.

use crate::cholesky::IncrementalCholesky;
use crate::config::GpisConfig;
use crate::error::GpisError;
use crate::kernel::ThinPlate;
use crate::observation::{Kind, Observation, voxel_downsample};
use crate::scene::SceneBox;

/// Queries per block of a batch prediction.
const BLOCK: usize = 64;

/// Mean and variance of the implicit function at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// Posterior mean of the implicit function (negative inside).
    pub mean: f64,
    /// Posterior variance.
    pub variance: f64,
}

/// The mean at a point and an upper bound on its variance, both in O(n): enough to tell that a
/// point is certainly inside or outside without the O(n^2) variance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Screen {
    /// Posterior mean (exactly [`Prediction::mean`]).
    pub mean: f64,
    /// At least the posterior variance.
    pub variance_bound: f64,
}

/// The shape model.
#[derive(Debug, Clone)]
pub struct Gpis {
    config: GpisConfig,
    scene: SceneBox,
    kernel: ThinPlate,
    observations: Vec<Observation>,
    factor: IncrementalCholesky,
    /// L^-1 y, grown with the factor.
    whitened: Vec<f64>,
    /// K^-1 y: the weights of the mean.
    weights: Vec<f64>,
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
    /// An empty model over `scene` (no anchors): for rebuilding from a log of observations.
    pub fn empty(scene: SceneBox, config: GpisConfig) -> Result<Self, GpisError> {
        config.check()?;
        Ok(Self {
            config,
            scene,
            kernel: ThinPlate::new(scene.diagonal()),
            observations: Vec::new(),
            factor: IncrementalCholesky::new(),
            whitened: Vec::new(),
            weights: Vec::new(),
        })
    }

    /// The model of a camera cloud: scene box around it, +1 anchors on the box, a -1 anchor at
    /// the data's centroid, and the voxel-downsampled points on the surface.
    pub fn from_camera(cloud: &[[f64; 3]], config: GpisConfig) -> Result<Self, GpisError> {
        config.check()?;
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
        scene.min[2] = scene.min[2].max(tight.min[2] - config.floor_margin_m);
        let surface = voxel_downsample(cloud, config.voxel_budget);
        let n = cloud.len() as f64;
        let centroid = cloud.iter().fold([0.0; 3], |c, p| {
            [c[0] + p[0] / n, c[1] + p[1] / n, c[2] + p[2] / n]
        });
        let boundary = scene.boundary_points(config.boundary_per_edge);
        let mut observations: Vec<Observation> = boundary
            .into_iter()
            .map(|point| Observation {
                point,
                kind: Kind::Boundary,
            })
            .collect();
        observations.push(Observation {
            point: centroid,
            kind: Kind::Centroid,
        });
        observations.extend(surface.into_iter().map(|point| Observation {
            point,
            kind: Kind::Camera,
        }));
        let mut model = Self::empty(scene, config)?;
        model.add_all(&observations)?;
        Ok(model)
    }

    /// The scene box the camera cloud set.
    pub fn scene(&self) -> &SceneBox {
        &self.scene
    }

    /// The kernel.
    pub fn kernel(&self) -> &ThinPlate {
        &self.kernel
    }

    /// The settings it was built with.
    pub fn config(&self) -> &GpisConfig {
        &self.config
    }

    /// Its support points, in the order added.
    pub fn observations(&self) -> &[Observation] {
        &self.observations
    }

    /// The GP weights, one per support point.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Support points.
    pub fn len(&self) -> usize {
        self.observations.len()
    }

    /// No support point.
    pub fn is_empty(&self) -> bool {
        self.observations.is_empty()
    }

    fn covariances(&self, p: &[f64; 3]) -> Vec<f64> {
        self.observations
            .iter()
            .map(|o| self.kernel.between(p, &o.point))
            .collect()
    }

    /// Extends the factor by one observation without refreshing the weights.
    fn push(&mut self, obs: Observation) -> Result<(), GpisError> {
        if self.observations.len() >= self.config.capacity {
            return Err(GpisError::OverCapacity {
                count: self.observations.len() + 1,
                capacity: self.config.capacity,
            });
        }
        if !obs.point.iter().all(|v| v.is_finite()) {
            return Err(GpisError::NonFinite {
                index: self.observations.len(),
                point: obs.point,
            });
        }
        if !self.scene.contains(&obs.point) {
            return Err(GpisError::OutsideScene {
                point: obs.point,
                min: self.scene.min,
                max: self.scene.max,
            });
        }
        let k = self.covariances(&obs.point);
        let diag = self.kernel.prior_variance() + obs.kind.noise(&self.config.noise);
        let row = self.factor.push(&k, diag)?;
        let (last, rest) = row.split_last().expect("a pushed row is never empty");
        let s: f64 = rest.iter().zip(&self.whitened).map(|(l, z)| l * z).sum();
        self.whitened.push((obs.kind.target() - s) / last);
        self.observations.push(obs);
        Ok(())
    }

    fn refresh_weights(&mut self) {
        self.weights.clone_from(&self.whitened);
        self.factor.solve_upper_in_place(&mut self.weights);
    }

    /// Adds one observation: O(n^2).
    pub fn add(&mut self, obs: Observation) -> Result<(), GpisError> {
        self.push(obs)?;
        self.refresh_weights();
        Ok(())
    }

    /// Adds several observations, refreshing the weights once. On error, the ones before the
    /// failing one stay in the model.
    pub fn add_all(&mut self, observations: &[Observation]) -> Result<(), GpisError> {
        let result = observations.iter().try_for_each(|o| self.push(*o));
        self.refresh_weights();
        result
    }

    /// A touch on the surface.
    pub fn add_contact(&mut self, point: [f64; 3]) -> Result<(), GpisError> {
        self.add(Observation {
            point,
            kind: Kind::Tactile,
        })
    }

    /// A fingertip that closed on nothing.
    pub fn add_free_space(&mut self, point: [f64; 3]) -> Result<(), GpisError> {
        self.add(Observation {
            point,
            kind: Kind::FreeSpace,
        })
    }

    /// Mean of the implicit function: negative inside, zero on the surface.
    pub fn mean(&self, p: &[f64; 3]) -> f64 {
        self.kernel
            .weighted_sum(p, self.observations.iter().map(|o| &o.point), &self.weights)
    }

    /// Mean and a variance bound at `p` in one O(n) pass. Conditioning on fewer observations
    /// never lowers a GP's variance, so the variance given the single most informative
    /// observation, k0 - k(p, o)^2 / (k0 + noise_o), bounds the posterior's from above.
    pub fn screen(&self, p: &[f64; 3]) -> Screen {
        let prior = self.kernel.prior_variance();
        let mut mean = 0.0;
        let mut explained: f64 = 0.0;
        for (o, w) in self.observations.iter().zip(&self.weights) {
            let k = self.kernel.between(p, &o.point);
            mean += w * k;
            explained = explained.max(k * k / (prior + o.kind.noise(&self.config.noise)));
        }
        Screen {
            mean,
            variance_bound: (prior - explained).max(0.0),
        }
    }

    /// A tighter variance bound at `p` than [`Gpis::screen`]'s: the variance given the `m`
    /// observations nearest to `p` (the most correlated), in O(n + m^3). The prior variance
    /// when those do not factor (never below the true variance either way).
    pub fn variance_bound_near(&self, p: &[f64; 3], m: usize) -> f64 {
        let prior = self.kernel.prior_variance();
        let m = m.min(self.len());
        if m == 0 {
            return prior;
        }
        let mut near: Vec<(f64, usize)> = self
            .observations
            .iter()
            .enumerate()
            .map(|(i, o)| (self.kernel.between(p, &o.point), i))
            .collect();
        near.select_nth_unstable_by(m - 1, |a, b| b.0.total_cmp(&a.0));
        let near = &near[..m];
        let noise = &self.config.noise;
        let gram = nalgebra::DMatrix::from_fn(m, m, |a, b| {
            let (oa, ob) = (&self.observations[near[a].1], &self.observations[near[b].1]);
            let k = self.kernel.between(&oa.point, &ob.point);
            if a == b { k + oa.kind.noise(noise) } else { k }
        });
        let Some(factor) = gram.cholesky() else {
            return prior;
        };
        let k = nalgebra::DVector::from_iterator(m, near.iter().map(|(k, _)| *k));
        let explained = factor
            .l()
            .solve_lower_triangular(&k)
            .map_or(0.0, |v| v.norm_squared());
        (prior - explained).max(0.0)
    }

    /// Mean and variance at `p`: O(n^2) for the variance.
    pub fn predict(&self, p: &[f64; 3]) -> Prediction {
        let mut k = self.covariances(p);
        let mean = k.iter().zip(&self.weights).map(|(k, w)| k * w).sum();
        self.factor.solve_lower_in_place(&mut k);
        let explained: f64 = k.iter().map(|v| v * v).sum();
        Prediction {
            mean,
            variance: (self.kernel.prior_variance() - explained).max(0.0),
        }
    }

    /// Predictions at many points: in blocks whose forward substitution streams whole rows
    /// (vectorisable), split over the machine's cores. Same results as [`Gpis::predict`].
    pub fn predict_batch(&self, points: &[[f64; 3]]) -> Vec<Prediction> {
        let mut out = vec![
            Prediction {
                mean: 0.0,
                variance: 0.0
            };
            points.len()
        ];
        if points.is_empty() {
            return out;
        }
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(points.len().div_ceil(BLOCK));
        let chunk = points.len().div_ceil(threads);
        std::thread::scope(|scope| {
            for (queries, dst) in points.chunks(chunk).zip(out.chunks_mut(chunk)) {
                scope.spawn(move || self.predict_blocks(queries, dst));
            }
        });
        out
    }

    fn predict_blocks(&self, queries: &[[f64; 3]], out: &mut [Prediction]) {
        let n = self.len();
        // Row i holds k(x_i, q_j) for the block's queries, then (L^-1 K*)[i][j].
        let mut rows = vec![0.0; n * BLOCK];
        for (block, dst) in queries.chunks(BLOCK).zip(out.chunks_mut(BLOCK)) {
            for (i, o) in self.observations.iter().enumerate() {
                let row = &mut rows[i * BLOCK..(i + 1) * BLOCK];
                for (r, q) in row.iter_mut().zip(block) {
                    *r = self.kernel.between(&o.point, q);
                }
            }
            for (j, d) in dst.iter_mut().enumerate() {
                d.mean = (0..n).map(|i| self.weights[i] * rows[i * BLOCK + j]).sum();
            }
            for i in 0..n {
                let l = self.factor.row(i);
                let (solved, rest) = rows.split_at_mut(i * BLOCK);
                let row = &mut rest[..BLOCK];
                for (k, lik) in l[..i].iter().enumerate() {
                    let prev = &solved[k * BLOCK..(k + 1) * BLOCK];
                    for (r, p) in row.iter_mut().zip(prev) {
                        *r -= lik * p;
                    }
                }
                let pivot = l[i];
                row.iter_mut().for_each(|r| *r /= pivot);
            }
            let prior = self.kernel.prior_variance();
            for (j, d) in dst.iter_mut().enumerate() {
                let explained: f64 = (0..n).map(|i| rows[i * BLOCK + j].powi(2)).sum();
                d.variance = (prior - explained).max(0.0);
            }
        }
    }

    /// Gradient of the mean (points outwards across the surface).
    pub fn gradient(&self, p: &[f64; 3]) -> [f64; 3] {
        let mut g = [0.0; 3];
        for (o, w) in self.observations.iter().zip(&self.weights) {
            let d = self.kernel.gradient(p, &o.point);
            for a in 0..3 {
                g[a] += w * d[a];
            }
        }
        g
    }

    /// Unit outward surface normal at `p`, or None where the gradient vanishes.
    pub fn normal(&self, p: &[f64; 3]) -> Option<[f64; 3]> {
        let g = self.gradient(p);
        let n = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        (n > 1e-12).then(|| [g[0] / n, g[1] / n, g[2] / n])
    }
}
