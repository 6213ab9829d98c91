//! Errors of the shape model, each naming the value that is wrong.

use crate::cholesky::NotPositiveDefinite;

/// Why an observation or a query was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GpisError {
    #[error("the camera cloud is empty: the model needs at least one point")]
    EmptyCloud,
    #[error("camera point {index} has a non-finite coordinate {point:?}")]
    NonFinite { index: usize, point: [f64; 3] },
    #[error(
        "the camera cloud has zero extent (all {count} points coincide): no scene box can be built"
    )]
    Degenerate { count: usize },
    #[error("{count} points exceed the model's capacity of {capacity} support points")]
    OverCapacity { count: usize, capacity: usize },
    #[error("point {point:?} lies outside the scene box {min:?} .. {max:?}")]
    OutsideScene {
        point: [f64; 3],
        min: [f64; 3],
        max: [f64; 3],
    },
    #[error("config: {field}: {problem}")]
    Config {
        field: &'static str,
        problem: String,
    },
    #[error(transparent)]
    Numerical(#[from] NotPositiveDefinite),
}
