//! The `[trials]` table of a config: every object with every method, `trials` times each.

use glance_supervisor::config::Invalid;
use serde::Deserialize;
use shared_types::Method;

/// The `[trials]` table: the exploration trials the supervisor runs on the pipeline, every
/// object with every method, `trials` times each.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialsSection {
    /// Objects to explore (built-in names or `[objects.NAME]` of the simulator's settings).
    pub objects: Vec<String>,
    /// Methods to run on each object.
    #[serde(default = "default_methods")]
    pub methods: Vec<Method>,
    /// Trials per object and method.
    #[serde(default = "default_trials")]
    pub trials: u32,
    /// N_STOP: attempts of the method per trial (BO's pre-exploration comes on top).
    #[serde(default = "default_attempts")]
    pub attempts: u32,
    /// Seed of the first trial; trial k uses seed + k.
    #[serde(default)]
    pub seed: u64,
}

fn default_methods() -> Vec<Method> {
    vec![Method::Bo]
}
fn default_trials() -> u32 {
    1
}
fn default_attempts() -> u32 {
    60
}

impl TrialsSection {
    /// The key and the problem of the first bad value.
    pub fn check(&self) -> Result<(), Invalid> {
        if self.objects.is_empty() {
            return Err(Invalid::new("trials.objects", "names no object"));
        }
        if self.methods.is_empty() {
            return Err(Invalid::new("trials.methods", "names no method"));
        }
        for (i, o) in self.objects.iter().enumerate() {
            check_object(format!("trials.objects[{i}]"), o)?;
        }
        if self.trials == 0 || self.attempts == 0 {
            return Err(Invalid::new(
                "trials",
                "trials and attempts must be at least 1",
            ));
        }
        Ok(())
    }
}

/// An object name fits the payloads' name field.
pub fn check_object(key: String, name: &str) -> Result<(), Invalid> {
    if name.is_empty() || name.len() > shared_types::text::NAME_CAPACITY {
        return Err(Invalid::new(
            key,
            format!(
                "'{name}' must have 1 to {} bytes",
                shared_types::text::NAME_CAPACITY
            ),
        ));
    }
    Ok(())
}
