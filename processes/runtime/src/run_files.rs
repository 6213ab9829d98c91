//! Where processes leave files in the run folder (`$GLANCE_RUN_DIR`) for each other and for
//! the supervisor's report: one place, so writer and reader agree on the layout.

use std::path::{Path, PathBuf};

/// The shape model's folder: its trial logs and the settings it ran with.
pub fn gpis_dir(run_dir: &Path) -> PathBuf {
    run_dir.join("gpis")
}

/// The settings the shape model ran with (TOML), so a report rebuilds exactly its models.
pub fn gpis_settings(run_dir: &Path) -> PathBuf {
    gpis_dir(run_dir).join("settings.toml")
}

/// The true surface of `object` in the world frame (OBJ, metres), when the driver knows it
/// (a simulator does; a hardware driver may not).
pub fn truth_mesh(run_dir: &Path, object: &str) -> PathBuf {
    run_dir.join("truth").join(format!("{object}.obj"))
}

/// The run folder named by `GLANCE_RUN_DIR`, when the supervisor set one.
pub fn run_dir_from_env() -> Option<PathBuf> {
    std::env::var_os(crate::env::RUN_DIR).map(PathBuf::from)
}
