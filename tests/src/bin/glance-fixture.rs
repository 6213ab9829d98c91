//! Test-only fixture process for the cross-process tests: a real Glance process (runtime,
//! node, channels, metrics, readiness) with trivial, checkable behaviour.

use std::time::Duration;

use anyhow::Result;
use clap::{Parser, Subcommand};
use glance_runtime::{EventLoop, Flow, Handlers, ProcessContext};
use glance_tests::CLOUD_ECHO;
use nix::sys::signal::{SigHandler, Signal, signal};
use shared_types::tactile::PADS;
use shared_types::{FINGERS, Stage, StageEvent, topics};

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
}

fn main() -> Result<()> {
    glance_runtime::logging::init();
    let cli = Cli::parse();
    let ctx = ProcessContext::from_env("fixture", Stage::Probe)?;
    match cli.mode {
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
