//! One supervised run: instance and stale-resource checks, the run folder, supervision, and
//! the reports written at the end.

use std::path::{Path, PathBuf};

use glance_runtime::Instance;
use serde_json::json;
use shared_types::Stage;
use tracing::{info, warn};

use crate::child::RunPaths;
use crate::config::Pipeline;
use crate::latency::{Latency, table};
use crate::report;
use crate::results::ResultLine;
use crate::supervise::{Ending, Supervisor};
use crate::trials::{
    TrialFailure, TrialQueue, TrialRunner, TrialSpec, TrialSummary, plan, progress_bar,
};

/// Errors that prevent a run from starting or reporting.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Runtime(#[from] glance_runtime::RuntimeError),
    #[error(transparent)]
    Lock(#[from] glance_runtime::LockError),
    #[error(
        "instance '{instance}' has live node(s) of a process outside any pipeline: {nodes}. \
         Stop them, or pass --instance NAME to run beside them"
    )]
    InstanceBusy { instance: String, nodes: String },
    #[error(
        "{}: it holds the results of another config (its trial {trial} is {found}, this \
         config plans {planned}); give another --out folder",
        dir.display()
    )]
    OtherRun {
        dir: PathBuf,
        trial: u32,
        found: String,
        planned: String,
    },
    #[error("{}: {source}", dir.display())]
    Results {
        dir: PathBuf,
        #[source]
        source: glance_runtime::json_lines::JsonLinesError,
    },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("collecting metrics: {0}")]
    Metrics(String),
    #[error("writing the report: {0}")]
    Report(String),
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_owned(),
        source,
    }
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
    pub ending: Ending,
    pub run_dir: PathBuf,
    pub latency: Latency,
    pub trials: Vec<TrialSummary>,
    /// Trials that could not go on, with the reason.
    pub failures: Vec<TrialFailure>,
}

/// The instance a run uses: flag, then config, then environment, then the default.
pub fn choose_instance(
    pipeline: &Pipeline,
    flag: Option<&str>,
) -> Result<Instance, glance_runtime::RuntimeError> {
    match flag.or(pipeline.section.instance.as_deref()) {
        Some(name) => Instance::new(name),
        None => Instance::from_env(),
    }
}

/// The run folder's name: the pipeline's, or for an exploring pipeline its first object and
/// method (`softball-bo`).
fn run_name(pipeline: &Pipeline) -> String {
    match &pipeline.trials {
        Some(t) => format!("{}-{}", t.objects[0], t.methods[0]),
        None => pipeline.section.name.clone(),
    }
}

fn default_run_dir(name: &str) -> PathBuf {
    let stamp = jiff::Zoned::now().strftime("%Y%m%d-%H%M%S").to_string();
    let base = PathBuf::from("runs").join(format!("{stamp}-{name}"));
    let mut dir = base.clone();
    let mut n = 2;
    while dir.exists() {
        dir = PathBuf::from(format!("{}-{n}", base.display()));
        n += 1;
    }
    dir
}

/// Writes `summary.json`: the trials of the run with their GPIS evolution.
pub fn write_summary(run_dir: &Path, trials: &[TrialSummary]) -> Result<(), RunError> {
    let path = run_dir.join("summary.json");
    let text =
        serde_json::to_string_pretty(&json!({ "trials": trials })).expect("summary serialises");
    std::fs::write(&path, text).map_err(io(&path))
}

/// Writes the report of a finished (or interrupted) run folder again from what it holds:
/// `results.jsonl`, the GPIS logs, the true meshes and the metrics.
pub fn rewrite_report(run_dir: &Path) -> Result<(PathBuf, Vec<TrialSummary>), RunError> {
    let lines = crate::results::read(run_dir).map_err(|e| RunError::Report(e.to_string()))?;
    let mut trials: Vec<TrialSummary> = lines
        .iter()
        .filter(|l| l.is_summary())
        .map(TrialSummary::from)
        .collect();
    let run_json = run_dir.join("run.json");
    let pipeline = std::fs::read_to_string(&run_json)
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v["pipeline"].as_str().map(str::to_owned))
        .unwrap_or_else(|| run_dir.display().to_string());
    let metrics = crate::child::latest_metrics_dir(run_dir);
    let latency = Latency::collect(&metrics).map_err(RunError::Metrics)?;
    let path = report::write_run_report(run_dir, &pipeline, &mut trials, &latency.rows())
        .map_err(|e| RunError::Report(e.to_string()))?;
    write_summary(run_dir, &trials)?;
    Ok((path, trials))
}

/// What a run folder's `results.jsonl` already holds (a run resumed into the same folder),
/// refused when it comes from another plan of trials.
fn written_results(run_dir: &Path, planned: &[TrialSpec]) -> Result<Vec<ResultLine>, RunError> {
    let lines = crate::results::read(run_dir).map_err(|source| RunError::Results {
        dir: run_dir.to_owned(),
        source,
    })?;
    let describe = |object: &str, method: &str, seed: u64, n_stop: u32| {
        format!("{object} with {method}, seed {seed}, N_STOP {n_stop}")
    };
    for line in &lines {
        let spec = planned.iter().find(|s| s.trial == line.trial);
        let same = spec.is_some_and(|s| {
            (s.object.as_str(), s.method.as_str(), s.seed, s.attempts)
                == (
                    line.object.as_str(),
                    line.method.as_str(),
                    line.seed,
                    line.n_stop,
                )
        });
        if !same {
            return Err(RunError::OtherRun {
                dir: run_dir.to_owned(),
                trial: line.trial,
                found: describe(&line.object, &line.method, line.seed, line.n_stop),
                planned: spec.map_or("no such trial".to_owned(), |s| {
                    describe(&s.object, &s.method, s.seed, s.attempts)
                }),
            });
        }
    }
    Ok(lines)
}

/// Removes the resources of dead nodes, waiting a few seconds for live ones to end: the
/// children of a supervisor that was killed end on their parent-death signal, just after it.
fn orphans_gone(instance: &Instance) -> Result<glance_runtime::StaleCleanup, RunError> {
    let patience = std::time::Instant::now() + std::time::Duration::from_secs(5);
    loop {
        let cleanup = glance_runtime::remove_stale_resources(instance)?;
        if cleanup.alive.is_empty() || std::time::Instant::now() > patience {
            return Ok(cleanup);
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

/// Locks the instance, cleans stale resources, runs the pipeline to its end and writes the
/// latency reports. A run folder that holds results of the same trials is resumed.
pub fn run_pipeline(pipeline: &Pipeline, options: &RunOptions) -> Result<RunOutcome, RunError> {
    let instance = choose_instance(pipeline, options.instance.as_deref())?;
    let _lock = glance_runtime::InstanceLock::acquire(
        &instance,
        &format!("glance run {}", pipeline.source.display()),
    )?;
    let cleanup = orphans_gone(&instance)?;
    if cleanup.removed > 0 {
        info!(
            instance = instance.name(),
            "removed the resources of {} dead node(s)", cleanup.removed
        );
    }
    if !cleanup.alive.is_empty() {
        return Err(RunError::InstanceBusy {
            instance: instance.name().to_owned(),
            nodes: cleanup.alive.join(", "),
        });
    }
    let run_dir = options
        .out
        .clone()
        .unwrap_or_else(|| default_run_dir(&run_name(pipeline)));
    let queue = pipeline.trials.as_ref().map(|section| {
        options
            .trials
            .clone()
            .unwrap_or_else(|| TrialQueue::new(plan(section)))
    });
    let written = match &pipeline.trials {
        Some(section) => written_results(&run_dir, &plan(section))?,
        None => Vec::new(),
    };
    let paths = RunPaths::create(&run_dir, instance.name()).map_err(io(&run_dir))?;
    // The first node of the instance makes iceoryx2's node counter, world-writable: made
    // owner-only before any child joins, removed with everything else at the end.
    let anchor =
        glance_runtime::ProcessContext::new("glance", Stage::Supervisor, instance.clone())?;
    glance_runtime::restrict_instance_files(&instance)?;
    info!(
        pipeline = %pipeline.section.name,
        instance = instance.name(),
        "run folder {}",
        run_dir.display()
    );
    let started = jiff::Timestamp::now();
    let supervisor = Supervisor::new(pipeline, &paths).map_err(io(&run_dir))?;
    let progress = options.progress.clone().unwrap_or_else(|| {
        let n = pipeline.trials.as_ref().map_or(0, |t| plan(t).len());
        progress_bar(n as u64)
    });
    let mut trials = match queue {
        Some(queue) => Some(TrialRunner::new(
            queue,
            progress.clone(),
            &instance,
            &run_dir,
            &written,
        )?),
        None => None,
    };
    let ending = supervisor.run_with(trials.as_mut());
    if options.progress.is_none() {
        progress.finish_and_clear();
    }
    let (mut trial_summaries, failures) = trials
        .as_mut()
        .map(|t| {
            (
                std::mem::take(&mut t.summaries),
                std::mem::take(&mut t.failures),
            )
        })
        .unwrap_or_default();
    let explored = trials.is_some();
    drop(trials);
    drop(anchor);
    match glance_runtime::remove_instance_files(&instance) {
        Ok(true) => {}
        Ok(false) => warn!(
            instance = instance.name(),
            "a node of the instance is still alive: its files stay (glance clean removes them)"
        ),
        Err(e) => warn!(
            instance = instance.name(),
            "cleaning the instance's files: {e}"
        ),
    }
    let latency = Latency::collect(&paths.metrics_dir).map_err(RunError::Metrics)?;
    latency.write(&run_dir).map_err(io(&run_dir))?;
    if explored {
        if options.report {
            let name = &pipeline.section.name;
            match report::write_run_report(&run_dir, name, &mut trial_summaries, &latency.rows()) {
                Ok(path) => info!("report {}", path.display()),
                // The results are safe in results.jsonl; a report that fails loses nothing.
                Err(e) => warn!("the report is incomplete: {e}"),
            }
        }
        write_summary(&run_dir, &trial_summaries)?;
    }
    let summary = json!({
        "pipeline": pipeline.section.name,
        "config": pipeline.source,
        "instance": instance.name(),
        "started": started.to_string(),
        "finished": jiff::Timestamp::now().to_string(),
        "ending": format!("{ending:?}"),
        "rejected": latency.rejected,
    });
    let summary_path = run_dir.join("run.json");
    std::fs::write(
        &summary_path,
        serde_json::to_string_pretty(&summary).expect("summary serialises"),
    )
    .map_err(io(&summary_path))?;
    Ok(RunOutcome {
        ending,
        run_dir,
        latency,
        trials: trial_summaries,
        failures,
    })
}

/// Prints the latency table and the rejection counts.
pub fn print_latency(latency: &Latency) {
    let rows = latency.rows();
    if rows.is_empty() {
        println!("no latency was recorded");
    } else {
        println!(
            "\nPer-stage latency (microseconds):\n{}",
            table(&rows).aligned()
        );
    }
    for (topic, n) in &latency.rejected {
        println!("rejected payloads on {topic}: {n}");
    }
}
