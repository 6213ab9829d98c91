//! What an experiment runs: the Table I trials (every object with every method, `trials`
//! times) and the attempts-to-N-grasps runs, numbered once so a resumed experiment gives
//! every trial the same number and seed.

use std::path::Path;

use serde::{Deserialize, Serialize};

use glance_supervisor::config::Invalid;
use glance_trials::{Goal, TrialSpec, TrialsSection, plan};
use shared_types::Method;

use crate::config::{ExperimentSection, TenGraspsSection};

/// Flags that shrink (or reshape) the config's experiment.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct Shrink {
    /// Objects to run instead of the config's (comma-separated).
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    pub objects: Option<Vec<String>>,
    /// Trials per object and method.
    #[arg(long, value_name = "N")]
    pub trials: Option<u32>,
    /// N_STOP: attempts per trial.
    #[arg(long, value_name = "N")]
    pub attempts: Option<u32>,
    /// Pipelines side by side (each takes the next trial when free).
    #[arg(long, value_name = "N")]
    pub lanes: Option<u32>,
    /// Runs per method of the attempts-to-10-grasps study.
    #[arg(long, value_name = "N")]
    pub runs: Option<u32>,
    /// Attempt cap of each run of that study.
    #[arg(long, value_name = "N")]
    pub cap: Option<u32>,
    /// Leave the attempts-to-10-grasps study out.
    #[arg(long)]
    pub no_ten_grasps: bool,
}

/// The attempts-to-N-grasps study and its trials.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TenGraspsPlan {
    /// The study's settings.
    pub study: TenGraspsSection,
    /// Its trials, numbered after Table I's.
    pub trials: Vec<TrialSpec>,
}

/// Every trial of the experiment, as `experiment.json` keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentPlan {
    /// The pipeline's name.
    pub name: String,
    /// Pipelines side by side.
    pub lanes: u32,
    /// The objects of Table I.
    pub objects: Vec<String>,
    /// The methods compared.
    pub methods: Vec<Method>,
    /// Table I's trials.
    pub table: Vec<TrialSpec>,
    /// The attempts-to-N-grasps study, if any.
    pub ten_grasps: Option<TenGraspsPlan>,
}

/// Why an experiment cannot be planned or resumed.
#[derive(Debug, thiserror::Error)]
pub enum PlanError {
    /// The config (named) has no `[trials]` table.
    #[error("{0}: the config has no [trials] table, so there is nothing to run")]
    NoTrials(String),
    /// A command-line flag with a value it cannot take.
    #[error("--{flag} {value}: {problem}")]
    Flag {
        /// The flag, without its dashes.
        flag: &'static str,
        /// The value given.
        value: String,
        /// What is wrong with it.
        problem: String,
    },
    /// The experiment the flags make is not a valid one.
    #[error("{key}: {problem}")]
    Invalid {
        /// The config key.
        key: String,
        /// What is wrong with its value.
        problem: String,
    },
    /// `experiment.json` cannot be read or written.
    #[error("{path}: {detail}")]
    File {
        /// The file.
        path: String,
        /// Why.
        detail: String,
    },
    /// The folder holds another experiment's plan.
    #[error(
        "{path} holds another experiment ({detail}); resume it with the same config and flags, \
         or pass another --out"
    )]
    Different {
        /// The plan file found.
        path: String,
        /// How the plans differ.
        detail: String,
    },
}

impl ExperimentPlan {
    /// The plan from the config's `[trials]` and `[experiment]` tables and the flags.
    pub fn new(
        name: &str,
        trials: Option<&TrialsSection>,
        experiment: Option<&ExperimentSection>,
        shrink: &Shrink,
    ) -> Result<Self, PlanError> {
        let mut section = trials
            .cloned()
            .ok_or(PlanError::NoTrials(name.to_owned()))?;
        let mut experiment = experiment.cloned().unwrap_or(ExperimentSection {
            lanes: 1,
            ten_grasps: None,
        });
        let at_least_one = |flag, v: Option<u32>| match v {
            Some(0) => Err(PlanError::Flag {
                flag,
                value: "0".into(),
                problem: "must be at least 1".into(),
            }),
            _ => Ok(v),
        };
        if let Some(objects) = &shrink.objects {
            if objects.is_empty() {
                return Err(PlanError::Flag {
                    flag: "objects",
                    value: String::new(),
                    problem: "names no object".into(),
                });
            }
            section.objects = objects.clone();
        }
        section.trials = at_least_one("trials", shrink.trials)?.unwrap_or(section.trials);
        section.attempts = at_least_one("attempts", shrink.attempts)?.unwrap_or(section.attempts);
        experiment.lanes = at_least_one("lanes", shrink.lanes)?.unwrap_or(experiment.lanes);
        if shrink.no_ten_grasps {
            experiment.ten_grasps = None;
        }
        if let Some(t) = &mut experiment.ten_grasps {
            t.runs = at_least_one("runs", shrink.runs)?.unwrap_or(t.runs);
            t.cap = at_least_one("cap", shrink.cap)?.unwrap_or(t.cap);
        }
        experiment
            .check()
            .map_err(|Invalid { key, problem }| PlanError::Invalid { key, problem })?;
        let table = plan(&section);
        let ten_grasps = experiment.ten_grasps.map(|study| {
            let mut trials = Vec::new();
            for method in &section.methods {
                for _ in 0..study.runs {
                    let trial = (table.len() + trials.len()) as u32 + 1;
                    trials.push(TrialSpec {
                        trial,
                        object: study.object.clone(),
                        method: *method,
                        seed: section.seed + u64::from(trial),
                        attempts: study.cap,
                        // A run has its answer at its N-th good grasp: no attempt after it.
                        goal: Some(Goal {
                            grasps: study.grasps,
                            pfc: study.pfc,
                        }),
                    });
                }
            }
            TenGraspsPlan { study, trials }
        });
        Ok(Self {
            name: name.to_owned(),
            lanes: experiment.lanes,
            objects: section.objects,
            methods: section.methods,
            table,
            ten_grasps,
        })
    }

    /// Every trial, Table I first.
    pub fn all(&self) -> impl Iterator<Item = &TrialSpec> {
        self.table
            .iter()
            .chain(self.ten_grasps.iter().flat_map(|t| t.trials.iter()))
    }

    /// Writes `experiment.json` in `dir`, or checks that the one there is this plan (a
    /// resumed experiment must run the same trials). The lanes may differ.
    pub fn record(&self, dir: &Path) -> Result<(), PlanError> {
        let path = dir.join("experiment.json");
        let file = |detail: String| PlanError::File {
            path: path.display().to_string(),
            detail,
        };
        match std::fs::read_to_string(&path) {
            Ok(text) => {
                let old: ExperimentPlan = serde_json::from_str(&text)
                    .map_err(|e| file(format!("not an experiment plan: {e}")))?;
                let same = Self {
                    lanes: self.lanes,
                    ..old.clone()
                };
                if &same != self {
                    let detail = format!(
                        "{} Table I trials and {} attempts-to-grasps runs, against {} and {} now",
                        old.table.len(),
                        old.ten_grasps.as_ref().map_or(0, |t| t.trials.len()),
                        self.table.len(),
                        self.ten_grasps.as_ref().map_or(0, |t| t.trials.len()),
                    );
                    return Err(PlanError::Different {
                        path: path.display().to_string(),
                        detail,
                    });
                }
                Ok(())
            }
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
                std::fs::create_dir_all(dir).map_err(|e| file(e.to_string()))?;
                let text = serde_json::to_string_pretty(self).expect("a plan serialises");
                std::fs::write(&path, text).map_err(|e| file(e.to_string()))
            }
            Err(e) => Err(file(e.to_string())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trials() -> TrialsSection {
        TrialsSection {
            objects: vec!["softball".into(), "book".into()],
            methods: vec![Method::Bo, Method::Baseline],
            trials: 3,
            attempts: 60,
            seed: 7,
        }
    }

    fn experiment() -> ExperimentSection {
        ExperimentSection {
            lanes: 2,
            ten_grasps: Some(TenGraspsSection {
                object: "chips_can".into(),
                runs: 5,
                cap: 300,
                grasps: 10,
                pfc: 0.8,
            }),
        }
    }

    #[test]
    fn numbers_table_trials_then_the_grasp_runs_with_their_seeds() {
        let shrink = Shrink {
            objects: Some(vec!["softball".into()]),
            trials: Some(2),
            attempts: Some(20),
            runs: Some(2),
            cap: Some(50),
            ..Shrink::default()
        };
        let p =
            ExperimentPlan::new("paper", Some(&trials()), Some(&experiment()), &shrink).unwrap();
        assert_eq!(p.table.len(), 4);
        assert!(
            p.table
                .iter()
                .all(|t| t.attempts == 20 && t.object == "softball")
        );
        let runs = &p.ten_grasps.as_ref().unwrap().trials;
        assert_eq!(runs.len(), 4);
        assert_eq!((runs[0].trial, runs[0].seed, runs[0].attempts), (5, 12, 50));
        let numbers: Vec<u32> = p.all().map(|t| t.trial).collect();
        assert_eq!(numbers, (1..=8).collect::<Vec<_>>());
        let e = ExperimentPlan::new(
            "paper",
            Some(&trials()),
            None,
            &Shrink {
                trials: Some(0),
                ..Shrink::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("--trials 0"), "{e}");
    }

    #[test]
    fn a_resumed_experiment_must_plan_the_same_trials() {
        let dir = tempfile::tempdir().unwrap();
        let full = ExperimentPlan::new("paper", Some(&trials()), None, &Shrink::default()).unwrap();
        full.record(dir.path()).unwrap();
        let more_lanes = ExperimentPlan {
            lanes: 4,
            ..full.clone()
        };
        more_lanes.record(dir.path()).unwrap();
        let fewer = Shrink {
            trials: Some(1),
            ..Shrink::default()
        };
        let other = ExperimentPlan::new("paper", Some(&trials()), None, &fewer).unwrap();
        let e = other.record(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains("experiment.json") && e.contains("12 Table I"),
            "{e}"
        );
    }
}
