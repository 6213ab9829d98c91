//! Priors from pre-exploration: Gaussian grasps until enough of them are good (the paper keeps
//! at least 3 with PFC > 0.4), all of which seed the surrogate.

use crate::search::Optimizer;

/// What an attempt scored.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// Probability of force closure.
    pub pfc: f64,
    /// The objective y.
    pub y: f64,
}

/// When pre-exploration stops.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PriorConfig {
    /// Good grasps wanted.
    pub min_good: usize,
    /// PFC above which a grasp is good.
    pub good_pfc: f64,
    /// Attempts allowed at most.
    pub max_attempts: usize,
}

impl Default for PriorConfig {
    fn default() -> Self {
        Self {
            min_good: 3,
            good_pfc: 0.4,
            max_attempts: 30,
        }
    }
}

/// The pre-exploration grasps, and whether enough were good.
#[derive(Debug, Clone)]
pub struct Prior {
    /// Every pre-exploration grasp with its evaluation.
    pub grasps: Vec<(Vec<f64>, Evaluation)>,
    /// Those with PFC above the prior's threshold.
    pub good: usize,
    /// Enough good grasps were found.
    pub complete: bool,
}

/// Samples queries from `sampler` and evaluates them until `config.min_good` are good or the
/// attempts run out.
pub fn pre_explore(
    sampler: &mut dyn Optimizer,
    mut evaluate: impl FnMut(&[f64]) -> Evaluation,
    config: &PriorConfig,
) -> Prior {
    let mut grasps = Vec::new();
    let mut good = 0;
    while good < config.min_good && grasps.len() < config.max_attempts {
        let x = sampler.ask();
        let e = evaluate(&x);
        sampler.tell(&x, e.y);
        good += usize::from(e.pfc > config.good_pfc);
        grasps.push((x, e));
    }
    Prior {
        complete: good >= config.min_good,
        grasps,
        good,
    }
}

/// Tells every prior grasp to `optimizer`.
pub fn seed(optimizer: &mut dyn Optimizer, prior: &Prior) {
    for (x, e) in &prior.grasps {
        optimizer.tell(x, e.y);
    }
}
