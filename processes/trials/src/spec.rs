//! The trials of a run: the plan every object x method x repetition expands to, and the queue
//! one run, or the lanes of an experiment, take them from.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};

use serde::{Deserialize, Serialize};
use shared_types::{Method, TrialControl};

use crate::section::TrialsSection;

/// One trial to run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialSpec {
    /// The trial's number, from 1.
    pub trial: u32,
    /// The object explored.
    pub object: String,
    /// The method that chooses the grasps.
    pub method: Method,
    /// The seed every random draw of the trial derives from.
    pub seed: u64,
    /// N_STOP: the attempts of the method.
    pub attempts: u32,
    /// Stop earlier, once this goal is reached.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub goal: Option<Goal>,
}

impl TrialSpec {
    /// The trial a validated `trial/control` start announces.
    pub fn of_control(c: &TrialControl) -> Self {
        Self {
            trial: c.header.trial,
            object: c.object_name().to_owned(),
            method: Method::try_from(c.method).unwrap_or(Method::Bo),
            seed: c.seed,
            attempts: c.n_stop,
            goal: (c.goal_grasps > 0).then_some(Goal {
                grasps: c.goal_grasps,
                pfc: c.goal_pfc,
            }),
        }
    }
}

/// A trial that ends once it has found `grasps` grasps with PFC above `pfc` (every attempt
/// counting, pre-exploration included), or at N_STOP if that comes first.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Goal {
    /// Grasps to find.
    pub grasps: u32,
    /// The PFC each must exceed.
    pub pfc: f64,
}

/// Every object with every method, `trials` times, numbered from 1.
pub fn plan(section: &TrialsSection) -> Vec<TrialSpec> {
    let mut out = Vec::new();
    for object in &section.objects {
        for method in &section.methods {
            for _ in 0..section.trials_for(*method) {
                let trial = out.len() as u32 + 1;
                out.push(TrialSpec {
                    trial,
                    object: object.clone(),
                    method: *method,
                    seed: section.seed + u64::from(trial),
                    attempts: section.attempts,
                    goal: None,
                });
            }
        }
    }
    out
}

/// Trials waiting to run, shared by the pipelines of an experiment (each takes the next when
/// it is free) or owned by one run.
#[derive(Debug, Clone, Default)]
pub struct TrialQueue(Arc<Mutex<VecDeque<TrialSpec>>>);

impl TrialQueue {
    /// A queue of `trials`, first first.
    pub fn new(trials: impl IntoIterator<Item = TrialSpec>) -> Self {
        Self(Arc::new(Mutex::new(trials.into_iter().collect())))
    }

    pub(crate) fn take(&self) -> Option<TrialSpec> {
        self.0.lock().expect("no holder panics").pop_front()
    }

    /// Keeps only the trials `keep` accepts.
    pub fn retain(&self, keep: impl FnMut(&TrialSpec) -> bool) {
        self.0.lock().expect("no holder panics").retain(keep)
    }

    /// Trials not taken yet.
    pub fn len(&self) -> usize {
        self.0.lock().expect("no holder panics").len()
    }

    /// No trial is waiting.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
