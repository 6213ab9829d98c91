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

/// The natural logarithm of [`expected_improvement`], finite far into the tail where EI itself
/// underflows to 0 (z below about -38), minus infinity where the surrogate is certain. EI is
/// maximised through it: with the paper's tiny signal variance every candidate's EI is 0 in
/// floating point once the best is far above the surrogate's reach, and the search would pick
/// a candidate at random.
pub fn log_expected_improvement(mean: f64, sd: f64, best: f64) -> f64 {
    if sd <= 1e-300 || !sd.is_finite() {
        return f64::NEG_INFINITY;
    }
    let z = (mean - best) / sd;
    if z > -20.0 {
        // erfc keeps its relative accuracy in the tail: a few digits lost to cancellation.
        return (sd * (z * distribution(z) + density(z))).ln();
    }
    // EI = sd (phi(z) + z Phi(z)) = sd phi(z) / z^2 (1 - 3/z^2 + 15/z^4 - 105/z^6 ...) as
    // z -> -inf; below -20 the terms left out are under 1e-7.
    let w = 1.0 / (z * z);
    sd.ln() - 0.5 * z * z - 0.5 * (2.0 * std::f64::consts::PI).ln()
        + w.ln()
        + (1.0 - 3.0 * w + 15.0 * w * w - 105.0 * w * w * w).ln()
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
    fn its_logarithm_is_exact_where_ei_is_representable_and_ranks_the_far_tail() {
        for (mean, sd, best) in [
            (0.0, 1.0, 0.5),
            (0.3, 0.2, 0.5),
            (-1.0, 0.3, 1.0),
            (0.9, 0.02, 1.0),
        ] {
            let ei = expected_improvement(mean, sd, best);
            let log = log_expected_improvement(mean, sd, best);
            assert!(
                (log - ei.ln()).abs() < 1e-3 * ei.ln().abs().max(1.0),
                "{mean} {sd} {best}"
            );
        }
        // Just past the switch to the asymptotic form the two agree closely.
        let (a, b) = (
            expected_improvement(-20.5, 1.0, 0.0),
            log_expected_improvement(-20.5, 1.0, 0.0),
        );
        assert!((b - a.ln()).abs() < 1e-6, "{} vs {b}", a.ln());
        // The paper's signal sd (0.001) against a best 0.5 above the mean: EI is 0, its log
        // still prefers the nearer mean and the larger spread.
        assert_eq!(expected_improvement(0.4, 0.001, 1.0), 0.0);
        let far = log_expected_improvement(0.4, 0.001, 1.0);
        assert!(far.is_finite());
        assert!(log_expected_improvement(0.5, 0.001, 1.0) > far);
        assert!(log_expected_improvement(0.4, 0.0011, 1.0) > far);
        assert_eq!(log_expected_improvement(0.4, 0.0, 1.0), f64::NEG_INFINITY);
    }

    #[test]
    fn is_zero_without_uncertainty_and_grows_with_it() {
        assert_eq!(expected_improvement(3.0, 0.0, 1.0), 0.0);
        assert!(expected_improvement(0.0, 0.2, 1.0) < expected_improvement(0.0, 0.4, 1.0));
        assert!((distribution(0.0) - 0.5).abs() < 1e-15);
    }
}
