//! URDF problems, each naming the joint or element at fault.

/// Why a hand or arm model could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// The URDF text does not parse.
    #[error("URDF: {0}")]
    Urdf(String),
    /// A hand model file could not be read or is wrong: the file, and what.
    #[error("{}: {detail}", path.display())]
    File {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong.
        detail: String,
    },
    /// A joint the SDH2 model needs is not in the URDF.
    #[error("URDF: joint '{0}' is missing")]
    MissingJoint(String),
    /// A joint of the wrong type.
    #[error("URDF: joint '{joint}' is {found}, expected {expected}")]
    WrongType {
        /// The joint.
        joint: String,
        /// Its type in the URDF.
        found: String,
        /// The type it must have.
        expected: &'static str,
    },
    /// Joint limits that are not finite or not ordered.
    #[error("URDF: joint '{joint}' has limits [{lower}, {upper}] (need lower < upper, finite)")]
    BadLimits {
        /// The joint.
        joint: String,
        /// Its lower limit, radians.
        lower: f64,
        /// Its upper limit, radians.
        upper: f64,
    },
    /// A velocity limit that is not positive.
    #[error("URDF: joint '{joint}' has velocity limit {velocity} (need > 0)")]
    BadVelocity {
        /// The joint.
        joint: String,
        /// Its velocity limit, rad/s.
        velocity: f64,
    },
    /// A joint axis of zero or non-finite length.
    #[error("URDF: joint '{joint}' has a zero or non-finite axis")]
    BadAxis {
        /// The joint.
        joint: String,
    },
    /// A coupled joint that does not mimic its partner.
    #[error("URDF: joint '{joint}' must mimic '{expected}'")]
    BadMimic {
        /// The joint.
        joint: String,
        /// The joint it must mimic.
        expected: &'static str,
    },
    /// An arm whose chain from its root to the hand's palm is not a 7-joint serial arm.
    #[error("URDF: {0}")]
    ArmChain(String),
    /// An effort (torque) limit that is not positive.
    #[error("URDF: joint '{joint}' has effort limit {effort} (need > 0)")]
    BadEffort {
        /// The joint.
        joint: String,
        /// Its effort limit, N m.
        effort: f64,
    },
    /// A link whose inertial or collision element Glance cannot use.
    #[error("URDF: link '{link}': {detail}")]
    BadLink {
        /// The link.
        link: String,
        /// What is wrong.
        detail: String,
    },
    /// A joint in the wrong place of its finger's chain.
    #[error("URDF: joint '{joint}' connects '{parent}', expected '{expected}'")]
    WrongParent {
        /// The joint.
        joint: String,
        /// The link it hangs from.
        parent: String,
        /// The link it must hang from.
        expected: String,
    },
}
