//! `glance-tactile`: turns every `tactile/frame` into a `tactile/contacts` set (the middle of
//! the reflex loop), keeping the frame's header so the driver can match its reply.

use std::time::Duration;

use anyhow::Result;
use clap::Parser;
use glance_kinematics::HandModel;
use glance_runtime::clock::monotonic_ns;
use glance_runtime::{EventLoop, Flow, Handlers, ProcessContext, SettingsArgs};
use glance_tactile::{Extractor, TactileConfig};
use shared_types::{Stage, StageEvent, topics};

#[derive(Parser)]
#[command(
    about = "Glance tactile extraction",
    long_about = "Glance tactile extraction. Subscribes tactile/frame (six SDH2 pads of 12-bit \
        taxels with their poses) and publishes, for each frame, tactile/contacts: per finger a \
        contact flag, the pressure-weighted contact point on the pad surface, the pad's surface \
        normal there, the force, and the fingertip position. The reply keeps the frame's \
        sequence number, trial and attempt."
)]
struct Cli {
    /// Thresholds: TOML with the fields of TactileConfig (configs/tactile.toml).
    #[command(flatten)]
    settings: SettingsArgs,
}

fn main() -> Result<()> {
    glance_runtime::logging::init();
    let cli = Cli::parse();
    let config: TactileConfig = cli.settings.load()?;
    let hand = HandModel::load(glance_runtime::env::hand_urdf().as_deref())?;
    let mut extractor = Extractor::new(config, &hand);
    if cli.settings.checked_only("tactile") {
        return Ok(());
    }
    let ctx = ProcessContext::from_env("tactile", Stage::Tactile)?;
    let frames = ctx.subscriber(&topics::TACTILE_FRAME)?;
    let contacts = ctx.publisher(&topics::TACTILE_CONTACTS)?;
    ctx.notify_ready()?;
    let handlers = Handlers::new()
        .on(&frames, |extractor: &mut Extractor, m| {
            let fingers = extractor.extract(m.payload);
            contacts.publish(|out| {
                out.header = m.payload.header;
                out.header
                    .push_stamp(Stage::Tactile, StageEvent::Receive, m.received_ns);
                out.fingers = fingers;
                out.header
                    .push_stamp(Stage::Tactile, StageEvent::Done, monotonic_ns());
            })?;
            ctx.metrics().record(
                "stage/tactile/extract",
                monotonic_ns().saturating_sub(m.received_ns),
            );
            Ok(Flow::Continue)
        })
        .on_tick(|_| ctx.dump_metrics().map(|_| Flow::Continue));
    EventLoop::new()
        .spin(Duration::from_micros(config.poll_us))
        .tick(Duration::from_secs(1))
        .serve(&mut extractor, handlers)?;
    Ok(())
}
