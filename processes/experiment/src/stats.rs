//! The statistics Table I reports beside its means: a bootstrap 95 % interval of a mean, and the
//! Mann-Whitney U test of two samples (is one method's per-trial figure stochastically larger
//! than the other's). Written here: each is a few lines, and no well-kept statistics crate has
//! the U test; the normal tail comes from `libm`, the resampling from a seeded ChaCha.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Resamples of a bootstrap interval.
pub const RESAMPLES: usize = 10_000;

/// A two-sided interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

/// The percentile bootstrap 95 % interval of the mean of `values`, from [`RESAMPLES`]
/// resamples drawn with `seed` (the same seed, the same interval); none without values.
pub fn bootstrap_mean(values: &[f64], seed: u64) -> Option<Interval> {
    if values.is_empty() {
        return None;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = values.len();
    let mut means: Vec<f64> = (0..RESAMPLES)
        .map(|_| (0..n).map(|_| values[rng.random_range(0..n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    let at = |q: f64| means[((q * (RESAMPLES - 1) as f64).round() as usize).min(RESAMPLES - 1)];
    Some(Interval {
        lo: at(0.025),
        hi: at(0.975),
    })
}

/// A Mann-Whitney U test of sample `a` against sample `b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RankTest {
    /// U of `a`: how many pairs (x from `a`, y from `b`) have x > y, ties counting a half.
    pub u: f64,
    /// The normal deviate of U (with the tie and continuity corrections); positive when `a`
    /// tends to be larger.
    pub z: f64,
    /// Two-sided p-value from the normal approximation (good for 8 or more per sample).
    pub p: f64,
}

/// The U test of `a` against `b`; none when a sample is empty or every value is tied (no
/// ranking to test).
pub fn mann_whitney(a: &[f64], b: &[f64]) -> Option<RankTest> {
    let (n1, n2) = (a.len() as f64, b.len() as f64);
    if a.is_empty() || b.is_empty() {
        return None;
    }
    let u: f64 = a
        .iter()
        .map(|&x| {
            b.iter()
                .map(|&y| match x.total_cmp(&y) {
                    std::cmp::Ordering::Greater => 1.0,
                    std::cmp::Ordering::Equal => 0.5,
                    std::cmp::Ordering::Less => 0.0,
                })
                .sum::<f64>()
        })
        .sum();
    let mut all: Vec<f64> = a.iter().chain(b).copied().collect();
    all.sort_by(f64::total_cmp);
    let ties: f64 = all
        .chunk_by(|x, y| x.total_cmp(y).is_eq())
        .map(|run| {
            let t = run.len() as f64;
            t * t * t - t
        })
        .sum();
    let n = n1 + n2;
    let variance = n1 * n2 / 12.0 * ((n + 1.0) - ties / (n * (n - 1.0)));
    if variance <= 0.0 {
        return None;
    }
    let centred = u - n1 * n2 / 2.0;
    let z = (centred.abs() - 0.5).max(0.0).copysign(centred) / variance.sqrt();
    let p = (libm::erfc(z.abs() / std::f64::consts::SQRT_2)).min(1.0);
    Some(RankTest { u, z, p })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_u_test_matches_the_normal_approximation_worked_by_hand() {
        // U = 0 of 25 pairs; mu 12.5, sigma^2 = 25 * 11 / 12; z = (0 - 12.5 + 0.5) / sigma.
        let t = mann_whitney(&[1.0, 2.0, 3.0, 4.0, 5.0], &[6.0, 7.0, 8.0, 9.0, 10.0]).unwrap();
        assert_eq!(t.u, 0.0);
        let z = -12.0 / (25.0f64 * 11.0 / 12.0).sqrt();
        assert!((t.z - z).abs() < 1e-12, "{}", t.z);
        assert!((t.p - 0.012186).abs() < 1e-5, "{}", t.p);
        // Swapped: the same p, U of the other side, z of the other sign.
        let back = mann_whitney(&[6.0, 7.0, 8.0, 9.0, 10.0], &[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        assert_eq!((back.u, back.z), (25.0, -t.z));
        assert!((back.p - t.p).abs() < 1e-15);
    }

    #[test]
    fn ties_shrink_the_variance_and_all_tied_has_no_test() {
        // a = [0, 0, 1], b = [0, 1, 1]: U = 3 of 9; ties: three 0s and three 1s.
        let t = mann_whitney(&[0.0, 0.0, 1.0], &[0.0, 1.0, 1.0]).unwrap();
        assert_eq!(t.u, 3.0);
        let variance: f64 = 9.0 / 12.0 * (7.0 - (24.0 + 24.0) / 30.0);
        assert!((t.z - (-1.0 / variance.sqrt())).abs() < 1e-12, "{}", t.z);
        assert!(mann_whitney(&[0.0; 4], &[0.0; 5]).is_none());
        assert!(mann_whitney(&[], &[1.0]).is_none());
    }

    #[test]
    fn a_bootstrap_interval_holds_the_mean_and_repeats_with_its_seed() {
        let values: Vec<f64> = (0..30).map(|i| f64::from(i % 7)).collect();
        let mean = values.iter().sum::<f64>() / 30.0;
        let ci = bootstrap_mean(&values, 3).unwrap();
        assert!(ci.lo < mean && mean < ci.hi, "{ci:?} around {mean}");
        // About two standard errors either side (sd 2.0, n 30: 0.37 each way).
        assert!(ci.hi - ci.lo > 1.0 && ci.hi - ci.lo < 2.0, "{ci:?}");
        assert_eq!(bootstrap_mean(&values, 3), Some(ci));
        assert_eq!(
            bootstrap_mean(&[0.4], 1),
            Some(Interval { lo: 0.4, hi: 0.4 })
        );
        assert!(bootstrap_mean(&[], 1).is_none());
    }
}
