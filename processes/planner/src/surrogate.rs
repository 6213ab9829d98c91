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

    /// The log marginal likelihood this model's observations would have under `hyper`, from
    /// one batch Cholesky of the kernel matrix (`squared`: the inputs' squared distances):
    /// O(n^3 / 3) where rebuilding the model row by row costs several times that. None when
    /// the matrix does not factor (a repeated query, which [`Surrogate::add`] jitters).
    fn batch_log_marginal_likelihood(
        &self,
        squared: &nalgebra::DMatrix<f64>,
        hyper: Hyper,
    ) -> Option<f64> {
        let n = self.targets.len();
        let (signal2, scale) = (hyper.signal_sd.powi(2), -0.5 / hyper.length.powi(2));
        let k = nalgebra::DMatrix::from_fn(n, n, |i, j| {
            let k = signal2 * (squared[(i, j)] * scale).exp();
            if i == j {
                k + hyper.noise_sd.powi(2)
            } else {
                k
            }
        });
        let factor = k.cholesky()?;
        let offset = self.targets.iter().sum::<f64>() / n as f64;
        let residuals =
            nalgebra::DVector::from_iterator(n, self.targets.iter().map(|y| y - offset));
        let fit = residuals.dot(&factor.solve(&residuals));
        let log_det: f64 = factor
            .l_dirty()
            .diagonal()
            .iter()
            .map(|d| d.ln())
            .sum::<f64>()
            * 2.0;
        let lml = -0.5 * fit - 0.5 * log_det - 0.5 * n as f64 * (2.0 * std::f64::consts::PI).ln();
        lml.is_finite().then_some(lml)
    }

    /// Chooses length, signal and noise on a log grid by marginal likelihood, scaled to the
    /// spread of the targets, and refits with the best. The grid's 72 candidates are scored
    /// from one matrix of squared distances, split over the machine's cores (each candidate
    /// scored alone, so the choice does not depend on how many).
    pub fn fit_marginal_likelihood(&mut self) {
        if self.len() < 3 {
            return;
        }
        let n = self.targets.len() as f64;
        let mean = self.targets.iter().sum::<f64>() / n;
        let spread = (self.targets.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / n)
            .sqrt()
            .max(1e-9);
        let mut candidates = Vec::new();
        for length in [0.05, 0.1, 0.2, 0.35, 0.5, 0.75, 1.0, 1.5] {
            for signal in [0.5, 1.0, 2.0] {
                for noise in [1e-3, 1e-2, 1e-1] {
                    candidates.push(Hyper {
                        signal_sd: signal * spread,
                        length,
                        noise_sd: noise * spread,
                    });
                }
            }
        }
        let count = self.len();
        let squared = nalgebra::DMatrix::from_fn(count, count, |i, j| {
            squared_distance(&self.inputs[i], &self.inputs[j])
        });
        let score = |hyper: Hyper| {
            self.batch_log_marginal_likelihood(&squared, hyper)
                .or_else(|| {
                    let mut trial = self.clone();
                    trial.refit(hyper);
                    Some(trial.log_marginal_likelihood())
                })
                .filter(|lml| lml.is_finite())
        };
        let threads = std::thread::available_parallelism().map_or(1, |t| t.get());
        let chunk = candidates.len().div_ceil(threads);
        let scores: Vec<Option<f64>> = std::thread::scope(|scope| {
            let workers: Vec<_> = candidates
                .chunks(chunk)
                .map(|part| scope.spawn(|| part.iter().map(|&h| score(h)).collect::<Vec<_>>()))
                .collect();
            workers
                .into_iter()
                .flat_map(|w| w.join().expect("a likelihood thread panicked"))
                .collect()
        });
        let mut best: Option<(f64, Hyper)> = None;
        for (lml, hyper) in scores.into_iter().zip(candidates) {
            if let Some(lml) = lml
                && best.is_none_or(|(b, _)| lml > b)
            {
                best = Some((lml, hyper));
            }
        }
        if let Some((_, hyper)) = best {
            self.refit(hyper);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Hyper, Surrogate, squared_distance};

    #[test]
    fn the_batch_likelihood_is_the_grown_models() {
        let mut gp = Surrogate::new(Hyper::PAPER);
        for i in 0..40 {
            let x: Vec<f64> = (0..12)
                .map(|d| ((i * 7 + d * 3) % 17) as f64 / 17.0)
                .collect();
            gp.add(x, (f64::from(i) * 0.37).sin());
        }
        let n = gp.len();
        let squared =
            nalgebra::DMatrix::from_fn(n, n, |i, j| squared_distance(&gp.inputs[i], &gp.inputs[j]));
        for hyper in [
            Hyper {
                signal_sd: 0.5,
                length: 0.2,
                noise_sd: 0.05,
            },
            Hyper {
                signal_sd: 2.0,
                length: 1.0,
                noise_sd: 0.01,
            },
        ] {
            let batch = gp.batch_log_marginal_likelihood(&squared, hyper).unwrap();
            let mut grown = gp.clone();
            grown.refit(hyper);
            let want = grown.log_marginal_likelihood();
            assert!(
                (batch - want).abs() <= 1e-9 * want.abs(),
                "{batch} vs {want}"
            );
        }
    }
}
