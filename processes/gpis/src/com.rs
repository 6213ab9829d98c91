//! Centre of mass of the region the model believes is inside (negative mean), with its
//! uncertainty from the model's variance.

use crate::model::Gpis;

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
/// None when no cell is inside.
pub fn centre_of_mass(model: &Gpis, n: usize) -> Option<CentreOfMass> {
    centre_of_mass_or_stop(model, n, || false).unwrap_or(None)
}

/// The computation was given up: the process is stopping.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stopped;

/// [`centre_of_mass`], looking at `stop` after each slice of the grid (the whole grid takes
/// a good part of a second at a few hundred support points): a stopping process gives it up.
pub fn centre_of_mass_or_stop(
    model: &Gpis,
    n: usize,
    stop: fn() -> bool,
) -> Result<Option<CentreOfMass>, Stopped> {
    let scene = model.scene();
    let mut cells = Vec::with_capacity(n * n * n);
    let mut predictions = Vec::with_capacity(n * n * n);
    for i in 0..n {
        if stop() {
            return Err(Stopped);
        }
        let slice = cells.len();
        for j in 0..n {
            for k in 0..n {
                cells.push(scene.cell_centre(n, i, j, k));
            }
        }
        predictions.extend(model.predict_batch(&cells[slice..]));
    }
    let inside: Vec<&[f64; 3]> = cells
        .iter()
        .zip(&predictions)
        .filter(|(_, p)| p.mean < 0.0)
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
    for (c, pred) in cells.iter().zip(&predictions) {
        let sd = pred.variance.sqrt().max(1e-12);
        let p = phi(-pred.mean / sd);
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
    use super::phi;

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
