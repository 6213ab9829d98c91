//! The planner's settings, read from TOML (unknown keys refused), every value with its unit.

use serde::Deserialize;

use crate::pfc::PfcConfig;
use crate::prior::PriorConfig;
use crate::search::BoConfig;

/// Everything the grasp search needs besides the scene.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlannerConfig {
    /// Weight of PFC in y = lambda * PFC - sum f_IS^2 (dimensionless).
    pub lambda: f64,
    pub pfc: PfcConfig,
    pub bo: BoConfig,
    pub prior: PriorConfig,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            lambda: 1.0,
            pfc: PfcConfig::physical(),
            bo: BoConfig::default(),
            prior: PriorConfig::default(),
        }
    }
}

/// A setting the search cannot work with.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{field} = {value}: {reason}")]
pub struct ConfigError {
    pub field: &'static str,
    pub value: String,
    pub reason: &'static str,
}

impl PlannerConfig {
    /// Refuses a non-finite lambda and a PFC without samples.
    pub fn check(&self) -> Result<(), ConfigError> {
        if !self.lambda.is_finite() {
            return Err(ConfigError {
                field: "lambda",
                value: self.lambda.to_string(),
                reason: "must be a finite number",
            });
        }
        if self.pfc.samples == 0 {
            return Err(ConfigError {
                field: "pfc.samples",
                value: "0".into(),
                reason: "PFC needs at least one sample",
            });
        }
        Ok(())
    }
}

impl glance_runtime::Settings for PlannerConfig {
    type Error = ConfigError;
    fn check(&self) -> Result<(), ConfigError> {
        PlannerConfig::check(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_configs_match_the_presets() {
        let physical: PlannerConfig =
            toml::from_str(include_str!("../../../configs/planner.toml")).unwrap();
        assert_eq!(physical, PlannerConfig::default());
        let literal: PlannerConfig =
            toml::from_str(include_str!("../../../configs/planner-paper-literal.toml")).unwrap();
        assert_eq!(literal.pfc, PfcConfig::paper_literal());
        let e = toml::from_str::<PlannerConfig>("lambda = 1.0\nlamda = 2.0")
            .unwrap_err()
            .to_string();
        assert!(e.contains("lamda"), "{e}");
    }
}
