//! `glance-replay`: a driver that plays a recording back. Per trial it checks the start
//! against the recorded one and publishes the recorded camera cloud; per command it checks the
//! command against the recorded one, plays the close's recorded tactile frames to the live
//! tactile process in lock-step, and answers with the recorded reply carrying the contacts the
//! live tactile process found for the frame the close ended on.

use std::collections::HashMap;
use std::path::PathBuf;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::Parser;
use glance_recorder::Recording;
use glance_replay::script::{frame_number, fresh};
use glance_replay::{CommandId, Script};
use glance_runtime::frame_link::{Clock, FrameLink, FrameWait};
use glance_runtime::{DriverPorts, EventLoop, Flow, Handlers, ProcessContext, RunFolder};
use shared_types::{HandState, Phase, Stage};
use tracing::{info, warn};

#[derive(Parser)]
#[command(
    about = "Glance replay driver: plays a recording back in the driver's place",
    long_about = "Glance replay driver: plays a recording of glance-recorder back in the \
        driver's role, for a live tactile process, shape model and planner. On each trial \
        start it checks the trial against the recorded one and publishes the recorded camera \
        cloud; on each hand/command it checks the command against the recorded one, sends the \
        close's recorded tactile frames in lock-step with the tactile process, and answers with \
        the recorded reply, its contacts those the live tactile process found. A command the \
        recording does not have, or has otherwise, fails its trial with a message naming the \
        attempt (the planner has left the recording). The same pipeline on the same recording \
        reproduces the recorded results.jsonl byte for byte."
)]
struct Cli {
    /// The recording (recording.mcap of a run with --record or a [record] table).
    #[arg(long, value_name = "FILE")]
    recording: PathBuf,
    /// Wait for a frame's contacts before sending it again, milliseconds.
    #[arg(long, default_value_t = 200)]
    deadline_ms: u64,
    /// Polling before blocking on a frame's contacts, microseconds.
    #[arg(long, default_value_t = 1000)]
    poll_us: u64,
    /// Load and index the recording, say what it holds, and exit.
    #[arg(long)]
    check_config: bool,
}

/// The replay's state: the script, the trials started and the replies sent.
struct Replay {
    script: Script,
    started: std::collections::HashSet<u32>,
    sent: HashMap<CommandId, HandState>,
}

/// Writes the recorded true surface of `object` where the report looks for it, as the
/// recorded driver did.
fn write_truth(script: &Script, object: &str) {
    let (Some(obj), Some(folder)) = (script.truth_mesh(object), RunFolder::from_env()) else {
        return;
    };
    let path = folder.truth_mesh(object);
    let written = path
        .parent()
        .map_or(Ok(()), std::fs::create_dir_all)
        .and_then(|()| std::fs::write(&path, obj));
    if let Err(e) = written {
        warn!("cannot write the true mesh {}: {e}", path.display());
    }
}

fn main() -> Result<()> {
    glance_runtime::logging::init();
    let cli = Cli::parse();
    let recording = Recording::open(&cli.recording)?;
    if !recording.finished() {
        warn!(
            file = %cli.recording.display(),
            "the recording was not finished (its recorder stopped early): its last commands may be missing"
        );
    }
    let script = Script::from_recording(&recording)
        .with_context(|| format!("indexing {}", cli.recording.display()))?;
    if cli.check_config {
        println!("replay: {}: {}", cli.recording.display(), script.summary());
        return Ok(());
    }
    drop(recording);
    // The recorded frames are played in lock-step whatever clock recorded them: the reply
    // names the frame whose contacts the close ended on, and that frame's are taken.
    let wait = FrameWait {
        clock: Clock::LockStep,
        deadline: Duration::from_millis(cli.deadline_ms),
        poll: Duration::from_micros(cli.poll_us),
    };

    let ctx = ProcessContext::from_env("replay", Stage::Driver)?;
    let ports = DriverPorts::open(&ctx)?;
    ctx.notify_ready()?;

    let mut replay = Replay {
        script,
        started: Default::default(),
        sent: HashMap::new(),
    };
    let handlers = Handlers::new()
        .on(&ports.control, |r: &mut Replay, m| {
            let c = m.payload;
            match Phase::try_from(c.phase) {
                Ok(Phase::Start) => {
                    match r.script.start(c) {
                        Ok(cloud) => {
                            ports.clouds.publish(|out| {
                                *out = *cloud;
                                out.header = fresh(&cloud.header);
                            })?;
                            r.started.insert(c.header.trial);
                            write_truth(&r.script, c.object_name());
                            info!(trial = c.header.trial, object = c.object_name(), "trial started");
                        }
                        Err(e) => ports.faults.report(c.header.trial, &format!("replay: {e}"))?,
                    }
                    Ok(Flow::Continue)
                }
                Ok(Phase::Shutdown) => Ok(Flow::Stop),
                _ => Ok(Flow::Continue),
            }
        })
        .on(&ports.commands, |r, m| {
            let cmd = m.payload;
            let id = (cmd.header.trial, cmd.header.attempt, cmd.step);
            if !r.started.contains(&id.0) {
                return Ok(Flow::Continue);
            }
            if let Some(reply) = r.sent.get(&id) {
                info!(trial = id.0, attempt = id.1, step = id.2, "repeated command: sending the recorded reply");
                ports.states.publish(|out| *out = *reply)?;
                return Ok(Flow::Continue);
            }
            let (recorded_frames, recorded) = match r.script.answer(cmd) {
                Ok(answer) => answer,
                Err(e) => {
                    ports.faults.report(id.0, &format!("replay: {e}"))?;
                    return Ok(Flow::Continue);
                }
            };
            let mut link = FrameLink::new(&ctx, &ports.frames, &ports.contacts, wait, (id.0, id.1));
            let mut ended_on = None;
            let wanted = (recorded.contacts_seq & u64::from(u32::MAX)) as u32;
            for frame in recorded_frames {
                let Some(answer) = link.exchange(frame) else {
                    link.finish()?;
                    return Ok(Flow::Stop);
                };
                if frame_number(frame) == wanted {
                    ended_on = Some(answer);
                }
            }
            link.finish()?;
            let mut reply = *recorded;
            reply.header = fresh(&recorded.header);
            if let Some(answer) = ended_on {
                if answer.contacts != recorded.contacts {
                    warn!(
                        trial = id.0,
                        attempt = id.1,
                        "the live tactile process found other contacts than the recorded ones: the reply carries the live ones"
                    );
                }
                reply.contacts = answer.contacts;
                reply.contacts_seq = answer.seq;
            }
            ports.states.publish(|out| *out = reply)?;
            r.sent.insert(id, reply);
            Ok(Flow::Continue)
        })
        .on_tick(|_| ports.tick(&ctx));
    EventLoop::new()
        .tick(Duration::from_secs(1))
        .serve(&mut replay, handlers)?;
    Ok(())
}
