//! The trial protocol of a Glance run, plugged into the supervisor: the `[trials]` table, the
//! plan and queue of trials, announcing each on `trial/control`, recording every
//! `trial/result` and `trial/fault` in `results.jsonl`, and resuming a run folder.

#![warn(missing_docs)]

pub mod results;
pub mod run;
pub mod runner;
pub mod section;
pub mod spec;
pub mod summary;

pub use results::{ResultLine, ResultsFile};
pub use run::{TrialsError, TrialsOutcome, run_trials};
pub use runner::{TrialRunner, progress_bar};
pub use section::{TrialFlags, TrialsSection, check_object};
pub use spec::{Goal, TrialQueue, TrialSpec, plan};
pub use summary::{TrialFailure, TrialSummary};
