//! Ask/tell optimisers over a box: Bayesian optimisation with Expected Improvement, and the
//! Gaussian-sampling baseline. The same objects run in tests and in the planner process.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::domain::Domain;
use crate::ei::log_expected_improvement;
use crate::surrogate::{Hyper, Surrogate};

/// Proposes queries and learns from their values (maximisation).
pub trait Optimizer {
    /// The next query, inside the domain.
    fn ask(&mut self) -> Vec<f64>;
    /// The next query that `admissible` admits, when the optimiser finds one among its
    /// [`ADMISSIBLE_TRIES`] best candidates; else its first choice (which the hand may then
    /// refuse). By default the optimiser's first choice, admitted or not.
    fn ask_within(&mut self, admissible: &dyn Fn(&[f64]) -> bool) -> Vec<f64> {
        let _ = admissible;
        self.ask()
    }
    /// The value observed at `x`.
    fn tell(&mut self, x: &[f64], y: f64);
    /// The best observation so far.
    fn best(&self) -> Option<(&[f64], f64)>;
}

/// Candidates an ask tries against its admissibility test before it gives up.
pub const ADMISSIBLE_TRIES: usize = 64;

/// Every observation, for `best`.
#[derive(Debug, Clone, Default)]
struct History {
    xs: Vec<Vec<f64>>,
    ys: Vec<f64>,
}

impl History {
    fn len(&self) -> usize {
        self.ys.len()
    }

    fn push(&mut self, x: &[f64], y: f64) {
        self.xs.push(x.to_vec());
        self.ys.push(y);
    }

    fn best(&self) -> Option<(&[f64], f64)> {
        let i = (0..self.ys.len()).max_by(|&a, &b| self.ys[a].total_cmp(&self.ys[b]))?;
        Some((&self.xs[i], self.ys[i]))
    }
}

/// The draws of the ask that follows `told` observations: a stream of its own per ask, so an
/// optimiser told the same observations again (a restarted planner replaying its journal)
/// asks the same next query as the one that was asked them one by one.
fn ask_rng(seed: u64, told: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(told as u64);
    rng
}

/// How EI is maximised and the surrogate fitted.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BoConfig {
    /// Hyperparameters of the surrogate.
    pub hyper: Hyper,
    /// Refit hyperparameters by marginal likelihood (every `refit_every` observations).
    pub fit_marginal_likelihood: bool,
    /// See `fit_marginal_likelihood`.
    pub refit_every: usize,
    /// Uniform random EI candidates per ask, plus as many around the best observations.
    pub candidates: usize,
    /// Best candidates polished by the local search.
    pub local_starts: usize,
    /// Initial and final step of the local compass search, unit-cube units.
    pub local_step: f64,
    /// See `local_step`.
    pub local_tolerance: f64,
}

impl Default for BoConfig {
    fn default() -> Self {
        Self {
            hyper: Hyper::PAPER,
            fit_marginal_likelihood: true,
            refit_every: 5,
            candidates: 1000,
            local_starts: 4,
            local_step: 0.1,
            local_tolerance: 1e-3,
        }
    }
}

/// Bayesian optimisation with a GP surrogate and Expected Improvement.
#[derive(Debug, Clone)]
pub struct BayesOpt {
    domain: Domain,
    config: BoConfig,
    surrogate: Surrogate,
    history: History,
    seed: u64,
    rng: ChaCha8Rng,
    /// Whether the process is stopping: the local search gives up at once then.
    stop: fn() -> bool,
}

impl BayesOpt {
    /// BO over `domain` with `config`, its draws from `seed`.
    pub fn new(domain: Domain, config: BoConfig, seed: u64) -> Self {
        Self {
            surrogate: Surrogate::new(config.hyper),
            domain,
            config,
            history: History::default(),
            seed,
            rng: ask_rng(seed, 0),
            stop: || false,
        }
    }

    /// An ask ends early (with the best point so far) once `stop` returns true, so a stopping
    /// process is not held up by its EI maximisation.
    pub fn with_stop(mut self, stop: fn() -> bool) -> Self {
        self.stop = stop;
        self
    }

    /// The GP surrogate.
    pub fn surrogate(&self) -> &Surrogate {
        &self.surrogate
    }

    /// log EI: the same maximiser as EI, without its underflow to 0 in the far tail.
    fn ei(&self, u: &[f64], best: f64) -> f64 {
        let (mean, sd) = self.surrogate.predict(u);
        log_expected_improvement(mean, sd, best)
    }

    /// Coordinate (compass) search inside the unit cube from `start`.
    fn polish(&self, start: Vec<f64>, best: f64) -> (Vec<f64>, f64) {
        let mut x = start;
        let mut value = self.ei(&x, best);
        let mut step = self.config.local_step;
        while step >= self.config.local_tolerance && !(self.stop)() {
            let mut improved = false;
            for d in 0..x.len() {
                for sign in [1.0, -1.0] {
                    let mut trial = x.clone();
                    trial[d] = (trial[d] + sign * step).clamp(0.0, 1.0);
                    let v = self.ei(&trial, best);
                    if v > value {
                        (x, value, improved) = (trial, v, true);
                    }
                }
            }
            if !improved {
                step *= 0.5;
            }
        }
        (x, value)
    }
}

impl Optimizer for BayesOpt {
    fn ask(&mut self) -> Vec<f64> {
        self.ask_within(&|_| true)
    }

    /// EI's maximiser among the admitted: the polished starts best first, then unpolished
    /// candidates best first, at ranks spread over the whole list.
    fn ask_within(&mut self, admissible: &dyn Fn(&[f64]) -> bool) -> Vec<f64> {
        let d = self.domain.dim();
        self.rng = ask_rng(self.seed, self.history.len());
        let Some((best_x, best)) = self.history.best() else {
            let u: Vec<f64> = (0..d).map(|_| self.rng.random::<f64>()).collect();
            return self.domain.from_unit(&u);
        };
        let best_u = self.domain.to_unit(best_x);
        let mut candidates: Vec<Vec<f64>> = (0..self.config.candidates)
            .map(|_| (0..d).map(|_| self.rng.random::<f64>()).collect())
            .collect();
        for _ in 0..self.config.candidates {
            let scale = 0.02 + 0.1 * self.rng.random::<f64>();
            let near: Vec<f64> = best_u
                .iter()
                .map(|v| (v + scale * self.rng.sample::<f64, _>(StandardNormal)).clamp(0.0, 1.0))
                .collect();
            candidates.push(near);
        }
        let mut scored: Vec<(f64, Vec<f64>)> = candidates
            .into_iter()
            .map(|u| (self.ei(&u, best), u))
            .collect();
        scored.sort_by(|a, b| b.0.total_cmp(&a.0));
        let starts = self.config.local_starts.max(1).min(scored.len());
        let mut polished: Vec<(Vec<f64>, f64)> = scored[..starts]
            .iter()
            .map(|(_, u)| self.polish(u.clone(), best))
            .collect();
        // The maximum first (the last of equals, as max_by takes it), then the rest by EI.
        let first = polished
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.1.total_cmp(&b.1.1))
            .map(|(i, _)| i)
            .expect("at least one start");
        let chosen = polished.swap_remove(first).0;
        polished.sort_by(|a, b| b.1.total_cmp(&a.1));
        // The unpolished candidates at ranks spread over the whole list: the best ones
        // crowd round one point, whose neighbours a refusal there likely refuses too.
        let stride = (scored.len() - starts).div_ceil(ADMISSIBLE_TRIES).max(1);
        let others = polished.into_iter().map(|(u, _)| u).chain(
            scored
                .into_iter()
                .skip(starts)
                .step_by(stride)
                .map(|(_, u)| u),
        );
        std::iter::once(chosen.clone())
            .chain(others)
            .take(ADMISSIBLE_TRIES)
            .map(|u| self.domain.from_unit(&u))
            .find(|x| admissible(x))
            .unwrap_or_else(|| self.domain.from_unit(&chosen))
    }

    fn tell(&mut self, x: &[f64], y: f64) {
        self.history.push(x, y);
        self.surrogate.add(self.domain.to_unit(x), y);
        let n = self.surrogate.len();
        if self.config.fit_marginal_likelihood && n.is_multiple_of(self.config.refit_every.max(1)) {
            self.surrogate.fit_marginal_likelihood();
        }
    }

    fn best(&self) -> Option<(&[f64], f64)> {
        self.history.best()
    }
}

/// The baseline: each query a Gaussian sample around a centre, clamped to the box.
#[derive(Debug, Clone)]
pub struct GaussianSearch {
    domain: Domain,
    centre: Vec<f64>,
    sd: Vec<f64>,
    history: History,
    seed: u64,
    rng: ChaCha8Rng,
}

impl GaussianSearch {
    /// Samples around `centre` with per-dimension `sd`.
    pub fn new(domain: Domain, centre: Vec<f64>, sd: Vec<f64>, seed: u64) -> Self {
        Self {
            domain,
            centre,
            sd,
            history: History::default(),
            seed,
            rng: ask_rng(seed, 0),
        }
    }

    /// Starts the draws of the next ask (see `ask_rng`); every ask begins with it.
    pub fn begin_ask(&mut self) {
        self.rng = ask_rng(self.seed, self.history.len());
    }

    /// Centre of the box, sd a quarter of each side.
    pub fn centred(domain: Domain, seed: u64) -> Self {
        let centre = domain
            .lower
            .iter()
            .zip(&domain.upper)
            .map(|(l, u)| 0.5 * (l + u))
            .collect();
        let sd = domain
            .lower
            .iter()
            .zip(&domain.upper)
            .map(|(l, u)| 0.25 * (u - l))
            .collect();
        Self::new(domain, centre, sd, seed)
    }

    /// Draws around an explicit centre (the grasp baseline moves the thumb's centre per query).
    pub fn sample_around(&mut self, centre: &[f64]) -> Vec<f64> {
        let x: Vec<f64> = centre
            .iter()
            .zip(&self.sd)
            .map(|(c, s)| c + s * self.rng.sample::<f64, _>(StandardNormal))
            .collect();
        self.domain.clamp(&x)
    }

    /// The sampler's generator.
    pub fn rng(&mut self) -> &mut ChaCha8Rng {
        &mut self.rng
    }
}

impl Optimizer for GaussianSearch {
    fn ask(&mut self) -> Vec<f64> {
        self.begin_ask();
        let centre = self.centre.clone();
        self.sample_around(&centre)
    }

    fn tell(&mut self, x: &[f64], y: f64) {
        self.history.push(x, y);
    }

    fn best(&self) -> Option<(&[f64], f64)> {
        self.history.best()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_search_refines_near_a_best_far_above_the_rest() {
        // With the paper's signal sd (0.001) a best grasp 3 above the others lies 3000 sd
        // away: EI underflows and the search wanders. Fitted by marginal likelihood (the
        // default) the surrogate's scale follows the data and the search refines near it.
        let domain = Domain::new(vec![0.0; 4], vec![1.0; 4]).unwrap();
        let mut bo = BayesOpt::new(domain, BoConfig::default(), 3);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..12 {
            let x: Vec<f64> = (0..4).map(|_| rng.random()).collect();
            bo.tell(&x, -3.0 + rng.random::<f64>());
        }
        let best = [0.7, 0.2, 0.5, 0.9];
        bo.tell(&best, 1.0);
        for _ in 0..3 {
            let x = bo.ask();
            let d = x
                .iter()
                .zip(best)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(d < 0.3, "asked {x:?}, {d} from the best");
            bo.tell(&x, 0.9);
        }
    }

    #[test]
    fn a_stopping_process_ends_the_local_search_at_once() {
        let domain = Domain::new(vec![0.0; 4], vec![1.0; 4]).unwrap();
        let config = BoConfig {
            // A search that would take many steps: from a large step to a tiny tolerance.
            local_step: 0.5,
            local_tolerance: 1e-9,
            ..BoConfig::default()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut bo = BayesOpt::new(domain.clone(), config, 3);
        for _ in 0..8 {
            let x: Vec<f64> = (0..4).map(|_| rng.random()).collect();
            bo.tell(&x, rng.random::<f64>());
        }
        let stopped = bo.clone().with_stop(|| true);
        let best = bo.history.best().unwrap().1;
        let start = vec![0.5; 4];
        let (x, _) = stopped.polish(start.clone(), best);
        assert_eq!(x, start, "no step is taken once the process is stopping");
        let (moved, _) = bo.polish(start.clone(), best);
        assert_ne!(moved, start, "a running process polishes");
    }

    #[test]
    fn an_ask_within_a_test_returns_the_best_query_it_admits() {
        let domain = Domain::new(vec![0.0; 4], vec![1.0; 4]).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut bo = BayesOpt::new(domain, BoConfig::default(), 5);
        for _ in 0..10 {
            let x: Vec<f64> = (0..4).map(|_| rng.random()).collect();
            bo.tell(&x, rng.random::<f64>());
        }
        let first = bo.clone().ask();
        assert_eq!(
            bo.clone().ask_within(&|_| true),
            first,
            "admitting all changes nothing"
        );
        // Refusing the half of the box the first choice lies in moves the query out of it.
        let side = first[0] < 0.5;
        let admitted = |x: &[f64]| (x[0] < 0.5) != side;
        let moved = bo.clone().ask_within(&admitted);
        assert!(admitted(&moved), "{moved:?}");
        assert_eq!(
            bo.clone().ask_within(&admitted),
            moved,
            "the same bytes again"
        );
        // Nothing admitted: the first choice goes out, for the hand to refuse.
        assert_eq!(bo.ask_within(&|_| false), first);
    }
}
