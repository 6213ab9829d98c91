//! What an experiment runs: the Table I trials (every object with every method, `trials`
//! times) and the attempts-to-N-grasps runs, numbered once so a resumed experiment gives
//! every trial the same number and seed.

use std::path::Path;

use serde::{Deserialize, Serialize};

use glance_supervisor::config::Invalid;
use glance_trials::{Goal, TrialFlags, TrialSpec, TrialsSection, plan};
use shared_types::Method;

use crate::config::{ExperimentSection, TenGraspsSection};
use crate::shard::Shard;

/// Flags that shrink (or reshape) the config's experiment.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct Shrink {
    /// Objects, methods, trials, attempts and seed in place of the `[trials]` table's.
    #[command(flatten)]
    pub trials: TrialFlags,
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
    /// The share of the trials this folder runs, when the plan runs in shards.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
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
    /// Shards to merge that belong to different plans.
    #[error(
        "{path} is a shard of another experiment than {first} ({detail}): merge only the shards of one plan"
    )]
    Mismatch {
        /// The plan file that differs.
        path: String,
        /// The first shard's plan file.
        first: String,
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
        let section = trials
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
        let section = shrink
            .trials
            .apply(&section)
            .map_err(|Invalid { key, problem }| PlanError::Invalid { key, problem })?;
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
            let methods = study.methods.as_ref().unwrap_or(&section.methods);
            for object in &study.objects {
                for method in methods {
                    for _ in 0..study.runs {
                        let trial = (table.len() + trials.len()) as u32 + 1;
                        trials.push(TrialSpec {
                            trial,
                            object: object.clone(),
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
            shard: None,
        })
    }

    /// The same plan, of which this folder runs only `shard` (all of it with `None`).
    pub fn sharded(self, shard: Option<Shard>) -> Self {
        Self { shard, ..self }
    }

    /// Every trial, Table I first.
    pub fn all(&self) -> impl Iterator<Item = &TrialSpec> {
        self.table
            .iter()
            .chain(self.ten_grasps.iter().flat_map(|t| t.trials.iter()))
    }

    /// The trials this folder runs: its shard's, or all.
    pub fn mine(&self) -> impl Iterator<Item = &TrialSpec> {
        let shard = self.shard;
        self.all()
            .enumerate()
            .filter(move |(i, _)| shard.is_none_or(|s| s.holds(*i)))
            .map(|(_, t)| t)
    }

    /// How `other` differs from this plan in its trials (lanes and shard aside), if it does.
    pub fn differs_from(&self, other: &ExperimentPlan) -> Option<String> {
        let same = Self {
            lanes: self.lanes,
            shard: self.shard,
            ..other.clone()
        };
        (&same != self).then(|| {
            let count = |p: &ExperimentPlan| {
                format!(
                    "{} Table I trials and {} attempts-to-grasps runs",
                    p.table.len(),
                    p.ten_grasps.as_ref().map_or(0, |t| t.trials.len())
                )
            };
            if count(other) == count(self) {
                format!(
                    "{}, with other objects, methods, seeds or settings",
                    count(other)
                )
            } else {
                format!("{}, against {}", count(other), count(self))
            }
        })
    }

    /// Reads the `experiment.json` of `dir`.
    pub fn read(dir: &Path) -> Result<Self, PlanError> {
        let path = dir.join("experiment.json");
        let file = |detail: String| PlanError::File {
            path: path.display().to_string(),
            detail,
        };
        let text = std::fs::read_to_string(&path).map_err(|e| file(e.to_string()))?;
        serde_json::from_str(&text).map_err(|e| file(format!("not an experiment plan: {e}")))
    }

    /// Writes `experiment.json` in `dir`, or checks that the one there is this plan and
    /// shard (a resumed experiment must run the same trials). The lanes may differ.
    pub fn record(&self, dir: &Path) -> Result<(), PlanError> {
        let path = dir.join("experiment.json");
        let file = |detail: String| PlanError::File {
            path: path.display().to_string(),
            detail,
        };
        if path.exists() {
            let old = Self::read(dir)?;
            let detail = self.differs_from(&old).or_else(|| {
                (old.shard != self.shard).then(|| {
                    let name =
                        |s: Option<Shard>| s.map_or("all trials".into(), |s| format!("shard {s}"));
                    format!(
                        "{} of the plan, against {} now",
                        name(old.shard),
                        name(self.shard)
                    )
                })
            });
            return match detail {
                Some(detail) => Err(PlanError::Different {
                    path: path.display().to_string(),
                    detail,
                }),
                None => Ok(()),
            };
        }
        std::fs::create_dir_all(dir).map_err(|e| file(e.to_string()))?;
        let text = serde_json::to_string_pretty(self).expect("a plan serialises");
        std::fs::write(&path, text).map_err(|e| file(e.to_string()))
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
            trials_of: Default::default(),
            attempts: 60,
            seed: 7,
        }
    }

    fn experiment() -> ExperimentSection {
        ExperimentSection {
            lanes: 2,
            ten_grasps: Some(TenGraspsSection {
                objects: vec!["chips_can".into()],
                methods: None,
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
            trials: TrialFlags {
                objects: Some(vec!["softball".into()]),
                trials: Some(2),
                attempts: Some(20),
                ..TrialFlags::default()
            },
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
                trials: TrialFlags {
                    trials: Some(0),
                    ..TrialFlags::default()
                },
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
            trials: TrialFlags {
                trials: Some(1),
                ..TrialFlags::default()
            },
            ..Shrink::default()
        };
        let other = ExperimentPlan::new("paper", Some(&trials()), None, &fewer).unwrap();
        let e = other.record(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains("experiment.json") && e.contains("12 Table I"),
            "{e}"
        );
        let shard = full.clone().sharded("2/3".parse().ok());
        let e = shard.record(dir.path()).unwrap_err().to_string();
        assert!(
            e.contains("all trials of the plan, against shard 2/3"),
            "{e}"
        );
    }

    #[test]
    fn shards_split_the_plan_into_disjoint_shares_that_cover_it() {
        let plan = ExperimentPlan::new(
            "paper",
            Some(&trials()),
            Some(&experiment()),
            &Shrink::default(),
        )
        .unwrap();
        let all: Vec<u32> = plan.all().map(|t| t.trial).collect();
        let mut seen: Vec<u32> = (1..=3)
            .flat_map(|k| {
                let shard = plan.clone().sharded(Some(Shard { index: k, count: 3 }));
                let mine: Vec<u32> = shard.mine().map(|t| t.trial).collect();
                assert!(
                    mine.len().abs_diff(all.len() / 3) <= 1,
                    "shard {k}: {mine:?}"
                );
                assert_eq!(shard.differs_from(&plan), None);
                mine
            })
            .collect();
        seen.sort();
        assert_eq!(seen, all);
        let other = ExperimentPlan::new(
            "paper",
            Some(&TrialsSection {
                seed: 8,
                ..trials()
            }),
            Some(&experiment()),
            &Shrink::default(),
        )
        .unwrap();
        let detail = plan.differs_from(&other).unwrap();
        assert!(detail.contains("other objects, methods, seeds"), "{detail}");
    }
}
