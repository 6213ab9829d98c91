//! A run of trials: the supervised pipeline with the trial protocol plugged in, resumed when
//! its run folder already holds results of the same trials.

use std::path::PathBuf;

use glance_runtime::RunFolder;
use glance_runtime::json_lines::JsonLinesError;
use glance_supervisor::config::Pipeline;
use glance_supervisor::latency::Latency;
use glance_supervisor::run::{Run, RunError};
use glance_supervisor::supervise::Ending;
use indicatif::ProgressBar;

use crate::results::{self, ResultLine};
use crate::runner::TrialRunner;
use crate::spec::{TrialQueue, TrialSpec};
use crate::summary::{TrialFailure, TrialSummary};

/// Why a run of trials could not start or record how it went.
#[derive(Debug, thiserror::Error)]
pub enum TrialsError {
    /// The pipeline could not start or record its run.
    #[error(transparent)]
    Run(#[from] RunError),
    #[error(
        "{}: it holds the results of another config (its trial {trial} is {found}, this \
         config plans {planned}); give another --out folder",
        dir.display()
    )]
    /// The run folder holds results of another plan of trials.
    OtherRun {
        /// The run folder.
        dir: PathBuf,
        /// The first trial that differs.
        trial: u32,
        /// That trial as the folder holds it.
        found: String,
        /// That trial as this config plans it.
        planned: String,
    },
    /// The results file cannot be read.
    #[error("{}: {source}", dir.display())]
    Results {
        /// The run folder.
        dir: PathBuf,
        /// Why.
        #[source]
        source: JsonLinesError,
    },
}

/// What a run of trials leaves behind.
#[derive(Debug)]
pub struct TrialsOutcome {
    /// How the pipeline ended.
    pub ending: Ending,
    /// The run folder (absolute).
    pub folder: RunFolder,
    /// The latency of this session.
    pub latency: Latency,
    /// The finished trials, in the order they finished.
    pub summaries: Vec<TrialSummary>,
    /// Trials that could not go on, with the reason.
    pub failures: Vec<TrialFailure>,
}

/// What a run folder's `results.jsonl` already holds (a run resumed into the same folder),
/// refused when it comes from another plan of trials.
fn written_results(
    folder: &RunFolder,
    planned: &[TrialSpec],
) -> Result<Vec<ResultLine>, TrialsError> {
    let dir = folder.dir();
    let lines = results::read(folder).map_err(|source| TrialsError::Results {
        dir: dir.to_owned(),
        source,
    })?;
    let describe = |object: &str, method: shared_types::Method, seed: u64, n_stop: u32| {
        format!("{object} with {method}, seed {seed}, N_STOP {n_stop}")
    };
    for line in &lines {
        let spec = planned.iter().find(|s| s.trial == line.trial);
        let same = spec.is_some_and(|s| {
            (s.object.as_str(), s.method, s.seed, s.attempts)
                == (line.object.as_str(), line.method, line.seed, line.n_stop)
        });
        if !same {
            return Err(TrialsError::OtherRun {
                dir: dir.to_owned(),
                trial: line.trial,
                found: describe(&line.object, line.method, line.seed, line.n_stop),
                planned: spec.map_or("no such trial".to_owned(), |s| {
                    describe(&s.object, s.method, s.seed, s.attempts)
                }),
            });
        }
    }
    Ok(lines)
}

/// Runs the trials of `queue` (planned as `planned`) on `pipeline` in `run_dir` until they
/// are done or the pipeline stops; trials the folder already finished are not run again.
pub fn run_trials(
    pipeline: &Pipeline,
    instance: glance_runtime::Instance,
    run_dir: &std::path::Path,
    planned: &[TrialSpec],
    queue: TrialQueue,
    progress: ProgressBar,
) -> Result<TrialsOutcome, TrialsError> {
    let written = written_results(&RunFolder::new(run_dir), planned)?;
    let run = Run::prepare(pipeline, instance, run_dir)?;
    let folder = run.folder().clone();
    let mut runner = TrialRunner::new(queue, progress, run.instance(), &folder, &written)
        .map_err(RunError::from)?;
    let ending = run.supervise(&mut runner)?;
    let (summaries, failures) = runner.into_records();
    let latency = run.finish(&ending)?;
    Ok(TrialsOutcome {
        ending,
        folder,
        latency,
        summaries,
        failures,
    })
}
