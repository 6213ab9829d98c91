//! The Gaussian-process implicit surface: a GP over the scene box whose zero level set is the
//! object's surface. Observations extend the Cholesky factor one row at a time.

use crate::block::{BLOCK, Block, Factored, Prediction};
use crate::cholesky::IncrementalCholesky;
use crate::config::{GpisConfig, Tangents};
use crate::error::GpisError;
use crate::kernel::ThinPlate;
use crate::normals::{checked_normal, slope_observations};
use crate::observation::{Kind, Observation};
use crate::scene::SceneBox;
use crate::support::Plane;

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
    /// The support the object stands on: nothing below it is the object.
    support: Option<Plane>,
    /// The scene box's margin around the camera cloud, metres: the field rises one target unit
    /// over about this distance, the slope a touch's normal is fitted to.
    margin: f64,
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
            support: None,
            margin: config.margin_min_m,
        })
    }

    /// An empty model over `scene` standing on `support`, whose field rises one target unit
    /// over `margin` metres ([`Gpis::slope`]).
    pub(crate) fn empty_on(
        scene: SceneBox,
        config: GpisConfig,
        support: Option<Plane>,
        margin: f64,
    ) -> Result<Self, GpisError> {
        Ok(Self {
            support,
            margin,
            ..Self::empty(scene, config)?
        })
    }

    /// The support the object stands on, when known.
    pub fn support(&self) -> Option<Plane> {
        self.support
    }

    /// The mean cut at the support: below it the model is outside whatever the GP says, so
    /// the mesh, the volume and the centre of mass end on the plane. Above it, the mean.
    pub fn clipped_mean(&self, p: &[f64; 3]) -> f64 {
        let mean = self.mean(p);
        match &self.support {
            // One target unit per 2 cm below the plane: steep enough that the cut is sharp.
            Some(s) => mean.max(-s.height(p) / 0.02),
            None => mean,
        }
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
            .map(|o| o.covariance_at(&self.kernel, p))
            .collect()
    }

    /// The field's slope across the surface, target units per metre: one unit per margin.
    pub fn slope(&self) -> f64 {
        1.0 / self.margin
    }

    /// The noise variance of `obs`: its kind's, and for a slope relative to [`Gpis::slope`].
    fn noise_of(&self, obs: &Observation) -> f64 {
        let noise = obs.kind.noise(&self.config.noise);
        match obs.kind {
            Kind::Slope => noise * self.slope().powi(2),
            _ => noise,
        }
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
        let k: Vec<f64> = self
            .observations
            .iter()
            .map(|o| o.covariance(&self.kernel, &obs))
            .collect();
        let diag = obs.prior_variance(&self.kernel) + self.noise_of(&obs);
        let row = self.factor.push(&k, diag)?;
        let (last, rest) = row.split_last().expect("a pushed row is never empty");
        let s: f64 = rest.iter().zip(&self.whitened).map(|(l, z)| l * z).sum();
        self.whitened.push((obs.target - s) / last);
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
        self.add_touch(point, None)
    }

    /// A touch on the surface, with the outward normal there when the touch gave one and
    /// `normals.tactile` takes it: the point and the slopes of [`crate::normals`], one refresh.
    pub fn add_touch(
        &mut self,
        point: [f64; 3],
        normal: Option<[f64; 3]>,
    ) -> Result<(), GpisError> {
        let mut rows = vec![Observation::new(point, Kind::Tactile)];
        let normals = self.config.normals;
        if let Some(n) = normal
            .filter(|_| normals.tactile)
            .as_ref()
            .and_then(checked_normal)
        {
            // The leaning tangent is read off the model as it stands before the touch.
            let gradient = (normals.tangents == Tangents::Leaning).then(|| self.gradient(&point));
            rows.extend(slope_observations(
                point,
                n,
                self.slope(),
                gradient,
                &normals,
            ));
        }
        self.add_all(&rows)
    }

    /// A touch on the surface, taken in even when it lies outside the scene box: the box then
    /// grows to the touch plus the minimum margin on that side, its +1 anchors move to the new
    /// faces, and the model is fitted again over the grown box (O(n^3), and the kernel radius
    /// follows the new diagonal). A touch beyond the box the camera cloud set is rare, and
    /// skipping it lost the one observation of the far side it was. Returns whether the box
    /// grew.
    pub fn add_contact_growing(
        &mut self,
        point: [f64; 3],
        normal: Option<[f64; 3]>,
    ) -> Result<bool, GpisError> {
        let grow = point.iter().all(|v| v.is_finite()) && !self.scene.contains(&point);
        if grow {
            *self = self.grown_to(&point)?;
        }
        self.add_touch(point, normal)?;
        Ok(grow)
    }

    /// The model over the scene box grown to take in `point` with the minimum margin, with
    /// every observation but the old box's anchors.
    fn grown_to(&self, point: &[f64; 3]) -> Result<Self, GpisError> {
        let margin = self.config.margin_min_m;
        let mut scene = self.scene;
        for (a, &v) in point.iter().enumerate() {
            if v < scene.min[a] {
                scene.min[a] = v - margin;
            }
            if v > scene.max[a] {
                scene.max[a] = v + margin;
            }
        }
        let per_edge = self.config.boundary_per_edge;
        let boundary = match self.support {
            Some(_) => scene.boundary_points_above_floor(per_edge),
            None => scene.boundary_points(per_edge),
        };
        let observations: Vec<Observation> = boundary
            .into_iter()
            .map(|point| Observation::new(point, Kind::Boundary))
            .chain(
                self.observations
                    .iter()
                    .filter(|o| o.kind != Kind::Boundary)
                    .copied(),
            )
            .collect();
        let mut grown = Self::empty_on(scene, self.config, self.support, self.margin)?;
        grown.add_all(&observations)?;
        Ok(grown)
    }

    /// A fingertip that closed on nothing.
    pub fn add_free_space(&mut self, point: [f64; 3]) -> Result<(), GpisError> {
        self.add(Observation::new(point, Kind::FreeSpace))
    }

    /// Mean of the implicit function: negative inside, zero on the surface.
    pub fn mean(&self, p: &[f64; 3]) -> f64 {
        self.observations
            .iter()
            .zip(&self.weights)
            .map(|(o, w)| w * o.covariance_at(&self.kernel, p))
            .sum()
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
    /// (vectorisable), split over the machine's cores. Same results as [`Gpis::predict`]
    /// within rounding (the mean is taken as (L^-1 k) . (L^-1 y), the same quantity as k . w).
    pub fn predict_batch(&self, points: &[[f64; 3]]) -> Vec<Prediction> {
        if points.is_empty() {
            return Vec::new();
        }
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(points.len().div_ceil(BLOCK));
        let chunk = points.len().div_ceil(threads);
        let prior = self.kernel.prior_variance();
        let parts: Vec<Vec<Prediction>> = std::thread::scope(|scope| {
            let workers: Vec<_> = points
                .chunks(chunk)
                .map(|part| {
                    scope.spawn(move || {
                        let mut out = Vec::with_capacity(part.len());
                        for queries in part.chunks(BLOCK) {
                            let mut block = Block::new(queries);
                            block.follow(self.factored());
                            out.extend(block.predictions(prior));
                        }
                        out
                    })
                })
                .collect();
            workers
                .into_iter()
                .map(|w| w.join().expect("a prediction thread panicked"))
                .collect()
        });
        parts.concat()
    }

    /// What a block of query points follows: the factor, L^-1 y, kernel and support points.
    pub(crate) fn factored(&self) -> Factored<'_> {
        Factored {
            factor: &self.factor,
            whitened: &self.whitened,
            kernel: &self.kernel,
            observations: &self.observations,
        }
    }

    /// Gradient of the mean (points outwards across the surface).
    pub fn gradient(&self, p: &[f64; 3]) -> [f64; 3] {
        let mut g = [0.0; 3];
        for (o, w) in self.observations.iter().zip(&self.weights) {
            let d = o.covariance_gradient_at(&self.kernel, p);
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
