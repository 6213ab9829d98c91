//! `glance-gpis`: the shape-model process. Builds the GPIS from `camera/cloud`, adds each
//! attempt's final contacts (on `hand/state` done), publishes `gpis/model` after every update,
//! resets on `trial/control`, and rebuilds from its trial log when restarted mid-trial.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use glance_gpis::tracker::Tracker;
use glance_gpis::trial_log::{Entry, TrialLog};
use glance_gpis::{GpisConfig, extract, ply, snapshot};
use glance_runtime::clock::monotonic_ns;
use glance_runtime::{
    EventLoop, Flow, Handlers, ProcessContext, Publisher, RunFolder, RuntimeError, SettingsArgs,
    env,
};
use shared_types::{GpisModel, Header, Stage, StageEvent, topics};
use tracing::{info, warn};

#[derive(Parser)]
#[command(
    about = "Glance shape-model process (GPIS)",
    long_about = "Glance shape-model process. Without a subcommand it joins the pipeline: it \
        builds a Gaussian-process implicit surface from camera/cloud, adds every attempt's \
        contacts (surface points, and their normals as the surface's slope) and empty fingertips (free space) from the contact set hand/state \
        reports the close done with, publishes gpis/model, and keeps a trial log in $GLANCE_RUN_DIR/gpis/ from which \
        it rebuilds its model after a restart."
)]
struct Cli {
    /// Model settings: TOML with the fields of GpisConfig (configs/gpis.toml).
    #[command(flatten)]
    settings: SettingsArgs,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Rebuild a model from a trial log and write its mesh as PLY (variance as colour); with
    /// --truth, also measure it against the true surface (Chamfer, F-score, Hausdorff).
    Export {
        /// A trial log written by the process (runs/.../gpis/trial-N.jsonl).
        #[arg(long)]
        log: PathBuf,
        /// PLY file to write.
        #[arg(long)]
        out: PathBuf,
        /// The model after this attempt (0: the camera's alone); default the whole log.
        #[arg(long)]
        attempt: Option<u32>,
        /// The true surface as OBJ (the run folder's truth/<object>.obj).
        #[arg(long)]
        truth: Option<PathBuf>,
    },
}

fn main() -> Result<()> {
    glance_runtime::logging::init();
    let cli = Cli::parse();
    let config: GpisConfig = cli.settings.load()?;
    if cli.settings.checked_only("gpis") {
        return Ok(());
    }
    match cli.command {
        None => run(config),
        Some(Command::Export {
            log,
            out,
            attempt,
            truth,
        }) => export(config, &log, &out, attempt, truth.as_deref()),
    }
}

fn export(
    config: GpisConfig,
    log: &Path,
    out: &Path,
    attempt: Option<u32>,
    truth: Option<&Path>,
) -> Result<()> {
    let mut entries = TrialLog::read(log)?;
    if let Some(last) = attempt {
        entries.retain(|e| !matches!(e, Entry::Attempt { attempt, .. } if *attempt > last));
    }
    let mut tracker = Tracker::new(config, None);
    tracker
        .replay_entries(&entries, |_, _, _| {})
        .with_context(|| format!("replaying {}", log.display()))?;
    let model = tracker
        .model()
        .with_context(|| format!("{}: the log holds no camera cloud", log.display()))?;
    let mesh = extract(model, config.mesh_grid);
    ply::write_ply(out, &mesh).with_context(|| format!("writing {}", out.display()))?;
    println!(
        "{}: {} support points, mesh of {} vertices and {} triangles (closed: {}), mean variance {:.3e}",
        out.display(),
        model.len(),
        mesh.vertices.len(),
        mesh.triangles.len(),
        mesh.is_closed(),
        mesh.mean_variance()
    );
    if let Some(path) = truth {
        let obj = glance_mesh::load_obj(path).map_err(|e| anyhow::anyhow!("{e}"))?;
        let vertices: Vec<[f64; 3]> = obj.vertices.iter().map(|v| v.map(f64::from)).collect();
        let truth = glance_gpis::trimesh("the true surface", &vertices, &obj.triangles)
            .with_context(|| format!("{}", path.display()))?;
        let d = glance_gpis::surface_distance(&mesh, &truth)?;
        println!(
            "against {}: Chamfer {:.2} mm, F-score at 2 / 5 / 10 mm {:.1} / {:.1} / {:.1} %, Hausdorff {:.1} mm",
            path.display(),
            1e3 * d.chamfer,
            100.0 * d.fscore[0],
            100.0 * d.fscore[1],
            100.0 * d.fscore[2],
            1e3 * d.hausdorff
        );
    }
    Ok(())
}

/// What a published model's time is recorded as: a trial's first model (the camera's cloud,
/// or the log replayed after a restart) is built from scratch; an attempt's touches update it.
const BUILD: &str = "stage/gpis/build";
/// See [`BUILD`].
const UPDATE: &str = "stage/gpis/update";

/// Publishes the current model with the header of the input that changed it, recording the
/// time since that input came under `stage`.
fn publish(
    ctx: &ProcessContext,
    models: &Publisher<GpisModel>,
    tracker: &mut Tracker,
    (header, received_ns): (Header, u64),
    stage: &'static str,
) -> Result<(), RuntimeError> {
    // A stopping process publishes nothing: the input is in the log, a restart publishes it.
    let Some(Ok(com)) = tracker.centre_of_mass(glance_runtime::termination_requested) else {
        return Ok(());
    };
    let Some(model) = tracker.model() else {
        return Ok(());
    };
    if com.is_none() {
        warn!("no part of the scene is inside the model; publishing the centroid as COM");
    }
    let uncertain = tracker.uncertain_surface(shared_types::gpis::UNCERTAIN_CAPACITY);
    models.publish(|out| {
        out.header = header;
        out.header
            .push_stamp(Stage::Gpis, StageEvent::Receive, received_ns);
        snapshot::write_payload(model, com.as_ref(), out);
        snapshot::write_uncertain(&uncertain, out);
        out.header
            .push_stamp(Stage::Gpis, StageEvent::Done, monotonic_ns());
    })?;
    ctx.metrics()
        .record(stage, monotonic_ns().saturating_sub(received_ns));
    info!(
        trial = header.trial,
        attempt = header.attempt,
        points = model.len(),
        "published the model"
    );
    Ok(())
}

/// Leaves the settings in the run folder, so the report rebuilds the very models published.
fn write_settings(config: &GpisConfig, path: &Path) -> Result<()> {
    let text = toml::to_string(config).context("serialising the settings")?;
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    }
    std::fs::write(path, text).with_context(|| format!("writing {}", path.display()))
}

fn run(config: GpisConfig) -> Result<()> {
    let ctx = ProcessContext::from_env("gpis", Stage::Gpis)?;
    let run_dir = RunFolder::from_env();
    match &run_dir {
        Some(folder) => write_settings(&config, &folder.gpis_settings())?,
        None => warn!(
            "{} is not set: no trial log, so a restart cannot rebuild the model",
            env::RUN_DIR
        ),
    }
    let log_dir = run_dir.as_ref().map(RunFolder::gpis);
    let control = ctx.subscriber(&topics::TRIAL_CONTROL)?;
    let clouds = ctx.subscriber(&topics::CAMERA_CLOUD)?;
    let states = ctx.subscriber(&topics::HAND_STATE)?;
    let models = ctx.publisher(&topics::GPIS_MODEL)?;
    let faults = ctx.publisher(&topics::TRIAL_FAULT)?;
    ctx.notify_ready()?;

    let mut resumed = Tracker::new(config, log_dir);
    if resumed.resume()? {
        let header = Header {
            trial: resumed.trial().unwrap_or_default(),
            attempt: resumed.applied().last().copied().unwrap_or_default(),
            ..Header::default()
        };
        publish(&ctx, &models, &mut resumed, (header, monotonic_ns()), BUILD)?;
    }
    // Bad input is logged and skipped; only IPC failures stop the process. A trial whose
    // cloud builds no model cannot go on: the supervisor is told why.
    let refused = |result: &Result<bool, glance_gpis::TrackError>, trial: u32| match result {
        Err(e) => faults.report(
            trial,
            &format!("the shape model cannot build the trial's model: {e}"),
        ),
        Ok(_) => Ok(()),
    };
    let changed = |tracker: &mut Tracker,
                   result: Result<bool, glance_gpis::TrackError>,
                   (header, received_ns): (Header, u64),
                   stage: &'static str| {
        match result {
            Ok(true) => publish(&ctx, &models, tracker, (header, received_ns), stage)?,
            Ok(false) => {}
            Err(e) => warn!(
                trial = header.trial,
                attempt = header.attempt,
                "input not applied: {e}"
            ),
        }
        Ok(Flow::Continue)
    };
    let handlers = Handlers::new()
        .on(&control, |tracker: &mut Tracker, m| {
            let result = tracker.on_control(m.payload);
            refused(&result, m.payload.header.trial)?;
            changed(tracker, result, (m.payload.header, m.received_ns), BUILD)
        })
        .on(&clouds, |tracker, m| {
            let camera = glance_gpis::CameraView::from_pose(&m.payload.camera_pose);
            let result = tracker.on_cloud(m.payload.header.trial, m.payload.points(), Some(camera));
            refused(&result, m.payload.header.trial)?;
            changed(tracker, result, (m.payload.header, m.received_ns), BUILD)
        })
        .on(&states, |tracker, m| {
            // The same reply wakes the planner, which only files it: when both woke on one
            // vCPU, the planner goes first instead of waiting out this update's slice.
            std::thread::yield_now();
            let result = tracker.on_hand_state(m.payload);
            changed(tracker, result, (m.payload.header, m.received_ns), UPDATE)
        })
        // A restarted planner gets the latest model from the history.
        .on_tick(|_| {
            models.offer_history()?;
            ctx.dump_metrics().map(|_| Flow::Continue)
        });
    let mut tracker = resumed;
    EventLoop::new()
        .tick(Duration::from_secs(1))
        .serve(&mut tracker, handlers)?;
    Ok(())
}
