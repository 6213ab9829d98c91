//! Query points in blocks whose forward-substituted covariances L^-1 k(X, q) grow with the
//! model one support point at a time: what both a batch prediction and the tracked points
//! stream through.

use crate::cholesky::IncrementalCholesky;
use crate::kernel::ThinPlate;
use crate::observation::Observation;

/// Mean and variance of the implicit function at a point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Prediction {
    /// Posterior mean of the implicit function (negative inside).
    pub mean: f64,
    /// Posterior variance.
    pub variance: f64,
}

/// What a block needs of the model it follows: the factor, L^-1 y, the kernel and the
/// support points, borrowed from one [`crate::Gpis`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Factored<'a> {
    pub(crate) factor: &'a IncrementalCholesky,
    pub(crate) whitened: &'a [f64],
    pub(crate) kernel: &'a ThinPlate,
    pub(crate) observations: &'a [Observation],
}

/// Queries per block: the forward substitution streams a block's rows (vectorisable).
pub(crate) const BLOCK: usize = 64;

/// New rows that share one sweep over the old ones.
const GROUP: usize = 8;

/// At most [`BLOCK`] queries and their forward-substituted covariances so far.
#[derive(Debug, Clone)]
pub(crate) struct Block {
    queries: Vec<[f64; 3]>,
    /// (L^-1 k(X, q_j))[i] at `i * BLOCK + j`, for the support points followed.
    rows: Vec<f64>,
    /// Per query: sum over the rows of v_i (L^-1 y)_i.
    mean: [f64; BLOCK],
    /// Per query: sum over the rows of v_i^2.
    explained: [f64; BLOCK],
}

impl Block {
    pub(crate) fn new(queries: &[[f64; 3]]) -> Self {
        debug_assert!(queries.len() <= BLOCK);
        Self {
            queries: queries.to_vec(),
            rows: Vec::new(),
            mean: [0.0; BLOCK],
            explained: [0.0; BLOCK],
        }
    }

    fn followed(&self) -> usize {
        self.rows.len() / BLOCK
    }

    /// Brings the block to all of `model`'s support points. New rows go in groups that share
    /// one sweep over the rows before them (each old row read once per group); every row still
    /// subtracts its terms in index order, so the bytes do not depend on how the rows came.
    pub(crate) fn follow(&mut self, model: Factored<'_>) {
        let Factored {
            factor,
            whitened,
            kernel,
            observations,
        } = model;
        let len = observations.len();
        let mut first = self.followed();
        while first < len {
            let count = GROUP.min(len - first);
            let mut group = [[0.0; BLOCK]; GROUP];
            for (m, row) in group[..count].iter_mut().enumerate() {
                let observation = &observations[first + m];
                for (r, q) in row.iter_mut().zip(&self.queries) {
                    *r = observation.covariance_at(kernel, q);
                }
            }
            let pivots: [&[f64]; GROUP] =
                std::array::from_fn(|m| factor.row((first + m).min(len - 1)));
            for (k, prev) in self.rows.chunks_exact(BLOCK).enumerate() {
                for (row, l) in group[..count].iter_mut().zip(&pivots) {
                    let lik = l[k];
                    for (r, p) in row.iter_mut().zip(prev) {
                        *r -= lik * p;
                    }
                }
            }
            for m in 0..count {
                let (done, rest) = group.split_at_mut(m);
                let row = &mut rest[0];
                let l = pivots[m];
                for (k, prev) in done.iter().enumerate() {
                    let lik = l[first + k];
                    for (r, p) in row.iter_mut().zip(prev) {
                        *r -= lik * p;
                    }
                }
                let (pivot, z) = (l[first + m], whitened[first + m]);
                for (j, r) in row.iter_mut().enumerate() {
                    *r /= pivot;
                    self.mean[j] += *r * z;
                    self.explained[j] += *r * *r;
                }
                self.rows.extend_from_slice(row);
            }
            first += count;
        }
    }

    /// The block's predictions, one per query.
    pub(crate) fn predictions(&self, prior: f64) -> impl Iterator<Item = Prediction> + '_ {
        (0..self.queries.len()).map(move |j| Prediction {
            mean: self.mean[j],
            variance: (prior - self.explained[j]).max(0.0),
        })
    }
}
