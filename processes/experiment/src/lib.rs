//! Glance's runs and experiments over the supervisor and the trial protocol: a whole config,
//! one run with its report, the paper's protocol on lanes side by side with its tables, and the
//! soak test that kills processes while runs go on.

#![warn(missing_docs)]

pub mod config;
pub mod lanes;
pub mod merge;
pub mod plan;
pub mod progress;
pub mod run;
pub mod shard;
pub mod soak;
pub mod stats;
pub mod table;
pub mod ten_grasps;

pub use config::{Config, Overrides, RECORDER, Replay};
pub use lanes::{ExperimentOutcome, run_experiment};
pub use merge::merge_experiments;
pub use plan::{ExperimentPlan, PlanError, Shrink};
pub use run::{RunOptions, RunOutcome, rewrite_report, run};
pub use shard::Shard;
