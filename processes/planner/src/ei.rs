//! Expected Improvement in its correct form (the paper's printed formula swaps the density
//! and the distribution and uses the variance for the standard deviation).

/// Standard normal density.
pub fn density(z: f64) -> f64 {
    (-0.5 * z * z).exp() / (2.0 * std::f64::consts::PI).sqrt()
}

/// Standard normal distribution function.
pub fn distribution(z: f64) -> f64 {
    0.5 * libm::erfc(-z / std::f64::consts::SQRT_2)
}

/// EI = (mu - best) Phi(z) + sd phi(z), z = (mu - best) / sd, for maximisation; 0 where the
/// surrogate is certain (sd = 0): sampling there teaches nothing.
pub fn expected_improvement(mean: f64, sd: f64, best: f64) -> f64 {
    if sd <= 1e-300 || !sd.is_finite() {
        return 0.0;
    }
    let gain = mean - best;
    let z = gain / sd;
    (gain * distribution(z) + sd * density(z)).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_distr::StandardNormal;

    #[test]
    fn matches_a_monte_carlo_estimate() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for (mean, sd, best) in [
            (0.0, 1.0, 0.0),
            (0.3, 0.2, 0.5),
            (-1.0, 2.0, 0.5),
            (2.0, 0.5, 1.0),
        ] {
            let n = 200_000;
            let samples: Vec<f64> = (0..n)
                .map(|_| (mean + sd * rng.sample::<f64, _>(StandardNormal) - best).max(0.0))
                .collect();
            let mc = samples.iter().sum::<f64>() / n as f64;
            let var = samples.iter().map(|s| (s - mc).powi(2)).sum::<f64>() / n as f64;
            let se = (var / n as f64).sqrt();
            let ei = expected_improvement(mean, sd, best);
            assert!(
                (ei - mc).abs() < 4.0 * se + 1e-12,
                "({mean}, {sd}, {best}): EI {ei} vs MC {mc} +- {se}"
            );
        }
    }

    #[test]
    fn is_zero_without_uncertainty_and_grows_with_it() {
        assert_eq!(expected_improvement(3.0, 0.0, 1.0), 0.0);
        assert!(expected_improvement(0.0, 0.2, 1.0) < expected_improvement(0.0, 0.4, 1.0));
        assert!((distribution(0.0) - 0.5).abs() < 1e-15);
    }
}
