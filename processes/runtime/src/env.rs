//! Environment variables through which the supervisor configures its children.

/// Instance name; every iceoryx2 resource of the pipeline lives under it.
pub const INSTANCE: &str = "GLANCE_INSTANCE";
/// The process's name in the pipeline config.
pub const PROCESS: &str = "GLANCE_PROCESS";
/// File the process creates once it is ready (all its ports are open).
pub const READY_FILE: &str = "GLANCE_READY_FILE";
/// Directory the process writes its metrics dump into.
pub const METRICS_DIR: &str = "GLANCE_METRICS_DIR";
/// The run's output folder.
pub const RUN_DIR: &str = "GLANCE_RUN_DIR";
/// With `--check-config`: the objects a driver must resolve, comma-separated.
pub const CHECK_OBJECTS: &str = "GLANCE_CHECK_OBJECTS";
/// The hand's URDF file, for every process that models the hand (unset: the shipped SDH2).
pub const HAND_URDF: &str = "GLANCE_HAND_URDF";

/// The hand model file the pipeline names, if any.
pub fn hand_urdf() -> Option<std::path::PathBuf> {
    std::env::var_os(HAND_URDF).map(std::path::PathBuf::from)
}
/// The arm's URDF file, for every process that models the arm the hand is mounted on
/// (unset: the shipped iiwa 7 of `configs/iiwa7.urdf`).
pub const ARM_URDF: &str = "GLANCE_ARM_URDF";

/// The arm model file the pipeline names, if any.
pub fn arm_urdf() -> Option<std::path::PathBuf> {
    std::env::var_os(ARM_URDF).map(std::path::PathBuf::from)
}
