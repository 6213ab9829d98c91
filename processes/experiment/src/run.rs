//! One run of a config: its processes, its trials when it explores, and the report of the run
//! folder at the end.

use std::path::{Path, PathBuf};

use glance_report::ReportError;
use glance_report::summary::write_summary;
use glance_runtime::RunFolder;
use glance_supervisor::latency::{Latency, LatencyError};
use glance_supervisor::run::{Run, RunRecord, choose_instance, default_run_dir, io};
use glance_supervisor::supervise::{Ending, NoProtocol};
use glance_trials::{
    TrialFailure, TrialQueue, TrialSummary, TrialsError, plan, progress_bar, results, run_trials,
};
use tracing::{info, warn};

use crate::config::Config;

/// Errors that prevent a run from starting or reporting.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The pipeline could not start or record its run.
    #[error(transparent)]
    Run(#[from] glance_supervisor::run::RunError),
    /// The trials could not start, or the folder holds another plan's.
    #[error(transparent)]
    Trials(#[from] TrialsError),
    /// The instance is not usable.
    #[error(transparent)]
    Runtime(#[from] glance_runtime::RuntimeError),
    /// The latency of the folder cannot be merged.
    #[error("collecting metrics: {0}")]
    Metrics(#[from] LatencyError),
    /// The report cannot be written.
    #[error("writing the report: {0}")]
    Report(#[from] ReportError),
}

/// Options of a run that the command line sets.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Run folder; default `runs/<date-time>-<pipeline>/`.
    pub out: Option<PathBuf>,
    /// Instance; default the config's, then `GLANCE_INSTANCE`, then `glance`.
    pub instance: Option<String>,
    /// Write the plots, meshes, pictures and `report.md` of the trials at the end.
    pub report: bool,
    /// The trials to run instead of the config's (an experiment's shared queue).
    pub trials: Option<TrialQueue>,
    /// A progress line to advance instead of a new one (an experiment's, shared by lanes).
    pub progress: Option<indicatif::ProgressBar>,
}

/// What a finished run leaves behind.
#[derive(Debug)]
pub struct RunOutcome {
    /// How the pipeline ended.
    pub ending: Ending,
    /// The run folder.
    pub run_dir: PathBuf,
    /// The latency of this session.
    pub latency: Latency,
    /// The finished trials.
    pub trials: Vec<TrialSummary>,
    /// Trials that could not go on, with the reason.
    pub failures: Vec<TrialFailure>,
}

/// Runs the pipeline of `config` to its end: its trials when it has a `[trials]` table
/// (resuming a run folder that holds results of the same trials), its jobs or until Ctrl-C
/// otherwise; writes the latency, `run.json`, `summary.json` and, when asked, the report.
pub fn run(config: &Config, options: &RunOptions) -> Result<RunOutcome, RunError> {
    let pipeline = &config.pipeline;
    let instance = choose_instance(pipeline, options.instance.as_deref())?;
    let Some(section) = &config.trials else {
        let run_dir = options
            .out
            .clone()
            .unwrap_or_else(|| default_run_dir(&pipeline.section.name));
        let run = Run::prepare(pipeline, instance, &run_dir)?;
        let ending = run.supervise(&mut NoProtocol)?;
        let latency = run.finish(&ending)?;
        return Ok(RunOutcome {
            ending,
            run_dir,
            latency,
            trials: Vec::new(),
            failures: Vec::new(),
        });
    };
    // An exploring run is named after its first object and method (`softball-bo`).
    let run_dir = options.out.clone().unwrap_or_else(|| {
        default_run_dir(&format!("{}-{}", section.objects[0], section.methods[0]))
    });
    let planned = plan(section);
    let queue = options
        .trials
        .clone()
        .unwrap_or_else(|| TrialQueue::new(planned.clone()));
    let progress = options
        .progress
        .clone()
        .unwrap_or_else(|| progress_bar(planned.len() as u64));
    let outcome = run_trials(
        pipeline,
        instance,
        &run_dir,
        &planned,
        queue,
        progress.clone(),
    )?;
    if options.progress.is_none() {
        progress.finish_and_clear();
    }
    let mut summaries = outcome.summaries;
    if options.report {
        let name = &pipeline.section.name;
        let rows = outcome.latency.rows();
        match glance_report::write_run_report(&outcome.folder, name, &mut summaries, &rows) {
            Ok(path) => info!("report {}", path.display()),
            // The results are safe in results.jsonl; a report that fails loses nothing.
            Err(e) => warn!("the report is incomplete: {e}"),
        }
    }
    write_summary(&outcome.folder, &summaries).map_err(io(&outcome.folder.summary()))?;
    Ok(RunOutcome {
        ending: outcome.ending,
        run_dir,
        latency: outcome.latency,
        trials: summaries,
        failures: outcome.failures,
    })
}

/// Writes the report of a finished (or interrupted) run folder again from what it holds:
/// `results.jsonl`, the GPIS logs, the true meshes and the metrics.
pub fn rewrite_report(run_dir: &Path) -> Result<(PathBuf, Vec<TrialSummary>), RunError> {
    let folder = RunFolder::new(run_dir);
    let lines = results::read(&folder).map_err(ReportError::from)?;
    let mut trials: Vec<TrialSummary> = lines
        .iter()
        .filter(|l| l.is_summary())
        .map(TrialSummary::from)
        .collect();
    let pipeline = RunRecord::read(&folder)
        .map(|r| r.pipeline)
        .unwrap_or_else(|| run_dir.display().to_string());
    let metrics = glance_supervisor::child::latest_metrics_dir(&folder);
    let latency = Latency::collect(&metrics)?;
    let path = glance_report::write_run_report(&folder, &pipeline, &mut trials, &latency.rows())?;
    write_summary(&folder, &trials).map_err(io(&folder.summary()))?;
    Ok((path, trials))
}
