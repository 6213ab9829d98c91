//! Settings of the extraction: the noise floor of a taxel and the force that counts as touch.

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Thresholds of the contact decision.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TactileConfig {
    /// Taxel readings at or below this count are noise and ignored.
    pub noise_floor: u16,
    /// A finger touches when the force on its stronger pad reaches this many newtons.
    pub contact_force_n: f64,
    /// After a frame, how long the process polls for the next one before it blocks,
    /// microseconds (0: block at once). During a close frames come every physics step.
    pub poll_us: u64,
}

impl Default for TactileConfig {
    fn default() -> Self {
        Self {
            noise_floor: 30,
            contact_force_n: 0.05,
            poll_us: 2000,
        }
    }
}

/// A setting outside its range.
#[derive(Debug, Error, PartialEq)]
pub enum ConfigError {
    /// `noise_floor` at or above the 12-bit taxel full scale.
    #[error("noise_floor = {0}: must be below the 12-bit full scale 4095")]
    NoiseFloor(u16),
    /// `contact_force_n` not a positive finite number.
    #[error("contact_force_n = {0}: must be a positive number of newtons")]
    ContactForce(f64),
}

impl TactileConfig {
    /// The first setting out of range.
    pub fn check(&self) -> Result<(), ConfigError> {
        if self.noise_floor >= shared_types::TAXEL_MAX {
            return Err(ConfigError::NoiseFloor(self.noise_floor));
        }
        if !(self.contact_force_n.is_finite() && self.contact_force_n > 0.0) {
            return Err(ConfigError::ContactForce(self.contact_force_n));
        }
        Ok(())
    }
}

impl glance_runtime::Settings for TactileConfig {
    type Error = ConfigError;
    fn check(&self) -> Result<(), ConfigError> {
        TactileConfig::check(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_config_is_the_default_and_bad_values_are_named() {
        let text = include_str!("../../../configs/tactile.toml");
        let shipped: TactileConfig = toml::from_str(text).unwrap();
        assert_eq!(shipped, TactileConfig::default());
        let bad = TactileConfig {
            contact_force_n: f64::NAN,
            ..TactileConfig::default()
        };
        assert!(
            bad.check()
                .unwrap_err()
                .to_string()
                .contains("contact_force_n")
        );
        assert!(toml::from_str::<TactileConfig>("threshold = 3").is_err());
    }
}
