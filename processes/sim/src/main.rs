//! `glance-sim`: the simulated hand, camera and object in the driver role. Per trial it builds
//! the world for the named object and publishes the camera cloud; per `hand/command` it moves,
//! closes (lock-step with `glance-tactile` over `tactile/frame` and `tactile/contacts`),
//! squeezes, lifts, shakes or opens, and reports on `hand/state`.

use std::time::Duration;

use anyhow::Result;
use clap::Parser;
use glance_kinematics::pose::from_isometry;
use glance_kinematics::{ArmModel, HandModel};
use glance_runtime::clock::monotonic_ns;
use glance_runtime::frame_link::FrameLink;
use glance_runtime::reflex_log::ReflexLog;
use glance_runtime::refusal_log::RefusalLog;
use glance_runtime::{
    DriverPorts, EventLoop, Flow, Handlers, ProcessContext, RunFolder, SettingsArgs,
};
use glance_sim::SimConfig;
use glance_sim::config::Mount;
use glance_sim::driver::{Answer, Driver};
use glance_sim::reflex::frame_wait;
use shared_types::{Phase, Stage};
use tracing::{info, warn};

#[derive(Parser)]
#[command(
    about = "Glance simulator (driver role)",
    long_about = "Glance simulator in the driver role: a rapier3d world with a table, one object \
        (the seven built-in ones or OBJ meshes from the config), the SDH2 hand on a kinematic \
        wrist or (mount = \"iiwa\") on the KUKA iiwa of GLANCE_ARM_URDF, a depth camera and \
        tactile pads. On trial/control start it builds the world for the trial's object and \
        publishes camera/cloud; it executes hand/command (move, \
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
    let frame_wait = frame_wait(&config);
    let hand = HandModel::load(glance_runtime::env::hand_urdf().as_deref())?;
    let arm = match config.mount {
        Mount::Floating => None,
        Mount::Iiwa => Some(ArmModel::load(glance_runtime::env::arm_urdf().as_deref())?),
    };
    let rig = |config, hand| {
        let driver = Driver::new(config, hand);
        match &arm {
            Some(arm) => driver.with_arm(arm.clone()),
            None => driver,
        }
    };
    if cli.settings.check_config {
        let driver = rig(config, hand);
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
    let ports = DriverPorts::open(&ctx)?;
    ctx.notify_ready()?;

    let dt = f64::from(config.physics.dt);
    let mut reflex_log = RunFolder::from_env()
        .map(|folder| ReflexLog::open(&folder.reflex()))
        .transpose()?;
    let mut refusal_log = RunFolder::from_env()
        .map(|folder| RefusalLog::open(&folder.refusals()))
        .transpose()?;
    let mut driver = rig(config, hand).with_stop(glance_runtime::termination_requested);
    let handlers = Handlers::new()
        .on(&ports.control, |driver: &mut Driver, m| {
            let c = m.payload;
            match Phase::try_from(c.phase) {
                Ok(Phase::Start) => {
                    let started = monotonic_ns();
                    match driver.start_trial(c.object_name(), c.header.trial, c.seed) {
                        Ok((points, pose)) => {
                            ports.clouds.publish(|out| {
                                out.header.trial = c.header.trial;
                                out.camera_pose = from_isometry(&pose);
                                out.count = points.len() as u32;
                                out.points[..points.len()].copy_from_slice(&points);
                            })?;
                            ctx.metrics()
                                .record("stage/sim/camera", monotonic_ns().saturating_sub(started));
                            if let Some(folder) = RunFolder::from_env() {
                                let path = folder.truth_mesh(c.object_name());
                                if let Err(e) = driver.write_truth(&path) {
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
                        Err(e) => ports.faults.report(
                            c.header.trial,
                            &format!("the simulator cannot start the trial: {e}"),
                        )?,
                    }
                    Ok(Flow::Continue)
                }
                Ok(Phase::Shutdown) => Ok(Flow::Stop),
                _ => Ok(Flow::Continue),
            }
        })
        .on(&ports.commands, |driver, m| {
            let cmd = m.payload;
            let ids = (cmd.header.trial, cmd.header.attempt);
            let mut reflex = FrameLink::new(&ctx, &ports.frames, &ports.contacts, frame_wait, ids);
            let answer = driver.answer(cmd, &mut reflex);
            reflex.finish()?;
            let report = match answer {
                Answer::Executed(report) => {
                    for line in report.reflex_lines(cmd, dt) {
                        ctx.metrics().record(
                            "reflex/reaction-delay",
                            (line.delay_ms * 1e6).round() as u64,
                        );
                        if let Some(log) = reflex_log.as_mut() {
                            log.append(&line)?;
                        }
                    }
                    if let (Some(line), Some(log)) = (report.refusal_line(cmd), &mut refusal_log) {
                        log.append(&line)?;
                    }
                    report
                }
                Answer::Repeated(report) => {
                    info!(
                        trial = cmd.header.trial,
                        attempt = cmd.header.attempt,
                        step = cmd.step,
                        "repeated command: sending the recorded reply"
                    );
                    report
                }
                Answer::Stopped | Answer::NotStarted => return Ok(Flow::Continue),
            };
            ports.states.publish(|out| report.fill(cmd, out))?;
            ctx.metrics().record(
                &format!("stage/sim/{}", report.mode),
                monotonic_ns().saturating_sub(m.received_ns),
            );
            Ok(Flow::Continue)
        })
        .on_tick(|_| ports.tick(&ctx));
    EventLoop::new()
        .tick(Duration::from_secs(1))
        .serve(&mut driver, handlers)?;
    Ok(())
}
