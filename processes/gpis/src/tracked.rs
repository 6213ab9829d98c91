//! Mean and variance at fixed points, kept as the model grows. A prediction needs
//! v = L^-1 k(X, q) (mean v . L^-1 y, variance k0 - |v|^2), and both L and L^-1 y only ever
//! gain rows, so an added observation extends v by one entry in O(n) per point where a fresh
//! prediction costs O(n^2). The centre-of-mass grid follows the model this way.

use crate::block::{BLOCK, Block, Prediction};
use crate::model::Gpis;
use crate::observation::Observation;
use crate::{GpisConfig, SceneBox};

/// Rows to add at or above which the blocks are split over the machine's cores: a trial's
/// first model. An attempt adds a few rows, milliseconds on one core, and a second thread then
/// would only take the core the planner needs when the same reply wakes it.
const PARALLEL_ROWS: usize = 32;

/// The computation was given up: the process is stopping.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stopped;

/// Fixed query points whose predictions follow one growing model.
#[derive(Debug, Clone)]
pub struct TrackedPoints {
    points: Vec<[f64; 3]>,
    blocks: Vec<Block>,
    /// The model the blocks follow; another model (or this one rebuilt differently) starts
    /// the blocks again.
    followed: Option<Followed>,
}

/// What identifies the model followed: its settings, scene and support points so far.
#[derive(Debug, Clone)]
struct Followed {
    config: GpisConfig,
    scene: SceneBox,
    observations: Vec<Observation>,
    prior: f64,
}

impl TrackedPoints {
    /// Points with no model followed yet.
    pub fn new(points: Vec<[f64; 3]>) -> Self {
        let blocks = points.chunks(BLOCK).map(Block::new).collect();
        Self {
            points,
            blocks,
            followed: None,
        }
    }

    /// The query points.
    pub fn points(&self) -> &[[f64; 3]] {
        &self.points
    }

    /// Brings the predictions to `model`: O(n) per point and added support point when `model`
    /// grew from the one followed last, a fresh start otherwise. Looks at `stop` after each
    /// block; a stopped update leaves the points to start again.
    pub fn follow(&mut self, model: &Gpis, stop: fn() -> bool) -> Result<(), Stopped> {
        if !self.grew_from_followed(model) {
            *self = Self::new(std::mem::take(&mut self.points));
        }
        let added = model.len() - self.followed.as_ref().map_or(0, |f| f.observations.len());
        self.followed = None;
        let threads = if added >= PARALLEL_ROWS {
            std::thread::available_parallelism().map_or(1, |t| t.get())
        } else {
            1
        };
        let follow_all = |part: &mut [Block]| {
            part.iter_mut().all(|b| {
                b.follow(model.factored());
                !stop()
            })
        };
        let parts: Vec<bool> = if threads == 1 {
            vec![follow_all(&mut self.blocks)]
        } else {
            let per_thread = self.blocks.len().div_ceil(threads).max(1);
            std::thread::scope(|scope| {
                let workers: Vec<_> = self
                    .blocks
                    .chunks_mut(per_thread)
                    .map(|part| scope.spawn(move || follow_all(part)))
                    .collect();
                workers
                    .into_iter()
                    .map(|w| w.join().expect("a prediction thread panicked"))
                    .collect()
            })
        };
        if parts.iter().any(|done| !done) {
            *self = Self::new(std::mem::take(&mut self.points));
            return Err(Stopped);
        }
        self.followed = Some(Followed {
            config: *model.config(),
            scene: *model.scene(),
            observations: model.observations().to_vec(),
            prior: model.kernel().prior_variance(),
        });
        Ok(())
    }

    fn grew_from_followed(&self, model: &Gpis) -> bool {
        self.followed.as_ref().is_some_and(|f| {
            f.config == *model.config()
                && f.scene == *model.scene()
                && model.observations().starts_with(&f.observations)
        })
    }

    /// Mean and variance at each point, in the points' order, under the model followed last
    /// (none before the first [`TrackedPoints::follow`]).
    pub fn predictions(&self) -> impl Iterator<Item = Prediction> + '_ {
        let prior = self.followed.as_ref().map(|f| f.prior);
        prior
            .into_iter()
            .flat_map(move |prior| self.blocks.iter().flat_map(move |b| b.predictions(prior)))
    }
}
