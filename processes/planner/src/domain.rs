//! The search box: queries live in it, the surrogate sees them scaled to the unit cube.

/// An axis-aligned box of queries.
#[derive(Debug, Clone, PartialEq)]
pub struct Domain {
    /// Lower corner.
    pub lower: Vec<f64>,
    /// Upper corner.
    pub upper: Vec<f64>,
}

/// A box with a lower bound above its upper bound, or a non-finite bound.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("search box dimension {dim}: [{lower}, {upper}] is not a valid interval")]
pub struct DomainError {
    /// The dimension.
    pub dim: usize,
    /// Its lower bound.
    pub lower: f64,
    /// Its upper bound.
    pub upper: f64,
}

impl Domain {
    /// The box `[lower, upper]`; refuses an empty or non-finite side.
    pub fn new(lower: Vec<f64>, upper: Vec<f64>) -> Result<Self, DomainError> {
        assert_eq!(lower.len(), upper.len(), "bounds of equal length");
        for (dim, (&lo, &hi)) in lower.iter().zip(&upper).enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(DomainError {
                    dim,
                    lower: lo,
                    upper: hi,
                });
            }
        }
        Ok(Self { lower, upper })
    }

    /// Its dimension.
    pub fn dim(&self) -> usize {
        self.lower.len()
    }

    /// `x` in unit-cube coordinates.
    pub fn to_unit(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(v, (lo, hi))| (v - lo) / (hi - lo))
            .collect()
    }

    /// The point of unit-cube coordinates `u`.
    pub fn from_unit(&self, u: &[f64]) -> Vec<f64> {
        u.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(v, (lo, hi))| lo + v.clamp(0.0, 1.0) * (hi - lo))
            .collect()
    }

    /// `x` moved into the box.
    pub fn clamp(&self, x: &[f64]) -> Vec<f64> {
        x.iter()
            .zip(self.lower.iter().zip(&self.upper))
            .map(|(v, (lo, hi))| v.clamp(*lo, *hi))
            .collect()
    }
}
