//! `glance-sim`: the simulated hand, camera and object in the driver role. Per trial it builds
//! the world for the named object and publishes the camera cloud; per `hand/command` it moves,
//! closes (lock-step with `glance-tactile` over `tactile/frame` and `tactile/contacts`),
//! squeezes, lifts, shakes or opens, and reports on `hand/state`.

use std::cell::RefCell;
use std::time::{Duration, Instant};

use anyhow::Result;
use clap::Parser;
use glance_kinematics::HandModel;
use glance_kinematics::pose::from_isometry;
use glance_runtime::clock::monotonic_ns;
use glance_runtime::{
    EventLoop, FirstError, Flow, ProcessContext, RunFolder, SettingsArgs, Source, Wake,
};
use glance_sim::ReflexAnswer;
use glance_sim::SimConfig;
use glance_sim::driver::{Answer, Driver};
use shared_types::{HandCommand, Phase, Stage, TactileFrame, TrialControl, topics};
use tracing::{info, warn};

/// How often a wait for the reflex's contacts looks for a stop request.
const STOP_CHECK: Duration = Duration::from_millis(20);

#[derive(Parser)]
#[command(
    about = "Glance simulator (driver role)",
    long_about = "Glance simulator in the driver role: a rapier3d world with a table, one object \
        (the seven built-in ones or OBJ meshes from the config), the SDH2 hand on a kinematic \
        wrist, a depth camera and tactile pads. On trial/control start it builds the world for \
        the trial's object and publishes camera/cloud; it executes hand/command (move, \
        close-guarded, squeeze, lift, shake, open) and publishes hand/state. A guarded close \
        runs in lock-step with the tactile process: one tactile/frame per physics step, and \
        the step waits for that frame's tactile/contacts (with a deadline that counts misses)."
)]
struct Cli {
    /// Simulator settings: TOML with the fields of SimConfig (configs/sim.toml).
    #[command(flatten)]
    settings: SettingsArgs,
}

fn main() -> Result<()> {
    glance_runtime::logging::init();
    let cli = Cli::parse();
    let config: SimConfig = cli.settings.load()?;
    let deadline = Duration::from_millis(config.closing.deadline_ms);
    let hand = HandModel::load(glance_runtime::env::hand_urdf().as_deref())?;
    if cli.settings.check_config {
        let driver = Driver::new(config, hand);
        for name in glance_runtime::objects_to_check() {
            let object = driver.object(&name)?;
            println!(
                "sim: object '{name}': {} triangles",
                object.mesh.triangles.len()
            );
        }
        cli.settings.checked_only("sim");
        return Ok(());
    }
    let ctx = ProcessContext::from_env("sim", Stage::Driver)?;
    let control = ctx.subscriber(&topics::TRIAL_CONTROL)?;
    let commands = ctx.subscriber(&topics::HAND_COMMAND)?;
    let contacts = ctx.subscriber(&topics::TACTILE_CONTACTS)?;
    let clouds = ctx.publisher(&topics::CAMERA_CLOUD)?;
    let states = ctx.publisher(&topics::HAND_STATE)?;
    let frames = ctx.publisher(&topics::TACTILE_FRAME)?;
    let faults = ctx.publisher(&topics::TRIAL_FAULT)?;
    ctx.notify_ready()?;

    let driver =
        RefCell::new(Driver::new(config, hand).with_stop(glance_runtime::termination_requested));
    let failure = FirstError::default();
    let on_control = |c: &TrialControl| -> Flow {
        match Phase::try_from(c.phase) {
            Ok(Phase::Start) => {
                let started = monotonic_ns();
                let started_trial =
                    driver
                        .borrow_mut()
                        .start_trial(c.object_name(), c.header.trial, c.seed);
                match started_trial {
                    Ok((points, pose)) => {
                        failure.keep(clouds.publish(|out| {
                            out.header.trial = c.header.trial;
                            out.camera_pose = from_isometry(&pose);
                            out.count = points.len() as u32;
                            out.points[..points.len()].copy_from_slice(&points);
                        }));
                        ctx.metrics()
                            .record("stage/sim/camera", monotonic_ns().saturating_sub(started));
                        if let Some(folder) = RunFolder::from_env() {
                            let path = folder.truth_mesh(c.object_name());
                            if let Err(e) = driver.borrow().write_truth(&path) {
                                warn!("cannot write the true mesh {}: {e}", path.display());
                            }
                        }
                        info!(
                            trial = c.header.trial,
                            object = c.object_name(),
                            points = points.len(),
                            "trial started"
                        );
                    }
                    Err(e) => failure.keep(faults.report(
                        c.header.trial,
                        &format!("the simulator cannot start the trial: {e}"),
                    )),
                }
                Flow::Continue
            }
            Ok(Phase::Shutdown) => Flow::Stop,
            _ => Flow::Continue,
        }
    };
    let on_command = |cmd: &HandCommand, received_ns: u64| {
        let mut frame_seq = 0u64;
        let mut reflex = |frame: &TactileFrame| {
            frame_seq += 1;
            let seq_tag = (u64::from(cmd.header.attempt) << 32) | frame_seq;
            let send = || {
                frames.publish(|out| {
                    *out = *frame;
                    out.header = shared_types::Header {
                        seq: seq_tag,
                        trial: cmd.header.trial,
                        attempt: cmd.header.attempt,
                        ..Default::default()
                    };
                })
            };
            let sent = monotonic_ns();
            failure.keep(send());
            let mut missed = 0;
            let mut due = Instant::now() + deadline;
            loop {
                let mut answer = None;
                let got = contacts.wait_for(STOP_CHECK.min(deadline), |m| {
                    let h = m.payload.header;
                    if h.seq != seq_tag || h.trial != cmd.header.trial {
                        return false;
                    }
                    answer = Some(m.payload.fingers);
                    true
                });
                failure.keep(got);
                if let Some(fingers) = answer {
                    ctx.metrics()
                        .record("reflex/round-trip", monotonic_ns().saturating_sub(sent));
                    return Some(ReflexAnswer {
                        seq: seq_tag,
                        contacts: fingers,
                        missed,
                    });
                }
                if ctx.termination_requested() || failure.flow() == Flow::Stop {
                    return None;
                }
                if Instant::now() >= due {
                    // A late answer is waited for, never taken as "no contact": the frame goes
                    // again (a restarted tactile process never saw it).
                    missed += 1;
                    ctx.metrics()
                        .record("reflex/missed-deadline", deadline.as_nanos() as u64);
                    failure.keep(send());
                    due = Instant::now() + deadline;
                }
            }
        };
        let report = match driver.borrow_mut().answer(cmd, &mut reflex) {
            Answer::Executed(report) => report,
            Answer::Repeated(report) => {
                info!(
                    trial = cmd.header.trial,
                    attempt = cmd.header.attempt,
                    step = cmd.step,
                    "repeated command: sending the recorded reply"
                );
                report
            }
            Answer::Stopped | Answer::NotStarted => return,
        };
        failure.keep(states.publish(|out| report.fill(cmd, out)));
        ctx.metrics().record(
            &format!("stage/sim/{}", report.mode),
            monotonic_ns().saturating_sub(received_ns),
        );
    };
    EventLoop::new().tick(Duration::from_secs(1)).run(
        &[Source::new(&control), Source::new(&commands)],
        |wake| {
            let mut flow = Flow::Continue;
            let drained = match wake {
                Wake::Data(0) => control.drain(|m| {
                    if on_control(m.payload) == Flow::Stop {
                        flow = Flow::Stop;
                    }
                }),
                Wake::Data(_) => commands.drain(|m| on_command(m.payload, m.received_ns)),
                Wake::Missed(_) => Ok(0),
                // A restarted consumer gets the trial's cloud and the last reply from the
                // histories.
                Wake::Tick => clouds
                    .offer_history()
                    .and_then(|()| states.offer_history())
                    .and_then(|()| ctx.dump_metrics())
                    .map(|_| 0),
            };
            failure.keep(drained);
            if flow == Flow::Stop {
                Flow::Stop
            } else {
                failure.flow()
            }
        },
    )?;
    Ok(failure.into_result()?)
}
