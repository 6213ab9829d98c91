//! Test-only fixture process for the cross-process tests: a real Glance process (runtime,
//! node, channels, metrics, readiness) with trivial, checkable behaviour.

use std::time::Duration;

use anyhow::Result;
use clap::{Parser, Subcommand, ValueEnum};
use glance_runtime::{EventLoop, Flow, Handlers, ProcessContext};
use glance_tests::CLOUD_ECHO;
use nix::sys::signal::{SigHandler, Signal, signal};
use shared_types::tactile::PADS;
use shared_types::{FINGERS, HandStatus, Phase, Pose, Stage, StageEvent, topics};

#[derive(Parser)]
#[command(about = "Test fixture process for Glance's cross-process tests")]
struct Cli {
    #[command(subcommand)]
    mode: Mode,
}

#[derive(Subcommand)]
enum Mode {
    /// Republish camera clouds on fixture/cloud-echo; turn tactile frames into contact sets
    /// (finger i: force = taxel sum of its pads / 1000, point = its proximal pad position).
    Echo,
    /// Get ready, then exit with `code` after `after_ms`.
    Exit {
        #[arg(long, default_value_t = 0)]
        code: i32,
        #[arg(long, default_value_t = 0)]
        after_ms: u64,
    },
    /// Get ready, then ignore SIGTERM and SIGINT (the supervisor must escalate to SIGKILL).
    Stubborn,
    /// A driver that breaks the driver contract one way (for `glance driver-check`).
    BrokenDriver {
        #[arg(long, value_enum)]
        fault: DriverFault,
    },
}

/// How a broken driver breaks the contract.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum DriverFault {
    /// It shows the camera cloud but never answers a command.
    Mute,
    /// It puts NaN in its camera cloud and in the joints of its replies.
    Nan,
}

fn main() -> Result<()> {
    glance_runtime::logging::init();
    let cli = Cli::parse();
    let stage = match cli.mode {
        Mode::BrokenDriver { .. } => Stage::Driver,
        _ => Stage::Probe,
    };
    let ctx = ProcessContext::from_env("fixture", stage)?;
    match cli.mode {
        Mode::BrokenDriver { fault } => broken_driver(&ctx, fault),
        Mode::Echo => echo(&ctx),
        Mode::Exit { code, after_ms } => {
            ctx.notify_ready()?;
            std::thread::sleep(Duration::from_millis(after_ms));
            drop(ctx);
            std::process::exit(code);
        }
        Mode::Stubborn => {
            for sig in [Signal::SIGINT, Signal::SIGTERM] {
                // SAFETY: SIG_IGN runs no code in the handler, so nothing can be unsound.
                unsafe { signal(sig, SigHandler::SigIgn) }?;
            }
            ctx.notify_ready()?;
            loop {
                std::thread::sleep(Duration::from_secs(1));
            }
        }
    }
}

fn echo(ctx: &ProcessContext) -> Result<()> {
    let clouds = ctx.subscriber(&topics::CAMERA_CLOUD)?;
    let frames = ctx.subscriber(&topics::TACTILE_FRAME)?;
    let cloud_echo = ctx.publisher(&CLOUD_ECHO)?;
    let contacts = ctx.publisher(&topics::TACTILE_CONTACTS)?;
    ctx.notify_ready()?;
    let handlers = Handlers::new()
        .on(&clouds, |_: &mut (), msg| {
            cloud_echo.publish(|out| {
                *out = *msg.payload;
                out.header
                    .push_stamp(Stage::Probe, StageEvent::Receive, msg.received_ns);
            })?;
            Ok(Flow::Continue)
        })
        .on(&frames, |_, msg| {
            let frame = msg.payload;
            contacts.publish(|out| {
                out.header = frame.header;
                for (finger, c) in out.fingers.iter_mut().enumerate().take(FINGERS) {
                    let sum: u64 = frame.pads[..PADS]
                        .iter()
                        .filter(|p| p.finger as usize == finger)
                        .flat_map(|p| p.used().iter().map(|&v| u64::from(v)))
                        .sum();
                    c.valid = u32::from(sum > 0);
                    c.force = sum as f64 / 1000.0;
                    c.point = frame.pads[2 * finger].pose.position;
                    c.normal = [0.0, 0.0, 1.0];
                }
            })?;
            Ok(Flow::Continue)
        })
        .on_tick(|_| ctx.dump_metrics().map(|_| Flow::Continue));
    EventLoop::new()
        .tick(Duration::from_millis(100))
        .serve(&mut (), handlers)?;
    Ok(())
}

fn broken_driver(ctx: &ProcessContext, fault: DriverFault) -> Result<()> {
    let control = ctx.subscriber(&topics::TRIAL_CONTROL)?;
    let commands = ctx.subscriber(&topics::HAND_COMMAND)?;
    let clouds = ctx.publisher(&topics::CAMERA_CLOUD)?;
    let states = ctx.publisher(&topics::HAND_STATE)?;
    ctx.notify_ready()?;
    let handlers = Handlers::new()
        .on(&control, |_: &mut (), m| {
            match Phase::try_from(m.payload.phase) {
                Ok(Phase::Start) => {
                    clouds.publish(|cloud| {
                        cloud.header.trial = m.payload.header.trial;
                        cloud.camera_pose = Pose::IDENTITY;
                        // A ring of points around a 5 cm cylinder's near side.
                        for (i, p) in cloud.points[..100].iter_mut().enumerate() {
                            let a = i as f32 * 0.03 - 1.5;
                            *p = [0.05 * a.cos(), 0.05 * a.sin(), 0.002 * i as f32];
                        }
                        cloud.count = 100;
                        if fault == DriverFault::Nan {
                            cloud.points[7][1] = f32::NAN;
                        }
                    })?;
                    Ok(Flow::Continue)
                }
                Ok(Phase::Shutdown) => Ok(Flow::Stop),
                _ => Ok(Flow::Continue),
            }
        })
        .on(&commands, |_, m| {
            if fault == DriverFault::Mute {
                return Ok(Flow::Continue);
            }
            let command = m.payload;
            states.publish(|state| {
                state.header.trial = command.header.trial;
                state.header.attempt = command.header.attempt;
                state.step = command.step;
                state.wrist = command.wrist;
                state.fingertips = [Pose::IDENTITY; FINGERS];
                state.joints = [f64::NAN; shared_types::HAND_JOINTS];
                state.status = HandStatus::Done.as_u32();
            })?;
            Ok(Flow::Continue)
        });
    EventLoop::new()
        .tick(Duration::from_millis(100))
        .serve(&mut (), handlers)?;
    Ok(())
}
