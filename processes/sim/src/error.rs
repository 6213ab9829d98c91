//! What can go wrong building or driving the simulated world.

use thiserror::Error;

/// Why the simulator cannot build or drive a trial.
#[derive(Debug, Error)]
pub enum SimError {
    /// An object name that is neither built in nor given as a mesh.
    #[error(
        "unknown object '{name}': known objects are {known}, or give a mesh in [objects.{name}]"
    )]
    UnknownObject {
        /// The name asked for.
        name: String,
        /// The names it knows.
        known: String,
    },
    /// An object mesh that does not load.
    #[error(transparent)]
    Mesh(#[from] glance_mesh::ObjError),
    /// An object whose shape the physics cannot take.
    #[error("object '{object}': {reason}")]
    Shape {
        /// The object.
        object: String,
        /// Why.
        reason: String,
    },
    /// A setting out of range.
    #[error("config {field} = {value}: {reason}")]
    Config {
        /// The setting.
        field: &'static str,
        /// Its value.
        value: String,
        /// Why it is refused.
        reason: &'static str,
    },
    /// The hand model does not load.
    #[error(transparent)]
    Kinematics(#[from] glance_kinematics::KinematicsError),
}
