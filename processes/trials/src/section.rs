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
    /// Trials per object for the methods named here instead of `trials` (by label, e.g.
    /// `{ antipodal = 10 }`: further baselines on fewer trials).
    #[serde(default)]
    pub trials_of: std::collections::BTreeMap<String, u32>,
    /// N_STOP: hand attempts per trial, BO's pre-exploration included.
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
    /// Trials per object of `method`.
    pub fn trials_for(&self, method: Method) -> u32 {
        self.trials_of
            .get(method.label())
            .copied()
            .unwrap_or(self.trials)
    }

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
        if self.trials == 0 {
            return Err(Invalid::new("trials.trials", "must be at least 1"));
        }
        for (name, &n) in &self.trials_of {
            let key = format!("trials.trials_of.{name}");
            parse_method(name).map_err(|problem| Invalid::new(key.clone(), problem))?;
            if n == 0 {
                return Err(Invalid::new(key, "must be at least 1"));
            }
        }
        if self.attempts == 0 {
            return Err(Invalid::new("trials.attempts", "must be at least 1"));
        }
        Ok(())
    }
}

/// Flags that replace values of the `[trials]` table for one run, so a one-off run needs no
/// config file of its own (`glance run` and `glance experiment` take them alike).
#[derive(Debug, Clone, Default, PartialEq, clap::Args)]
pub struct TrialFlags {
    /// Objects to run instead of the config's (comma-separated).
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    pub objects: Option<Vec<String>>,
    /// Methods to run instead of the config's (comma-separated: bo, baseline, antipodal,
    /// active_touch).
    #[arg(long, value_delimiter = ',', value_name = "NAMES", value_parser = parse_method)]
    pub methods: Option<Vec<Method>>,
    /// Trials per object and method.
    #[arg(long, value_name = "N")]
    pub trials: Option<u32>,
    /// N_STOP: hand attempts per trial, BO's pre-exploration included.
    #[arg(long, value_name = "N")]
    pub attempts: Option<u32>,
    /// Seed of the first trial (trial k uses seed + k).
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
}

fn parse_method(name: &str) -> Result<Method, String> {
    Method::from_label(name).ok_or_else(|| {
        let known: Vec<&str> = Method::ALL.iter().map(|m| m.label()).collect();
        format!("`{name}` is not a method ({})", known.join(", "))
    })
}

impl TrialFlags {
    /// `section` with the flags' values in place of its own, checked; the key of a bad
    /// value names its flag (`--trials`).
    pub fn apply(&self, section: &TrialsSection) -> Result<TrialsSection, Invalid> {
        let mut out = section.clone();
        if let Some(objects) = &self.objects {
            out.objects = objects.clone();
        }
        if let Some(methods) = &self.methods {
            out.methods = methods.clone();
        }
        if let Some(trials) = self.trials {
            // The flag sets every method's trials: a shrunken run is even.
            out.trials = trials;
            out.trials_of.clear();
        }
        out.attempts = self.attempts.unwrap_or(out.attempts);
        out.seed = self.seed.unwrap_or(out.seed);
        out.check().map_err(|e| {
            // `trials.objects[2]` -> `objects`: the flag, when it gave the bad value.
            let field = e.key.trim_start_matches("trials.");
            let field = field.split('[').next().unwrap_or(field);
            let given = match field {
                "objects" => self.objects.as_ref().map(|o| o.join(",")),
                "methods" => self
                    .methods
                    .as_ref()
                    .map(|m| m.iter().map(|m| m.label()).collect::<Vec<_>>().join(",")),
                "trials" => self.trials.map(|n| n.to_string()),
                "attempts" => self.attempts.map(|n| n.to_string()),
                _ => None,
            };
            let key = given.map(|value| format!("--{field} {value}"));
            Invalid::new(key.unwrap_or_else(|| e.key.clone()), e.problem)
        })?;
        Ok(out)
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

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> TrialsSection {
        TrialsSection {
            objects: vec!["softball".into()],
            methods: vec![Method::Bo],
            trials: 3,
            trials_of: Default::default(),
            attempts: 60,
            seed: 1,
        }
    }

    #[test]
    fn a_method_can_have_its_own_trial_count_and_a_bad_one_is_named() {
        let mut t = table();
        t.methods = vec![Method::Bo, Method::Antipodal];
        t.trials_of.insert("antipodal".into(), 1);
        t.check().unwrap();
        assert_eq!(
            (t.trials_for(Method::Bo), t.trials_for(Method::Antipodal)),
            (3, 1)
        );
        let flagged = TrialFlags {
            trials: Some(2),
            ..TrialFlags::default()
        };
        assert_eq!(flagged.apply(&t).unwrap().trials_for(Method::Antipodal), 2);
        t.trials_of.insert("bayes".into(), 2);
        let e = t.check().unwrap_err();
        assert_eq!(e.key, "trials.trials_of.bayes");
        assert!(e.problem.contains("not a method"), "{}", e.problem);
        t.trials_of.remove("bayes");
        t.trials_of.insert("baseline".into(), 0);
        assert_eq!(t.check().unwrap_err().key, "trials.trials_of.baseline");
    }

    #[test]
    fn flags_replace_the_tables_values_and_a_bad_one_is_named_with_its_value() {
        let flags = TrialFlags {
            objects: Some(vec!["book".into(), "pitcher".into()]),
            methods: Some(vec![Method::Bo, Method::Baseline]),
            attempts: Some(15),
            seed: Some(9),
            ..TrialFlags::default()
        };
        let changed = flags.apply(&table()).unwrap();
        assert_eq!(changed.objects, ["book", "pitcher"]);
        assert_eq!(changed.methods, [Method::Bo, Method::Baseline]);
        assert_eq!((changed.trials, changed.attempts, changed.seed), (3, 15, 9));
        assert_eq!(TrialFlags::default().apply(&table()).unwrap(), table());
        let zero = TrialFlags {
            attempts: Some(0),
            ..TrialFlags::default()
        };
        let e = zero.apply(&table()).unwrap_err();
        assert_eq!(
            (e.key.as_str(), e.problem.as_str()),
            ("--attempts 0", "must be at least 1")
        );
        let unnamed = TrialFlags {
            objects: Some(vec![String::new()]),
            ..TrialFlags::default()
        };
        assert_eq!(unnamed.apply(&table()).unwrap_err().key, "--objects ");
        let mut bad_table = table();
        bad_table.trials = 0;
        let e = TrialFlags::default().apply(&bad_table).unwrap_err();
        assert_eq!(e.key, "trials.trials", "a value no flag gave keeps its key");
    }
}
