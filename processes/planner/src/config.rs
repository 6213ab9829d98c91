//! The planner's settings, read from TOML (unknown keys refused), every value with its unit.

use serde::Deserialize;

use crate::pfc::PfcConfig;
use crate::prior::PriorConfig;
use crate::reach::ReachConfig;
use crate::search::BoConfig;

/// Everything the grasp search needs besides the scene. A settings file may give any part of
/// it: what it leaves out keeps its default.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlannerConfig {
    /// Weight of PFC in y = lambda * PFC - sum f_IS^2 (dimensionless).
    pub lambda: f64,
    /// Grasp quality.
    pub pfc: PfcConfig,
    /// The Bayesian optimiser.
    pub bo: BoConfig,
    /// The pre-exploration prior.
    pub prior: PriorConfig,
    /// Which grasps the end of a trial tests with lift and shake.
    pub holds: HoldsConfig,
    /// Which wrist poses the search may ask for.
    pub reach: ReachConfig,
}

/// Which grasps a trial tests with lift and shake at its end.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HoldsConfig {
    /// The best stable grasps (PFC > 0.5), best first: what the trial's hold rates count.
    pub best: usize,
    /// Attempts with every finger touching, drawn at random (seeded by the trial's seed)
    /// whatever their PFC, besides the best: hold tests that show how PFC predicts holding.
    pub sampled: usize,
    /// Samples of the PFC that picks and labels the grasps tested: re-estimated, on the model
    /// an attempt was scored on, for every stable attempt (and every one on which all fingers
    /// touched when `sampled` draws from them). The search's
    /// N_S-sample PFC is +-0.15 at N_S = 10, and the best of dozens of such estimates is
    /// biased upward; 0 keeps the search's.
    pub confirm_samples: usize,
    /// Rate each tested grasp by whether it carries the object: the load-aware PFC of the
    /// contacts its squeeze made, against the weight the driver measured (`crate::carry`).
    pub rate_carry: bool,
}

impl Default for HoldsConfig {
    fn default() -> Self {
        Self {
            best: 3,
            sampled: 0,
            confirm_samples: 100,
            rate_carry: true,
        }
    }
}

impl Default for PlannerConfig {
    fn default() -> Self {
        Self {
            lambda: 1.0,
            pfc: PfcConfig::physical(),
            bo: BoConfig::default(),
            prior: PriorConfig::default(),
            holds: HoldsConfig::default(),
            reach: ReachConfig::default(),
        }
    }
}

/// A setting the search cannot work with.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("{field} = {value}: {reason}")]
pub struct ConfigError {
    /// The setting.
    pub field: &'static str,
    /// Its value.
    pub value: String,
    /// Why it is refused.
    pub reason: String,
}

/// What a number must be.
#[derive(Debug, Clone, Copy)]
enum Range {
    Finite,
    Positive,
    NonNegative,
    /// Between 0 and 1, both included.
    Unit,
    /// A count of at least this.
    AtLeast(usize),
}

impl Range {
    fn check(self, field: &'static str, value: f64) -> Result<(), ConfigError> {
        let (ok, reason) = match self {
            Range::Finite => (value.is_finite(), "must be a finite number".to_owned()),
            Range::Positive => (
                value.is_finite() && value > 0.0,
                "must be a positive finite number".to_owned(),
            ),
            Range::NonNegative => (
                value.is_finite() && value >= 0.0,
                "must be a finite number, 0 or more".to_owned(),
            ),
            Range::Unit => (
                (0.0..=1.0).contains(&value),
                "must lie between 0 and 1".to_owned(),
            ),
            Range::AtLeast(n) => (value >= n as f64, format!("must be at least {n}")),
        };
        if ok {
            return Ok(());
        }
        Err(ConfigError {
            field,
            value: value.to_string(),
            reason,
        })
    }
}

impl PlannerConfig {
    /// Refuses every number outside the range the search can work with, naming its key.
    pub fn check(&self) -> Result<(), ConfigError> {
        use Range::*;
        let (p, b, h, r) = (&self.pfc, &self.bo, &self.bo.hyper, &self.prior);
        let checks: [(&'static str, f64, Range); 22] = [
            ("lambda", self.lambda, Finite),
            ("pfc.samples", p.samples as f64, AtLeast(1)),
            ("pfc.epsilon_threshold", p.epsilon_threshold, NonNegative),
            ("pfc.friction_mean", p.friction_mean, Positive),
            ("pfc.friction_sd", p.friction_sd, NonNegative),
            ("pfc.normal_sd", p.normal_sd, NonNegative),
            ("pfc.contact_sd_m", p.contact_sd_m, NonNegative),
            // Fewer than 3 edges is no cone: the wrench space cannot reach 6 dimensions.
            ("pfc.cone_edges", p.cone_edges as f64, AtLeast(3)),
            ("pfc.torsion_m", p.torsion_m, NonNegative),
            ("bo.hyper.signal_sd", h.signal_sd, Positive),
            ("bo.hyper.length", h.length, Positive),
            ("bo.hyper.noise_sd", h.noise_sd, Positive),
            ("bo.refit_every", b.refit_every as f64, AtLeast(1)),
            ("bo.candidates", b.candidates as f64, AtLeast(1)),
            ("bo.local_step", b.local_step, Positive),
            ("bo.local_tolerance", b.local_tolerance, Positive),
            ("prior.good_pfc", r.good_pfc, Unit),
            ("prior.max_attempts", r.max_attempts as f64, AtLeast(1)),
            ("bo.local_starts", b.local_starts as f64, AtLeast(1)),
            (
                "reach.approach_distance",
                self.reach.approach_distance,
                NonNegative,
            ),
            ("reach.lift_height", self.reach.lift_height, NonNegative),
            ("reach.shake_turn_rad", self.reach.shake_turn_rad, Finite),
        ];
        for v in self.reach.ready_deg {
            Finite.check("reach.ready_deg", v)?;
        }
        for (field, value, range) in checks {
            range.check(field, value)?;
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

    #[test]
    fn a_partial_file_keeps_the_defaults_and_bad_numbers_are_named() {
        let partial: PlannerConfig = toml::from_str("[pfc]\nsamples = 20").unwrap();
        assert_eq!(partial.pfc.samples, 20);
        assert_eq!(partial.bo, PlannerConfig::default().bo);
        for (text, key) in [
            ("[pfc]\nfriction_mean = -0.8", "pfc.friction_mean"),
            ("[pfc]\ncontact_sd_m = inf", "pfc.contact_sd_m"),
            ("[pfc]\ncone_edges = 2", "pfc.cone_edges"),
            ("[bo.hyper]\nlength = 0.0", "bo.hyper.length"),
            ("[prior]\ngood_pfc = 1.5", "prior.good_pfc"),
            ("lambda = nan", "lambda"),
        ] {
            let config: PlannerConfig = toml::from_str(text).unwrap();
            let err = config.check().expect_err(text).to_string();
            assert!(err.starts_with(key), "{text}: {err}");
        }
    }
}
