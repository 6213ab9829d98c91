//! What can go wrong building or driving the simulated world.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum SimError {
    #[error(
        "unknown object '{name}': known objects are {known}, or give a mesh in [objects.{name}]"
    )]
    UnknownObject { name: String, known: String },
    #[error(transparent)]
    Mesh(#[from] glance_mesh::ObjError),
    #[error("object '{object}': {reason}")]
    Shape { object: String, reason: String },
    #[error("config {field} = {value}: {reason}")]
    Config {
        field: &'static str,
        value: String,
        reason: &'static str,
    },
    #[error(transparent)]
    Kinematics(#[from] glance_kinematics::KinematicsError),
}
