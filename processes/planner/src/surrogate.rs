//! The BO surrogate: a GP with the squared-exponential kernel on unit-cube inputs, its factor
//! grown one observation at a time, optionally refitted by maximising the marginal likelihood.

use glance_gpis::cholesky::IncrementalCholesky;

/// Kernel settings in target units: k = signal_sd^2 exp(-r^2 / (2 length^2)) + noise_sd^2.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Hyper {
    /// Signal standard deviation.
    pub signal_sd: f64,
    /// Length scale on the unit cube.
    pub length: f64,
    /// Observation noise standard deviation.
    pub noise_sd: f64,
}

impl Default for Hyper {
    fn default() -> Self {
        Self::PAPER
    }
}

impl Hyper {
    /// The paper's sigma_SE = 0.001 and l = 1; the noise it does not give is 1% of the signal.
    pub const PAPER: Hyper = Hyper {
        signal_sd: 0.001,
        length: 1.0,
        noise_sd: 1e-5,
    };
}

/// A GP over unit-cube inputs; the prior mean is the mean of the observed targets.
#[derive(Debug, Clone)]
pub struct Surrogate {
    hyper: Hyper,
    inputs: Vec<Vec<f64>>,
    targets: Vec<f64>,
    factor: IncrementalCholesky,
    weights: Vec<f64>,
    offset: f64,
}

fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

impl Surrogate {
    /// An empty GP with `hyper`.
    pub fn new(hyper: Hyper) -> Self {
        Self {
            hyper,
            inputs: Vec::new(),
            targets: Vec::new(),
            factor: IncrementalCholesky::new(),
            weights: Vec::new(),
            offset: 0.0,
        }
    }

    /// Its hyperparameters.
    pub fn hyper(&self) -> Hyper {
        self.hyper
    }

    /// Observations.
    pub fn len(&self) -> usize {
        self.inputs.len()
    }

    /// No observation.
    pub fn is_empty(&self) -> bool {
        self.inputs.is_empty()
    }

    fn kernel(&self, a: &[f64], b: &[f64]) -> f64 {
        let h = self.hyper;
        h.signal_sd * h.signal_sd * (-squared_distance(a, b) / (2.0 * h.length * h.length)).exp()
    }

    /// Adds one observation: O(n^2) (the factor grows by a row, the weights are re-solved).
    pub fn add(&mut self, unit_x: Vec<f64>, y: f64) {
        let k: Vec<f64> = self
            .inputs
            .iter()
            .map(|x| self.kernel(x, &unit_x))
            .collect();
        let diag = self.hyper.signal_sd.powi(2) + self.hyper.noise_sd.powi(2);
        // Jitter only if a duplicate query made the factor singular.
        let mut jitter = 0.0;
        while self.factor.push(&k, diag + jitter).is_err() {
            jitter = if jitter == 0.0 {
                diag * 1e-10
            } else {
                jitter * 10.0
            };
        }
        self.inputs.push(unit_x);
        self.targets.push(y);
        self.solve();
    }

    fn solve(&mut self) {
        let n = self.targets.len() as f64;
        self.offset = self.targets.iter().sum::<f64>() / n;
        self.weights = self.targets.iter().map(|y| y - self.offset).collect();
        self.factor.solve_lower_in_place(&mut self.weights);
        self.factor.solve_upper_in_place(&mut self.weights);
    }

    /// Posterior mean and standard deviation at a unit-cube point.
    pub fn predict(&self, unit_x: &[f64]) -> (f64, f64) {
        if self.inputs.is_empty() {
            return (0.0, self.hyper.signal_sd);
        }
        let mut k: Vec<f64> = self.inputs.iter().map(|x| self.kernel(x, unit_x)).collect();
        let mean = self.offset + k.iter().zip(&self.weights).map(|(a, b)| a * b).sum::<f64>();
        self.factor.solve_lower_in_place(&mut k);
        let explained: f64 = k.iter().map(|v| v * v).sum();
        (
            mean,
            (self.hyper.signal_sd.powi(2) - explained).max(0.0).sqrt(),
        )
    }

    /// Log marginal likelihood of the targets under the current hyperparameters.
    pub fn log_marginal_likelihood(&self) -> f64 {
        let n = self.targets.len();
        let fit: f64 = self
            .targets
            .iter()
            .zip(&self.weights)
            .map(|(y, w)| (y - self.offset) * w)
            .sum();
        let log_det: f64 = (0..n).map(|i| self.factor.get(i, i).ln()).sum::<f64>() * 2.0;
        -0.5 * fit - 0.5 * log_det - 0.5 * n as f64 * (2.0 * std::f64::consts::PI).ln()
    }

    /// Rebuilds the model with `hyper` (O(n^3)).
    pub fn refit(&mut self, hyper: Hyper) {
        let data: Vec<(Vec<f64>, f64)> =
            self.inputs.drain(..).zip(self.targets.drain(..)).collect();
        *self = Self::new(hyper);
        for (x, y) in data {
            self.add(x, y);
        }
    }

    /// Chooses length, signal and noise on a log grid by marginal likelihood, scaled to the
    /// spread of the targets, and refits with the best.
    pub fn fit_marginal_likelihood(&mut self) {
        if self.len() < 3 {
            return;
        }
        let n = self.targets.len() as f64;
        let mean = self.targets.iter().sum::<f64>() / n;
        let spread = (self.targets.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / n)
            .sqrt()
            .max(1e-9);
        let mut best: Option<(f64, Hyper)> = None;
        for length in [0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.5] {
            for signal in [0.5, 1.0, 2.0] {
                for noise in [1e-3, 1e-2, 1e-1] {
                    let hyper = Hyper {
                        signal_sd: signal * spread,
                        length,
                        noise_sd: noise * spread,
                    };
                    let mut trial = self.clone();
                    trial.refit(hyper);
                    let lml = trial.log_marginal_likelihood();
                    if lml.is_finite() && best.is_none_or(|(b, _)| lml > b) {
                        best = Some((lml, hyper));
                    }
                }
            }
        }
        if let Some((_, hyper)) = best {
            self.refit(hyper);
        }
    }
}
