//! A process's settings file: TOML whose unknown keys the type refuses, checked before use.

use std::path::Path;

use serde::de::DeserializeOwned;

use crate::error::RuntimeError;

/// Settings a process loads from `--config FILE` (or takes as defaults without one).
pub trait Settings: DeserializeOwned + Default {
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
