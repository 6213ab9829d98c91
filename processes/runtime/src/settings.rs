//! A process's settings file: TOML whose unknown keys the type refuses, checked before use.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;

use crate::error::RuntimeError;

/// Settings a process loads from `--config FILE` (or takes as defaults without one).
pub trait Settings: DeserializeOwned + Default {
    /// Why settings are refused.
    type Error: std::fmt::Display;
    /// Refuses values outside their ranges, naming the field.
    fn check(&self) -> Result<(), Self::Error>;
}

/// The settings in `path`, or the defaults when there is none; every error names the file.
pub fn load_settings<T: Settings>(path: Option<&Path>) -> Result<T, RuntimeError> {
    let Some(path) = path else {
        return Ok(T::default());
    };
    let text = std::fs::read_to_string(path).map_err(|e| RuntimeError::io(path, e))?;
    let settings: T = toml::from_str(&text).map_err(|e| RuntimeError::Settings {
        path: path.to_owned(),
        detail: e.to_string(),
    })?;
    settings.check().map_err(|e| RuntimeError::Settings {
        path: path.to_owned(),
        detail: e.to_string(),
    })?;
    Ok(settings)
}

/// The flags every Glance process takes for its settings: `--config FILE`, and
/// `--check-config`, with which it loads and checks them (a driver also the objects named in
/// `GLANCE_CHECK_OBJECTS`), says what is wrong, and exits: `glance check` runs every process
/// of a pipeline so.
#[derive(Debug, Clone, clap::Args)]
pub struct SettingsArgs {
    /// Settings file (TOML); what it leaves out keeps its default. Default: built-in values.
    #[arg(long, value_name = "FILE", global = true)]
    pub config: Option<PathBuf>,
    /// Load and check the settings (a driver: also the objects in GLANCE_CHECK_OBJECTS, a
    /// comma-separated list), print the result and exit: 0 when they are usable.
    #[arg(long, global = true)]
    pub check_config: bool,
}

impl SettingsArgs {
    /// The settings of `--config`, checked.
    pub fn load<T: Settings>(&self) -> Result<T, RuntimeError> {
        load_settings(self.config.as_deref())
    }

    /// With `--check-config`: prints that the settings (already loaded) are usable and
    /// returns true, so the process exits at once.
    pub fn checked_only(&self, process: &str) -> bool {
        if self.check_config {
            let source = self
                .config
                .as_deref()
                .map_or("built-in settings".to_owned(), |p| p.display().to_string());
            println!("{process}: {source}: ok");
        }
        self.check_config
    }
}

/// The objects `glance check` asks a driver to resolve (`GLANCE_CHECK_OBJECTS`).
pub fn objects_to_check() -> Vec<String> {
    std::env::var(crate::env::CHECK_OBJECTS)
        .map(|v| {
            v.split(',')
                .map(str::trim)
                .filter(|s| !s.is_empty())
                .map(str::to_owned)
                .collect()
        })
        .unwrap_or_default()
}
