//! URDF problems, each naming the joint or element at fault.

/// Why a hand model could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    #[error("URDF: {0}")]
    Urdf(String),
    /// A hand model file could not be read or is wrong: the file, and what.
    #[error("{}: {detail}", path.display())]
    File {
        path: std::path::PathBuf,
        detail: String,
    },
    #[error("URDF: joint '{0}' is missing")]
    MissingJoint(String),
    #[error("URDF: joint '{joint}' is {found}, expected {expected}")]
    WrongType {
        joint: String,
        found: String,
        expected: &'static str,
    },
    #[error("URDF: joint '{joint}' has limits [{lower}, {upper}] (need lower < upper, finite)")]
    BadLimits {
        joint: String,
        lower: f64,
        upper: f64,
    },
    #[error("URDF: joint '{joint}' has velocity limit {velocity} (need > 0)")]
    BadVelocity { joint: String, velocity: f64 },
    #[error("URDF: joint '{joint}' has a zero or non-finite axis")]
    BadAxis { joint: String },
    #[error("URDF: joint '{joint}' must mimic '{expected}'")]
    BadMimic {
        joint: String,
        expected: &'static str,
    },
    #[error("URDF: joint '{joint}' connects '{parent}', expected '{expected}'")]
    WrongParent {
        joint: String,
        parent: String,
        expected: String,
    },
}
