//! A Cholesky factor that grows by one row per observation in O(n^2), never refactoring.
//!
//! Written here rather than taken from nalgebra: `Cholesky::insert_column` rebuilds an n x n
//! matrix per insertion (an allocation and an n^2 copy each time); this keeps the factor
//! packed by rows (row i holds L[i][0..=i]) so growth appends and the solves stream memory.

/// Lower-triangular L with K = L L^T, stored row-packed.
#[derive(Debug, Clone, Default)]
pub struct IncrementalCholesky {
    packed: Vec<f64>,
    n: usize,
}

/// The new diagonal pivot was not positive: the matrix would not be positive definite.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("the kernel matrix lost positive definiteness at row {row} (pivot {pivot:e})")]
pub struct NotPositiveDefinite {
    /// The row whose pivot was not positive.
    pub row: usize,
    /// The pivot found.
    pub pivot: f64,
}

impl IncrementalCholesky {
    /// An empty factor.
    pub fn new() -> Self {
        Self::default()
    }

    /// Rows factored.
    pub fn len(&self) -> usize {
        self.n
    }

    /// No row yet.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Row i of L: L[i][0..=i].
    pub fn row(&self, i: usize) -> &[f64] {
        let start = i * (i + 1) / 2;
        &self.packed[start..start + i + 1]
    }

    /// Appends row/column `k_new` (covariances with the existing points) and `k_diag` (its own
    /// variance, noise included). Returns the new row of L (its last entry the pivot).
    pub fn push(&mut self, k_new: &[f64], k_diag: f64) -> Result<&[f64], NotPositiveDefinite> {
        debug_assert_eq!(k_new.len(), self.n);
        let mut l = k_new.to_vec();
        self.solve_lower_in_place(&mut l);
        let pivot2 = k_diag - dot(&l, &l);
        if pivot2.is_nan() || pivot2 <= 0.0 || pivot2.is_infinite() {
            return Err(NotPositiveDefinite {
                row: self.n,
                pivot: pivot2,
            });
        }
        l.push(pivot2.sqrt());
        self.packed.extend_from_slice(&l);
        self.n += 1;
        Ok(self.row(self.n - 1))
    }

    /// Solves L x = b in place (forward substitution).
    pub fn solve_lower_in_place(&self, b: &mut [f64]) {
        for i in 0..b.len().min(self.n) {
            let row = self.row(i);
            b[i] = (b[i] - dot(&row[..i], &b[..i])) / row[i];
        }
    }

    /// Solves L^T x = b in place (back substitution, row-oriented so memory streams).
    pub fn solve_upper_in_place(&self, b: &mut [f64]) {
        for i in (0..self.n).rev() {
            let row = self.row(i);
            b[i] /= row[i];
            let xi = b[i];
            for (bj, lij) in b[..i].iter_mut().zip(&row[..i]) {
                *bj -= lij * xi;
            }
        }
    }

    /// L[i][j] for j <= i.
    pub fn get(&self, i: usize, j: usize) -> f64 {
        self.row(i)[j]
    }
}

/// a . b over four running sums (one per lane of a vector register) added at the end: the
/// compiler vectorises it, where one running sum is a chain of dependent additions.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let (a4, b4) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = a4
        .remainder()
        .iter()
        .zip(b4.remainder())
        .map(|(x, y)| x * y)
        .sum();
    let mut lanes = [0.0; 4];
    for (x, y) in a4.zip(b4) {
        for j in 0..4 {
            lanes[j] += x[j] * y[j];
        }
    }
    (lanes[0] + lanes[1]) + (lanes[2] + lanes[3]) + tail
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    #[test]
    fn grows_into_the_batch_factor() {
        let n = 12;
        let a = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f64 / 10.0);
        let k = &a * a.transpose() + DMatrix::identity(n, n);
        let mut inc = IncrementalCholesky::new();
        for i in 0..n {
            let col: Vec<f64> = (0..i).map(|j| k[(i, j)]).collect();
            inc.push(&col, k[(i, i)]).unwrap();
        }
        let batch = k.clone().cholesky().unwrap().l();
        for i in 0..n {
            for j in 0..=i {
                assert!((inc.get(i, j) - batch[(i, j)]).abs() < 1e-12);
            }
        }
        let b: Vec<f64> = (0..n).map(|i| i as f64 - 3.0).collect();
        let mut x = b.clone();
        inc.solve_lower_in_place(&mut x);
        inc.solve_upper_in_place(&mut x);
        let kx = &k * nalgebra::DVector::from_vec(x);
        for i in 0..n {
            assert!((kx[i] - b[i]).abs() < 1e-9);
        }
    }

    #[test]
    fn refuses_a_singular_extension() {
        let mut inc = IncrementalCholesky::new();
        inc.push(&[], 1.0).unwrap();
        let err = inc.push(&[1.0], 1.0).unwrap_err();
        assert_eq!(err.row, 1);
        assert_eq!(inc.len(), 1, "a refused row leaves the factor unchanged");
    }
}
