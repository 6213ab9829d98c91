//! Centre of mass of the region the model believes is inside (negative mean), with its
//! uncertainty from the model's variance.

use crate::model::Gpis;

/// How many standard deviations (bounded from above) a cell's mean must lie from zero for the
/// cell to count as certainly inside or outside: its inside probability is then within
/// Phi(-8) = 6e-16 of 0 or 1, and it needs no exact variance.
const CERTAIN_Z: f64 = 8.0;

/// Observations behind the second, tighter screen of the cells the first leaves.
const NEAREST: usize = 16;

/// Centre of mass and its covariance, metres and m^2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CentreOfMass {
    /// Mean, metres.
    pub mean: [f64; 3],
    /// Covariance, m^2, row-major.
    pub covariance: [[f64; 3]; 3],
    /// Grid cells with negative mean.
    pub inside_cells: usize,
}

/// Standard normal CDF.
fn phi(x: f64) -> f64 {
    0.5 * libm::erfc(-x / std::f64::consts::SQRT_2)
}

/// Centre of the cells with negative mean on an `n`^3 grid over the scene box. The covariance
/// treats each cell as inside with probability p = Phi(-mean / sd), independently, and
/// propagates that to the weighted centroid (delta method): sum p(1-p)(x-c)(x-c)^T / (sum p)^2.
/// Only the cells near the surface, where p is neither 0 nor 1, get the O(n^2) variance; the
/// others are screened out by an O(n) bound, then by the variance given the 16 nearest
/// observations. None when no cell is inside.
pub fn centre_of_mass(model: &Gpis, n: usize) -> Option<CentreOfMass> {
    centre_of_mass_or_stop(model, n, || false).unwrap_or(None)
}

/// The computation was given up: the process is stopping.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stopped;

/// [`centre_of_mass`], looking at `stop` after each slice of the grid: a stopping process
/// gives it up.
pub fn centre_of_mass_or_stop(
    model: &Gpis,
    n: usize,
    stop: fn() -> bool,
) -> Result<Option<CentreOfMass>, Stopped> {
    screened(model, n, stop, CERTAIN_Z)
}

/// The centre of mass with exact variances only where |mean| < `certain_z` x the bound on
/// the standard deviation (infinity: everywhere).
fn screened(
    model: &Gpis,
    n: usize,
    stop: fn() -> bool,
    certain_z: f64,
) -> Result<Option<CentreOfMass>, Stopped> {
    let scene = model.scene();
    let cells: Vec<[f64; 3]> = (0..n * n * n)
        .map(|c| scene.cell_centre(n, c / (n * n), c / n % n, c % n))
        .collect();
    // Per cell its mean and whether it may lie near the surface, over the machine's cores in
    // slices (the order, and so the result, does not depend on how many).
    let slice = n * n;
    let threads = std::thread::available_parallelism().map_or(1, |t| t.get());
    let per_thread = n.div_ceil(threads) * slice;
    let parts: Vec<Result<Vec<(f64, bool)>, Stopped>> = std::thread::scope(|scope| {
        let workers: Vec<_> = cells
            .chunks(per_thread.max(1))
            .map(|part| {
                scope.spawn(move || {
                    let mut out = Vec::with_capacity(part.len());
                    for slice in part.chunks(slice) {
                        if stop() {
                            return Err(Stopped);
                        }
                        out.extend(slice.iter().map(|cell| {
                            let s = model.screen(cell);
                            let near_zero = |bound: f64| s.mean.abs() < certain_z * bound.sqrt();
                            let near = near_zero(s.variance_bound)
                                && near_zero(model.variance_bound_near(cell, NEAREST));
                            (s.mean, near)
                        }));
                    }
                    Ok(out)
                })
            })
            .collect();
        workers
            .into_iter()
            .map(|w| w.join().expect("a screening thread panicked"))
            .collect()
    });
    let mut screens = Vec::with_capacity(cells.len());
    for part in parts {
        screens.extend(part?);
    }
    let means: Vec<f64> = screens.iter().map(|(m, _)| *m).collect();
    // Inside probability of each cell: exact 0 or 1 until its variance says otherwise.
    let mut inside_p: Vec<f64> = means
        .iter()
        .map(|&m| if m < 0.0 { 1.0 } else { 0.0 })
        .collect();
    let uncertain: Vec<usize> = (0..cells.len()).filter(|&i| screens[i].1).collect();
    for chunk in uncertain.chunks(n * n) {
        if stop() {
            return Err(Stopped);
        }
        let queries: Vec<[f64; 3]> = chunk.iter().map(|&i| cells[i]).collect();
        for (&i, pred) in chunk.iter().zip(model.predict_batch(&queries)) {
            let sd = pred.variance.sqrt().max(1e-12);
            inside_p[i] = phi(-pred.mean / sd);
        }
    }
    let inside: Vec<&[f64; 3]> = cells
        .iter()
        .zip(&means)
        .filter(|(_, m)| **m < 0.0)
        .map(|(c, _)| c)
        .collect();
    if inside.is_empty() {
        return Ok(None);
    }
    let count = inside.len() as f64;
    let mean = inside.iter().fold([0.0; 3], |m, c| {
        [
            m[0] + c[0] / count,
            m[1] + c[1] / count,
            m[2] + c[2] / count,
        ]
    });
    let mut covariance = [[0.0; 3]; 3];
    let mut total = 0.0;
    for (c, &p) in cells.iter().zip(&inside_p) {
        total += p;
        let w = p * (1.0 - p);
        let d = [c[0] - mean[0], c[1] - mean[1], c[2] - mean[2]];
        for r in 0..3 {
            for s in 0..3 {
                covariance[r][s] += w * d[r] * d[s];
            }
        }
    }
    for row in &mut covariance {
        for v in row.iter_mut() {
            *v /= total * total;
        }
    }
    Ok(Some(CentreOfMass {
        mean,
        covariance,
        inside_cells: inside.len(),
    }))
}

#[cfg(test)]
mod tests {
    use super::{phi, screened};
    use crate::{Gpis, GpisConfig};

    /// A camera's view of the near half of a 5 cm sphere at 10 cm height, and two touches on
    /// its far side.
    fn model() -> Gpis {
        let mut cloud = Vec::new();
        for i in 0..400 {
            let golden = f64::from(i) * 2.399_963;
            let z = 1.0 - 2.0 * (f64::from(i) + 0.5) / 400.0;
            let r = (1.0 - z * z).sqrt();
            let x = 0.05 * r * golden.cos();
            if x > 0.0 {
                cloud.push([x, 0.05 * r * golden.sin(), 0.1 + 0.05 * z]);
            }
        }
        let mut model = Gpis::from_camera(&cloud, GpisConfig::default()).unwrap();
        model.add_contact([-0.05, 0.0, 0.1]).unwrap();
        model.add_contact([-0.035, 0.035, 0.1]).unwrap();
        model
    }

    #[test]
    fn the_screen_bounds_the_variance_and_gives_the_exact_mean() {
        let model = model();
        let scene = *model.scene();
        for i in 0..6 {
            for j in 0..6 {
                for k in 0..6 {
                    let p = scene.cell_centre(6, i, j, k);
                    let (s, exact) = (model.screen(&p), model.predict(&p));
                    assert_eq!(s.mean, exact.mean);
                    assert!(s.variance_bound >= exact.variance, "{p:?}: {s:?} {exact:?}");
                    let near = model.variance_bound_near(&p, 16);
                    assert!(near >= exact.variance && near <= s.variance_bound * (1.0 + 1e-12));
                }
            }
        }
    }

    #[test]
    fn screening_out_the_certain_cells_changes_the_centre_of_mass_by_rounding_only() {
        let model = model();
        let fast = screened(&model, 16, || false, super::CERTAIN_Z)
            .unwrap()
            .unwrap();
        let exact = screened(&model, 16, || false, f64::INFINITY)
            .unwrap()
            .unwrap();
        assert_eq!(fast.mean, exact.mean);
        assert_eq!(fast.inside_cells, exact.inside_cells);
        for (a, b) in fast
            .covariance
            .iter()
            .flatten()
            .zip(exact.covariance.iter().flatten())
        {
            assert!(
                (a - b).abs() <= 1e-9 * b.abs().max(1e-12),
                "{fast:?} {exact:?}"
            );
        }
    }

    #[test]
    fn normal_cdf_is_accurate() {
        for (x, want) in [
            (0.0, 0.5),
            (1.0, 0.841_344_746),
            (-2.0, 0.022_750_132),
            (3.0, 0.998_650_102),
        ] {
            assert!((phi(x) - want).abs() < 1e-9, "{x}");
        }
    }
}
