//! `glance-reflex`: the planner's side of the reflex benchmark. It starts a trial on the wood
//! block and sends guarded closes one after another; `glance-sim` records the round trip of
//! every frame (frame -> `glance-tactile` -> contacts -> driver) as `reflex/round-trip`, which
//! the supervisor's latency table reports with p50/p99/p99.9.

use std::time::Duration;

use anyhow::{Result, bail};
use clap::Parser;
use glance_kinematics::pose::from_isometry;
use glance_runtime::{EventLoop, FirstError, Flow, ProcessContext, Source, Wake};
use glance_sim::grasp::parallel_grasp;
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use shared_types::{HandMode, HandStatus, Method, Phase, Stage, topics};

#[derive(Parser)]
#[command(
    about = "Reflex-loop benchmark driver",
    long_about = "Sends guarded closes on the wood block to glance-sim, one after the other, \
        and exits when all are done. Run it with `glance run configs/reflex.toml`, which \
        starts glance-tactile and glance-sim beside it and prints the latency table \
        (reflex/round-trip is the frame -> contacts -> driver round trip)."
)]
struct Cli {
    /// Guarded closes to run (each is a few hundred frames).
    #[arg(long, default_value_t = 20)]
    closes: u32,
}

fn main() -> Result<()> {
    glance_runtime::logging::init();
    let cli = Cli::parse();
    let ctx = ProcessContext::from_env("reflex", Stage::Planner)?;
    let control = ctx.publisher(&topics::TRIAL_CONTROL)?;
    let commands = ctx.publisher(&topics::HAND_COMMAND)?;
    let clouds = ctx.subscriber(&topics::CAMERA_CLOUD)?;
    let states = ctx.subscriber(&topics::HAND_STATE)?;
    ctx.notify_ready()?;
    std::thread::sleep(Duration::from_millis(200));
    control.publish(|c| {
        c.header.trial = 1;
        c.object[..10].copy_from_slice(b"wood_block");
        c.seed = 1;
        c.method = Method::Bo.as_u32();
        c.phase = Phase::Start.as_u32();
        c.n_stop = cli.closes;
    })?;
    let wrist = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.31),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    );
    let joints = parallel_grasp(0.0, [-0.0309, -0.05, -0.05], 0.0865);
    let send = |attempt: u32| {
        commands.publish(|c| {
            c.header.trial = 1;
            c.header.attempt = attempt;
            c.wrist = from_isometry(&wrist);
            c.joint_targets = joints;
            c.mode = HandMode::CloseGuarded.as_u32();
        })
    };
    let failure = FirstError::default();
    let mut done = 0;
    let mut bad = 0;
    let sources = [
        Source::with_deadline(&clouds, Duration::from_secs(30)),
        Source::with_deadline(&states, Duration::from_secs(30)),
    ];
    EventLoop::new().run(&sources, |wake| match wake {
        Wake::Data(0) => {
            failure.keep(clouds.drain(|_| {}));
            failure.keep(send(1));
            failure.flow()
        }
        Wake::Data(_) => {
            failure.keep(states.drain(|m| {
                done += 1;
                if m.payload.status != HandStatus::Done.as_u32() {
                    bad += 1;
                }
            }));
            if done >= cli.closes {
                return Flow::Stop;
            }
            failure.keep(send(done + 1));
            failure.flow()
        }
        Wake::Missed(_) if done == 0 || done < cli.closes => {
            bad = u32::MAX;
            Flow::Stop
        }
        _ => Flow::Continue,
    })?;
    failure.into_result()?;
    if bad == u32::MAX {
        bail!(
            "glance-sim did not answer within 30 s ({done} of {} closes done)",
            cli.closes
        );
    }
    if bad > 0 {
        bail!("{bad} of {done} closes did not report done");
    }
    println!("{done} guarded closes done");
    Ok(())
}
