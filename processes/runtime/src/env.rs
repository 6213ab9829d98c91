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
