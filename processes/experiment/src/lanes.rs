//! `glance experiment`: the paper's protocol (docs/design.md, section 5). The trials of the plan go
//! into one queue that several pipelines (lanes, each under its own instance and run folder)
//! take from side by side; finished trials are found again in the lanes' `results.jsonl`, so
//! an interrupted experiment resumes where it stopped. At the end Table I, the
//! attempts-to-N-grasps study and a `report.md` are written into the experiment folder.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use tracing::{info, warn};

use glance_report::ReportError;
use glance_report::calibration;
use glance_runtime::RunFolder;
use glance_supervisor::run::choose_instance;
use glance_supervisor::supervise::Ending;
use glance_trials::{ResultLine, TrialQueue, TrialSpec, TrialSummary, progress_bar, results};
use shared_types::ResultKind;

use crate::config::Config;
use crate::plan::{ExperimentPlan, PlanError};
use crate::run::{RunError, RunOptions, run};
use crate::{progress, table, ten_grasps};

/// Why an experiment stopped or could not report.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// The plan cannot be made or resumed.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// A lane could not run.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The tables or figures cannot be written.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// A lane's results cannot be read.
    #[error(transparent)]
    Results(#[from] glance_runtime::json_lines::JsonLinesError),
    /// A file of the experiment folder cannot be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ExperimentError + '_ {
    move |source| ExperimentError::Io {
        path: path.to_owned(),
        source,
    }
}

/// A finished trial: its summary line and the lane folder that holds its logs.
#[derive(Debug, Clone)]
pub struct Finished {
    /// Its summary line.
    pub summary: ResultLine,
    /// The lane folder that holds its logs.
    pub run_dir: PathBuf,
}

/// The lane folders of an experiment, oldest first.
fn lane_dirs(dir: &Path) -> Result<Vec<PathBuf>, ExperimentError> {
    let lanes = dir.join("lanes");
    let mut out = Vec::new();
    match std::fs::read_dir(&lanes) {
        Ok(entries) => {
            for e in entries {
                let e = e.map_err(io(&lanes))?;
                if e.path().is_dir() {
                    out.push(e.path());
                }
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(io(&lanes)(e)),
    }
    out.sort();
    Ok(out)
}

/// What the lanes have recorded so far.
pub(crate) struct Recorded {
    /// The trials of the plan that some lane finished, by number.
    done: BTreeMap<u32, Finished>,
    /// Every result line of each lane folder.
    lines: BTreeMap<PathBuf, Vec<ResultLine>>,
}

/// The trials of `plan` that some lane of the experiment folders `dirs` finished (their
/// summary line matches the plan's object, method, seed and N_STOP; the first folder's
/// wins), with every result line of their lane.
pub(crate) fn finished(dirs: &[&Path], plan: &ExperimentPlan) -> Result<Recorded, ExperimentError> {
    let specs: BTreeMap<u32, &TrialSpec> = plan.all().map(|t| (t.trial, t)).collect();
    let mut done = BTreeMap::new();
    let mut lines_of = BTreeMap::new();
    let mut runs = Vec::new();
    for dir in dirs {
        runs.extend(lane_dirs(dir)?);
    }
    for run_dir in runs {
        let lines = results::read(&RunFolder::new(&run_dir))?;
        for l in lines.iter().filter(|l| l.is_summary()) {
            let matches = specs.get(&l.trial).is_some_and(|s| {
                s.object == l.object
                    && s.method == l.method
                    && s.seed == l.seed
                    && s.attempts == l.n_stop
            });
            if matches && !done.contains_key(&l.trial) {
                done.insert(
                    l.trial,
                    Finished {
                        summary: l.clone(),
                        run_dir: run_dir.clone(),
                    },
                );
            }
        }
        lines_of.insert(run_dir, lines);
    }
    Ok(Recorded {
        done,
        lines: lines_of,
    })
}

/// Runs the trials not finished yet on `plan.lanes` pipelines; returns how they ended.
fn run_lanes(
    config: &Config,
    plan: &ExperimentPlan,
    dir: &Path,
    todo: Vec<TrialSpec>,
    instance: Option<&str>,
) -> Result<Vec<Ending>, ExperimentError> {
    let base = choose_instance(&config.pipeline, instance).map_err(RunError::from)?;
    // Each session of a resumed experiment writes new lane folders: s<n>-lane<k>.
    let session = lane_dirs(dir)?
        .iter()
        .filter_map(|d| {
            let name = d.file_name()?.to_str()?;
            name.strip_prefix('s')?
                .split('-')
                .next()?
                .parse::<u32>()
                .ok()
        })
        .max()
        .unwrap_or(0)
        + 1;
    let progress = progress_bar(todo.len() as u64);
    let queue = TrialQueue::new(todo);
    let lanes = plan.lanes.min(queue.len() as u32).max(1);
    info!(
        trials = queue.len(),
        lanes,
        "running the experiment in {}",
        dir.display()
    );
    let endings = std::thread::scope(|scope| {
        let handles: Vec<_> = (1..=lanes)
            .map(|k| {
                let options = RunOptions {
                    out: Some(dir.join("lanes").join(format!("s{session}-lane{k}"))),
                    instance: Some(format!("{}-l{k}", base.name())),
                    report: false,
                    trials: Some(queue.clone()),
                    progress: Some(progress.clone()),
                };
                scope.spawn(move || run(config, &options))
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a lane never panics"))
            .collect::<Vec<_>>()
    });
    progress.finish_and_clear();
    endings
        .into_iter()
        .map(|r| r.map(|o| o.ending).map_err(ExperimentError::from))
        .collect()
}

/// What an experiment leaves behind.
#[derive(Debug)]
pub struct ExperimentOutcome {
    /// The experiment folder.
    pub dir: PathBuf,
    /// Trials of the plan, and how many have finished.
    pub planned: usize,
    /// Trials of the plan that have finished (now or before).
    pub finished: usize,
    /// Set when a lane was interrupted or failed.
    pub stopped: Option<Ending>,
    /// Table I as Markdown.
    pub table: String,
    /// The attempts-to-N-grasps table as Markdown, when the plan has the study.
    pub ten_grasps: Option<String>,
    /// Trials that failed and have not finished since: "trial N (object, method): reason".
    pub failed: Vec<String>,
    /// Trials of the plan (or of its shard) that have not finished: "trial N (object, method)".
    pub missing: Vec<String>,
}

/// Runs (or resumes) the experiment of `config` in `dir` and writes its tables.
pub fn run_experiment(
    config: &Config,
    plan: &ExperimentPlan,
    dir: &Path,
    instance: Option<&str>,
) -> Result<ExperimentOutcome, ExperimentError> {
    plan.record(dir)?;
    let done = finished(&[dir], plan)?.done;
    let todo: Vec<TrialSpec> = plan
        .mine()
        .filter(|t| !done.contains_key(&t.trial))
        .cloned()
        .collect();
    if !done.is_empty() {
        info!(
            "{} of {} trials finished before: running the other {}",
            done.len(),
            done.len() + todo.len(),
            todo.len()
        );
    }
    let stopped = if todo.is_empty() {
        None
    } else {
        run_lanes(config, plan, dir, todo, instance)?
            .into_iter()
            .find(|e| *e != Ending::Completed)
    };
    let files = format!(
        "- [experiment.json](experiment.json): the plan (trials, seeds, lanes{})\n\
         - `lanes/`: one run folder per pipeline and session, each with its results, logs and latency\n",
        match plan.shard {
            Some(s) =>
                format!("; this folder runs shard {s}, `glance experiment merge` joins the shards"),
            None => String::new(),
        }
    );
    write_tables(plan, dir, &finished(&[dir], plan)?, stopped, &files)
}

/// The experiment's calibration over every lane's hold tests (`calibration.csv` and
/// `plots/calibration.*` in `dir`) and its report section; none without hold tests.
fn calibration_section(
    dir: &Path,
    holds: &[ResultLine],
) -> Result<Option<String>, ExperimentError> {
    if holds.is_empty() {
        return Ok(None);
    }
    let calibrations = calibration::calibrations(holds);
    calibration::write(dir, &calibrations)?;
    let refs: Vec<&ResultLine> = holds.iter().collect();
    Ok(Some(calibration::section(&refs, &calibrations)))
}

/// Writes Table I, the study and `report.md` into `dir` from the recorded trials of `plan`
/// (of its shard, if it has one); `files` is the report's list of where the runs are.
pub(crate) fn write_tables(
    plan: &ExperimentPlan,
    dir: &Path,
    recorded: &Recorded,
    stopped: Option<Ending>,
    files: &str,
) -> Result<ExperimentOutcome, ExperimentError> {
    let (done, lines) = (&recorded.done, &recorded.lines);
    let mut summaries = Vec::new();
    for spec in &plan.table {
        let Some(f) = done.get(&spec.trial) else {
            continue;
        };
        let mut summary = TrialSummary::from(&f.summary);
        if let Some(lines) = lines.get(&f.run_dir) {
            summary.add_holds(lines);
        }
        match glance_report::evolution(&RunFolder::new(&f.run_dir), &summary) {
            Ok(shape) => summary.shape = shape,
            Err(e) => warn!(trial = spec.trial, "no GPIS evolution: {e}"),
        }
        summaries.push(summary);
    }
    let rows = table::rows(&plan.objects, &summaries);
    let table_md = table::markdown(&rows);
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(io(&path))
    };
    write("table1.md", &table_md)?;
    write("table1.csv", &table::csv(&rows))?;
    let figures = progress::curves(&plan.objects, &plan.methods, &plan.table, |spec| {
        let f = done.get(&spec.trial)?;
        lines.get(&f.run_dir).map(Vec::as_slice)
    });
    for (stem, figure) in ["best-pfc", "stable-grasps"].iter().zip(&figures) {
        glance_report::plots::write_png_and_svg(&dir.join(stem), figure)?;
    }
    write(
        "trials.json",
        &serde_json::to_string_pretty(&summaries).expect("summaries serialise"),
    )?;
    let ten = match &plan.ten_grasps {
        Some(study) => {
            let runs: Vec<ten_grasps::Run> = study
                .trials
                .iter()
                .filter_map(|spec| {
                    let f = done.get(&spec.trial)?;
                    Some(ten_grasps::run_of(&lines[&f.run_dir], spec, &study.study))
                })
                .collect();
            let mut md = String::new();
            for object in &study.study.objects {
                let methods = study.study.methods.as_ref().unwrap_or(&plan.methods);
                let rows = ten_grasps::rows(object, methods, &runs, study.study.cap);
                md.push_str(&ten_grasps::markdown(&study.study, object, &rows));
                let stem = format!("ten-grasps-{object}");
                md.push_str(&format!(
                    "\n![grasps found against the attempt on the {object}]({stem}.png) \
                     ([SVG]({stem}.svg))\n\n"
                ));
                let figure = ten_grasps::curves(&study.study, object, &runs);
                glance_report::plots::write_png_and_svg(&dir.join(&stem), &figure)?;
            }
            write("ten-grasps.md", &md)?;
            write("ten-grasps.csv", &ten_grasps::csv(&runs))?;
            Some(md)
        }
        None => None,
    };
    let holds: Vec<ResultLine> = plan
        .mine()
        .filter_map(|t| Some((t.trial, &lines[&done.get(&t.trial)?.run_dir])))
        .flat_map(|(trial, of)| {
            of.iter()
                .filter(move |l| l.trial == trial && l.kind == ResultKind::Hold)
                .cloned()
        })
        .collect();
    let calibration = calibration_section(dir, &holds)?;
    let missing: Vec<String> = plan
        .mine()
        .filter(|t| !done.contains_key(&t.trial))
        .map(|t| format!("trial {} ({}, {})", t.trial, t.object, t.method))
        .collect();
    let planned = plan.mine().count();
    let mut report = format!(
        "# Glance experiment `{}`\n\n{} of {} trials{} finished{}.\n\n\
         ## Table I\n\n{table_md}\n\
         GPIS evolution: improvement of the Hausdorff distance to the true surface and drop of \
         the mean surface variance from the first to the last attempt, percent; the F-score at \
         5 mm after the first and the last attempt, percent, and the Chamfer distance after the \
         last, millimetres (20 000 seeded area-weighted samples of each surface; means over \
         trials). Lifting and shaking: passed over tested stable grasps (at most 3 per trial). \
         CSV: [table1.csv](table1.csv); every trial: [trials.json](trials.json).\n\n\
         ![best PFC so far against the attempt](best-pfc.png)\n\n\
         ![stable grasps so far against the attempt](stable-grasps.png)\n",
        plan.name,
        planned - missing.len(),
        planned,
        plan.shard
            .map_or(String::new(), |s| format!(" of shard {s}")),
        match &stopped {
            Some(e) => format!(" (stopped: {e:?}; run the same command again to resume)"),
            None => String::new(),
        }
    );
    if let Some(md) = &ten {
        report.push_str(&format!(
            "\n## Attempts to grasps\n\n{md}Per run: [ten-grasps.csv](ten-grasps.csv).\n"
        ));
    }
    if let Some(md) = &calibration {
        report.push_str(md);
    }
    if !missing.is_empty() {
        report.push_str(&format!(
            "\n## Missing\n\n{} trials have not finished: {}.\n",
            missing.len(),
            missing.join(", ")
        ));
    }
    report.push_str(&format!("\n## Files\n\n{files}"));
    write("report.md", &report)?;
    let failed = lines
        .values()
        .flatten()
        .filter(|l| l.is_failure() && !done.contains_key(&l.trial))
        .map(|l| {
            let reason = l.reason.as_deref().unwrap_or("no reason given");
            format!("trial {} ({}, {}): {reason}", l.trial, l.object, l.method)
        })
        .collect();
    Ok(ExperimentOutcome {
        dir: dir.to_owned(),
        finished: planned - missing.len(),
        planned,
        stopped,
        table: table_md,
        ten_grasps: ten,
        failed,
        missing,
    })
}
