//! Errors of the shape model, each naming the value that is wrong.

use crate::cholesky::NotPositiveDefinite;

/// Why an observation or a query was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GpisError {
    /// A camera cloud without points.
    #[error("the camera cloud is empty: the model needs at least one point")]
    EmptyCloud,
    /// A camera point with a NaN or an infinity.
    #[error("camera point {index} has a non-finite coordinate {point:?}")]
    NonFinite {
        /// The point's index in the cloud.
        index: usize,
        /// The point.
        point: [f64; 3],
    },
    /// A cloud whose points all coincide.
    #[error(
        "the camera cloud has zero extent (all {count} points coincide): no scene box can be built"
    )]
    Degenerate {
        /// Points in the cloud.
        count: usize,
    },
    /// A camera cloud that is all support.
    #[error(
        "the camera cloud holds no object: {support} of its {count} points lie on the support plane and none above it"
    )]
    NoObject {
        /// Points in the cloud.
        count: usize,
        /// Points on the support.
        support: usize,
    },
    /// More support points than the model holds.
    #[error("{count} points exceed the model's capacity of {capacity} support points")]
    OverCapacity {
        /// Points wanted.
        count: usize,
        /// The model's capacity.
        capacity: usize,
    },
    /// A touch outside the scene box the camera cloud set.
    #[error("point {point:?} lies outside the scene box {min:?} .. {max:?}")]
    OutsideScene {
        /// The point.
        point: [f64; 3],
        /// The box's lower corner.
        min: [f64; 3],
        /// The box's upper corner.
        max: [f64; 3],
    },
    /// A setting out of range.
    #[error("config: {field}: {problem}")]
    Config {
        /// The setting.
        field: &'static str,
        /// What is wrong.
        problem: String,
    },
    /// The kernel matrix lost positive definiteness.
    #[error(transparent)]
    Numerical(#[from] NotPositiveDefinite),
}
