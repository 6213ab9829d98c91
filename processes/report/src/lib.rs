//! The report of an exploring run, written into its folder at the end: per trial a plot of
//! PFC and y against the attempt, the GPIS mesh (PLY, variance as colour) and its picture at
//! the first, middle and last attempt, the GPIS evolution in the summary, and `report.md`
//! that links them all.

#![warn(missing_docs)]

pub mod calibration;
pub mod evolution;
pub mod grasp_curves;
pub mod markdown;
pub mod picture;
pub mod plots;
pub mod progress_curves;
pub mod reflex;
pub mod refusals;
pub mod reliability;
pub mod summary;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glance_gpis::ply::write_ply;

use evolution::{Pick, Snapshot, Truth, evolution_of};
use glance_runtime::RunFolder;
use glance_supervisor::latency::StageRow;
use glance_trials::summary::{Accuracy, Evolution};
use glance_trials::{ResultLine, TrialSummary, results};

/// Why a part of the report could not be made, naming the file.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file of the report cannot be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// `results.jsonl` cannot be read.
    #[error(transparent)]
    Results(#[from] glance_runtime::json_lines::JsonLinesError),
    /// A model's mesh and the true surface cannot be compared.
    #[error(transparent)]
    Mesh(#[from] glance_gpis::metrics::MeshError),
    /// The shape model's settings of the run cannot be read.
    #[error(transparent)]
    Settings(#[from] glance_runtime::RuntimeError),
    /// The true surface the driver left does not load.
    #[error("{path}: the true mesh: {detail}")]
    Truth {
        /// The OBJ file.
        path: PathBuf,
        /// Why.
        detail: String,
    },
    /// A trial log does not replay.
    #[error("{path}: rebuilding the model: {detail}")]
    Model {
        /// The trial log.
        path: PathBuf,
        /// Why.
        detail: String,
    },
    /// A plot or picture cannot be drawn.
    #[error("{path}: drawing: {detail}")]
    Plot {
        /// The image file.
        path: PathBuf,
        /// plotters' message.
        detail: String,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> ReportError + '_ {
    move |source| ReportError::Io {
        path: path.to_owned(),
        source,
    }
}

/// One snapshot's files, relative to the run folder.
#[derive(Debug, Clone)]
pub struct SnapshotFiles {
    /// The attempt of the snapshot.
    pub attempt: u32,
    /// Its mesh (PLY).
    pub mesh: PathBuf,
    /// Its picture (PNG).
    pub picture: PathBuf,
    /// Against the true surface, when known.
    pub accuracy: Option<Accuracy>,
    /// Mean variance over the mesh.
    pub mean_variance: f64,
}

/// One trial's files, relative to the run folder.
#[derive(Debug, Clone)]
pub struct TrialFiles {
    /// The trial.
    pub trial: u32,
    /// The plot, without extension (`.png` and `.svg` exist).
    pub plot: PathBuf,
    /// Its snapshots, first to last.
    pub snapshots: Vec<SnapshotFiles>,
    /// Set when the driver left no true surface to compare with.
    pub no_truth: bool,
}

/// The variance range over all snapshots, so their pictures share one colour scale.
fn variance_range(snapshots: &[Snapshot]) -> (f64, f64) {
    snapshots
        .iter()
        .flat_map(|s| s.mesh.variance.iter().copied())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

/// The trial's shape evolution from its first to its last attempt (no files written): what
/// an experiment needs of every trial.
pub fn evolution(
    folder: &RunFolder,
    summary: &TrialSummary,
) -> Result<Option<Evolution>, ReportError> {
    let config = evolution::gpis_settings(folder)?;
    let truth = Truth::load(folder, &summary.object)?;
    let snapshots = evolution::snapshots(
        folder,
        summary.trial,
        summary.attempts,
        config,
        truth.as_ref(),
        Pick::Ends,
    )?;
    Ok(evolution_of(&snapshots))
}

fn trial_files(
    folder: &RunFolder,
    summary: &mut TrialSummary,
    lines: &[ResultLine],
    config: glance_gpis::GpisConfig,
    truths: &mut BTreeMap<String, Option<Truth>>,
) -> Result<TrialFiles, ReportError> {
    let trial = summary.trial;
    let name = format!("trial-{trial}");
    let title = format!("trial {trial}: {} with {}", summary.object, summary.method);
    let plot = RunFolder::plots().join(&name);
    let points = plots::points(lines, trial);
    let figure = plots::TrialPlot {
        title: &title,
        points: &points,
    };
    plots::write_png_and_svg(&folder.dir().join(&plot), &figure)?;

    if !truths.contains_key(&summary.object) {
        let truth = Truth::load(folder, &summary.object)?;
        truths.insert(summary.object.clone(), truth);
    }
    let truth = truths[&summary.object].as_ref();
    let snapshots = evolution::snapshots(
        folder,
        trial,
        summary.attempts,
        config,
        truth,
        Pick::FirstMiddleLast,
    )?;
    let range = variance_range(&snapshots);
    let mut files = Vec::new();
    for s in &snapshots {
        let stem = format!("{name}-attempt-{}", s.attempt);
        let mesh = RunFolder::meshes().join(format!("{stem}.ply"));
        let full = folder.dir().join(&mesh);
        write_ply(&full, &s.mesh).map_err(io(&full))?;
        let picture = RunFolder::pictures().join(format!("{stem}.png"));
        let heading = match s.distance {
            Some(d) => format!(
                "{title}, model after attempt {} (Chamfer {:.1} mm, F-score at 5 mm {:.0} %)",
                s.attempt,
                1000.0 * d.chamfer,
                100.0 * d.fscore_5mm()
            ),
            None => format!("{title}, model after attempt {}", s.attempt),
        };
        picture::write(&folder.dir().join(&picture), &heading, s, truth, range)?;
        files.push(SnapshotFiles {
            attempt: s.attempt,
            mesh,
            picture,
            accuracy: s.distance.map(|d| evolution::accuracy(&d)),
            mean_variance: s.mesh.mean_variance(),
        });
    }
    summary.shape = evolution_of(&snapshots);
    Ok(TrialFiles {
        trial,
        plot,
        snapshots: files,
        no_truth: truth.is_none(),
    })
}

/// Writes every trial's plot, meshes and pictures, fills each summary's GPIS evolution, and
/// writes `report.md`; returns its path.
pub fn write_run_report(
    folder: &RunFolder,
    pipeline: &str,
    summaries: &mut [TrialSummary],
    latency: &[StageRow],
) -> Result<PathBuf, ReportError> {
    let lines = results::read(folder)?;
    for sub in [
        RunFolder::plots(),
        RunFolder::meshes(),
        RunFolder::pictures(),
    ] {
        let dir = folder.dir().join(sub);
        std::fs::create_dir_all(&dir).map_err(io(&dir))?;
    }
    let config = evolution::gpis_settings(folder)?;
    let mut truths = BTreeMap::new();
    let mut files = Vec::with_capacity(summaries.len());
    for summary in summaries.iter_mut() {
        files.push(trial_files(folder, summary, &lines, config, &mut truths)?);
        summary.add_holds(&lines);
    }
    let holds: Vec<_> = lines
        .iter()
        .filter(|l| l.kind == shared_types::ResultKind::Hold)
        .collect();
    let calibrations = calibration::calibrations(&lines);
    if !holds.is_empty() {
        calibration::write(folder.dir(), &calibrations)?;
    }
    let path = folder.report();
    let driver = markdown::DriverLogs {
        reflex: reflex::read(folder)?,
        refusals: refusals::read(folder, summaries)?,
    };
    let text = markdown::render(
        pipeline,
        summaries,
        &files,
        &holds,
        &calibrations,
        &driver,
        latency,
    );
    std::fs::write(&path, text).map_err(io(&path))?;
    Ok(path)
}
