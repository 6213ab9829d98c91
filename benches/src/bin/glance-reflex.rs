//! `glance-reflex`: the planner's side of the reflex benchmark. It starts a trial on the wood
//! block and sends guarded closes one after another; `glance-sim` records the round trip of
//! every frame (frame -> `glance-tactile` -> contacts -> driver) as `reflex/round-trip`, which
//! the supervisor's latency table reports with p50/p99/p99.9.

use std::time::Duration;

use anyhow::{Result, bail};
use clap::Parser;
use glance_kinematics::pose::from_isometry;
use glance_runtime::{EventLoop, Flow, Handlers, ProcessContext};
use glance_sim::parallel_grasp;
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
    let ctx = ProcessContext::from_env("reflex", Stage::Probe)?;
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
    // (closes done, closes that did not report done); none within 30 s: the sim is silent.
    let silent = Duration::from_secs(30);
    let mut count = Count::default();
    let handlers = Handlers::new()
        .on_within(
            &clouds,
            silent,
            |_: &mut Count, _| send(1).map(|()| Flow::Continue),
            |c| Ok(c.silent()),
        )
        .on_within(
            &states,
            silent,
            |c, m| {
                c.done += 1;
                if m.payload.status != HandStatus::Done.as_u32() {
                    c.bad += 1;
                }
                if c.done >= cli.closes {
                    return Ok(Flow::Stop);
                }
                send(c.done + 1).map(|()| Flow::Continue)
            },
            |c| {
                Ok(if c.done < cli.closes {
                    c.silent()
                } else {
                    Flow::Continue
                })
            },
        );
    EventLoop::new().serve(&mut count, handlers)?;
    let Count { done, bad } = count;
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

/// Closes done, and closes that did not report done (`u32::MAX`: the sim went silent).
#[derive(Debug, Default)]
struct Count {
    done: u32,
    bad: u32,
}

impl Count {
    fn silent(&mut self) -> Flow {
        self.bad = u32::MAX;
        Flow::Stop
    }
}
