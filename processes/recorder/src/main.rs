//! `glance-recorder`: subscribes every topic of the pipeline and writes it to the run folder's
//! `recording.mcap` (the payloads byte for byte, and Foxglove views of them) until the run
//! shuts down.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::Parser;
use glance_kinematics::HandModel;
use glance_recorder::{RecordError, RecordWriter, RecorderSettings};
use glance_runtime::{EventLoop, Flow, Handlers, ProcessContext, RunFolder, Subscriber};
use shared_types::{Phase, Stage, Topic, topics};
use tracing::{info, warn};

use glance_recorder::visual::Visualize;

#[derive(Parser)]
#[command(
    about = "Glance recorder: every topic of a run into one MCAP file",
    long_about = "Glance recorder: subscribes every topic of the pipeline (with the deepest \
        buffer each allows) and writes the run folder's recording.mcap: each payload byte for \
        byte on a channel named like its topic (what glance-replay plays back), and what \
        Foxglove draws of it (camera cloud and GPIS support points as foxglove.PointCloud, the \
        shape model's surface, its least-known points and the contacts as foxglove.SceneUpdate, \
        the hand's links as foxglove.FrameTransforms, the taxel pads as foxglove.RawImage, \
        results, faults and every payload's stage stamps as JSON). The supervisor starts it \
        when a config has a [record] table or `glance run --record` is given."
)]
struct Cli {
    #[command(flatten)]
    settings: RecorderSettings,
    /// The pipeline config the run was started from: its text goes into the recording's
    /// metadata.
    #[arg(long, value_name = "FILE")]
    pipeline_config: Option<PathBuf>,
}

/// One received payload's recording, done on the writer's thread.
type Job = Box<dyn FnOnce(&mut RecordWriter) -> Result<(), RecordError> + Send>;

/// The receiving side: each payload is copied and handed to the writer's thread, so the
/// subscribers are drained at once however long a view takes to draw (a shape-model surface
/// takes milliseconds, in which a close sends hundreds of frames).
struct State {
    jobs: std::sync::mpsc::Sender<Job>,
}

impl State {
    fn record<T: Visualize + Copy>(
        &mut self,
        topic: &'static Topic<T>,
        payload: &T,
        at: u64,
    ) -> Flow {
        let payload = *payload;
        let job: Job = Box::new(move |w: &mut RecordWriter| w.record(topic, &payload, at));
        // The writer's thread ends only on an error, which it reports when joined.
        if self.jobs.send(job).is_ok() {
            Flow::Continue
        } else {
            Flow::Stop
        }
    }
}

/// Attaches every true surface the driver wrote into `dir` (`<object>.obj`).
fn attach_truths(writer: &mut RecordWriter, dir: &std::path::Path) -> Result<(), RecordError> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Ok(());
    };
    let mut meshes: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "obj"))
        .collect();
    meshes.sort();
    for path in meshes {
        let obj = std::fs::read(&path).map_err(|source| RecordError::Io {
            path: path.clone(),
            source,
        })?;
        let object = path
            .file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        writer.attach_truth(&object, &obj)?;
    }
    Ok(())
}

fn main() -> Result<()> {
    glance_runtime::logging::init();
    let cli = Cli::parse();
    cli.settings
        .check()
        .map_err(|problem| anyhow::anyhow!("--mesh-grid: {problem}"))?;
    let folder = RunFolder::from_env().context(
        "glance-recorder records into the run folder the supervisor gives it (GLANCE_RUN_DIR)",
    )?;
    let hand = HandModel::load(glance_runtime::env::hand_urdf().as_deref())?;
    let mut about = BTreeMap::new();
    if let Some(path) = &cli.pipeline_config {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("reading the pipeline config {}", path.display()))?;
        about.insert("pipeline_config".to_owned(), path.display().to_string());
        about.insert("pipeline_config_text".to_owned(), text);
    }

    let ctx = ProcessContext::from_env("recorder", Stage::Recorder)?;
    about.insert("instance".to_owned(), ctx.instance().name().to_owned());
    let control = ctx.deep_subscriber(&topics::TRIAL_CONTROL)?;
    let clouds = ctx.deep_subscriber(&topics::CAMERA_CLOUD)?;
    let commands = ctx.deep_subscriber(&topics::HAND_COMMAND)?;
    let states = ctx.deep_subscriber(&topics::HAND_STATE)?;
    let frames = ctx.deep_subscriber(&topics::TACTILE_FRAME)?;
    let contacts = ctx.deep_subscriber(&topics::TACTILE_CONTACTS)?;
    let models = ctx.deep_subscriber(&topics::GPIS_MODEL)?;
    let results = ctx.deep_subscriber(&topics::TRIAL_RESULT)?;
    let faults = ctx.deep_subscriber(&topics::TRIAL_FAULT)?;

    // A restarted recorder goes on in the next free file rather than overwrite the first.
    let path = (0..)
        .map(|k| folder.recording(k))
        .find(|p| !p.exists())
        .expect("some file name is free");
    let writer = RecordWriter::create(
        &path,
        &cli.settings,
        hand,
        Some(folder.gpis_settings()),
        about,
    )?;
    info!(file = %path.display(), "recording");
    ctx.notify_ready()?;

    let truths = folder.truths();
    let (jobs, queue) = std::sync::mpsc::channel::<Job>();
    let writing = std::thread::Builder::new()
        .name("writer".into())
        .spawn(move || -> Result<_, RecordError> {
            let mut writer = writer;
            for job in queue {
                job(&mut writer)?;
            }
            attach_truths(&mut writer, &truths)?;
            writer.finish()
        })
        .context("starting the writer thread")?;
    let mut state = State { jobs };
    fn on<'a, T: Visualize>(
        handlers: Handlers<'a, State>,
        subscriber: &'a Subscriber<T>,
        topic: &'static Topic<T>,
    ) -> Handlers<'a, State> {
        handlers.on(subscriber, move |s: &mut State, m| {
            Ok(s.record(topic, m.payload, m.received_ns))
        })
    }
    let handlers = Handlers::new()
        .on(&control, |s: &mut State, m| {
            let flow = s.record(&topics::TRIAL_CONTROL, m.payload, m.received_ns);
            Ok(if Phase::try_from(m.payload.phase) == Ok(Phase::Shutdown) {
                Flow::Stop
            } else {
                flow
            })
        })
        .on(&frames, |s: &mut State, m| {
            let frame = *m.payload;
            let noted: Job = Box::new(move |w: &mut RecordWriter| {
                w.note_frame(&frame);
                Ok(())
            });
            if s.jobs.send(noted).is_err() {
                return Ok(Flow::Stop);
            }
            Ok(s.record(&topics::TACTILE_FRAME, m.payload, m.received_ns))
        });
    let handlers = on(handlers, &clouds, &topics::CAMERA_CLOUD);
    let handlers = on(handlers, &commands, &topics::HAND_COMMAND);
    let handlers = on(handlers, &states, &topics::HAND_STATE);
    let handlers = on(handlers, &contacts, &topics::TACTILE_CONTACTS);
    let handlers = on(handlers, &models, &topics::GPIS_MODEL);
    let handlers = on(handlers, &results, &topics::TRIAL_RESULT);
    let handlers = on(handlers, &faults, &topics::TRIAL_FAULT)
        .on_tick(|_| ctx.dump_metrics().map(|_| Flow::Continue));
    EventLoop::new()
        .tick(Duration::from_secs(1))
        .serve(&mut state, handlers)?;

    drop(state);
    let totals = writing
        .join()
        .map_err(|_| anyhow::anyhow!("the writer thread panicked"))?
        .context("the recording stopped")?;
    if totals.frames_missing > 0 {
        warn!(
            frames_missing = totals.frames_missing,
            "the recorder fell behind: tactile frames are missing from the recording"
        );
    }
    info!(file = %path.display(), messages = ?totals.messages, "recording finished");
    Ok(())
}
