//! `glance-planner`: the grasp search of every trial. It waits for the trial's camera cloud
//! and first shape model, then sends one guarded close per attempt on `hand/command`, scores
//! each attempt from its final contacts and the shape model that includes it, and publishes
//! every attempt and the trial summary on `trial/result`.

use std::time::{Duration, Instant};

use anyhow::Result;
use clap::Parser;
use glance_kinematics::{ArmModel, HandModel};
use glance_planner::records::Outbox;
use glance_planner::session::Session;
use glance_planner::timeouts::{Due, Timeouts};
use glance_planner::{PlannerConfig, Reach, Restrict};
use glance_runtime::{
    EventLoop, Flow, Handlers, ProcessContext, Publisher, RuntimeError, SettingsArgs,
};
use shared_types::{HandCommand, ResultKind, Stage, TrialFault, TrialResult, topics};

/// The process's state: the session and its clocks.
struct Planner {
    session: Session,
    timeouts: Timeouts,
}

#[derive(Parser)]
#[command(
    about = "Glance grasp planner",
    long_about = "Glance grasp planner. Per trial (trial/control start) it waits for camera/cloud \
        and the first gpis/model, then runs the trial's method for N_STOP hand attempts: BO \
        (pre-exploration grasps for the prior, then Expected-Improvement asks, all within \
        N_STOP) or the baseline (Gaussian grasps with the thumb near the camera cloud). Each query becomes a guarded close on \
        hand/command (kinematics IK); the attempt is scored from the contacts hand/state reports \
        the close done with \
        (PFC with the COM of the gpis/model that includes it, and y) and published on \
        trial/result. At the end the best stable grasps (PFC > 0.5, at most 3) are made again \
        and tested with squeeze, lift and shake; then the trial summary."
)]
struct Cli {
    /// Search settings: TOML with the fields of PlannerConfig (configs/planner.toml).
    #[command(flatten)]
    settings: SettingsArgs,
}

fn publish(
    out: Outbox,
    commands: &Publisher<HandCommand>,
    results: &Publisher<TrialResult>,
    faults: &Publisher<TrialFault>,
) -> Result<(), RuntimeError> {
    for a in out.attempts {
        results.publish(|r| {
            r.header.trial = a.trial;
            r.header.attempt = a.attempt;
            r.kind = if a.answered {
                ResultKind::Attempt
            } else {
                ResultKind::NoAnswer
            }
            .as_u32();
            r.method = a.method.as_u32();
            r.query = a.query;
            r.contacts = a.contacts;
            r.pfc = a.evaluation.pfc;
            r.y = a.evaluation.y;
            r.stable_grasps = a.progress.stable;
            r.attempts = a.progress.attempts;
        })?;
    }
    for h in out.holds {
        results.publish(|r| {
            r.header.trial = h.trial;
            r.header.attempt = h.attempt;
            r.kind = ResultKind::Hold.as_u32();
            r.method = h.method.as_u32();
            r.query = h.query;
            r.pfc = h.pfc;
            r.hold_tests = 1;
            r.lift_passed = u32::from(h.lift_held);
            r.shake_passed = u32::from(h.shake_held == Some(true));
            r.lift_displacement = h.lift_displacement;
            r.shake_displacement = h.shake_displacement;
            r.hold = h.loads;
            r.carry = h.carry;
            r.hold_sampled = u32::from(h.sampled);
        })?;
    }
    if let Some(s) = out.summary {
        let p = s.progress;
        results.publish(|r| {
            r.header.trial = s.trial;
            r.header.attempt = p.attempts;
            r.kind = ResultKind::Summary.as_u32();
            r.method = s.method.as_u32();
            r.pfc = p.best_pfc;
            r.y = if p.best_y.is_finite() { p.best_y } else { 0.0 };
            r.stable_grasps = p.stable;
            r.attempts = p.attempts;
            r.hold_tests = s.hold_tests;
            r.lift_passed = s.lift_passed;
            r.shake_passed = s.shake_passed;
        })?;
    }
    if let Some((trial, reason)) = out.fault {
        faults.report(trial, &reason)?;
    }
    if let Some(c) = out.command {
        commands.publish(|out| *out = c)?;
    }
    Ok(())
}

fn main() -> Result<()> {
    glance_runtime::logging::init();
    let cli = Cli::parse();
    let config: PlannerConfig = cli.settings.load()?;
    let hand = HandModel::load(glance_runtime::env::hand_urdf().as_deref())?;
    let reach = match config.reach.restrict {
        Restrict::Any => None,
        Restrict::Arm => {
            let arm = ArmModel::load(glance_runtime::env::arm_urdf().as_deref())?;
            Some(Reach::new(&config.reach, arm, hand.clone()))
        }
    };
    if cli.settings.checked_only("planner") {
        return Ok(());
    }
    let ctx = ProcessContext::from_env("planner", Stage::Planner)?;
    let control = ctx.subscriber(&topics::TRIAL_CONTROL)?;
    let clouds = ctx.subscriber(&topics::CAMERA_CLOUD)?;
    let models = ctx.subscriber(&topics::GPIS_MODEL)?;
    let states = ctx.subscriber(&topics::HAND_STATE)?;
    let commands = ctx.publisher(&topics::HAND_COMMAND)?;
    let results = ctx.publisher(&topics::TRIAL_RESULT)?;
    let faults = ctx.publisher(&topics::TRIAL_FAULT)?;
    ctx.notify_ready()?;

    let journal = glance_runtime::RunFolder::from_env().map(|f| f.planner());
    if journal.is_none() {
        tracing::warn!(
            "{} is not set: no journal, so a restart cannot resume a trial",
            glance_runtime::env::RUN_DIR
        );
    }
    let mut session =
        Session::new(config, hand, journal).with_stop(glance_runtime::termination_requested);
    if let Some(reach) = reach {
        session = session.with_reach(reach);
    }
    let mut planner = Planner {
        session,
        timeouts: Timeouts::default(),
    };
    let send = |p: &mut Planner, out: Outbox| {
        if let Some(c) = &out.command {
            p.timeouts.sent(*c, Instant::now());
        }
        for &(stage, ns) in &out.timings {
            ctx.metrics().record(stage, ns);
        }
        publish(out, &commands, &results, &faults).map(|()| Flow::Continue)
    };
    let handlers = Handlers::new()
        .on(&control, |p: &mut Planner, m| {
            let out = p.session.on_control(m.payload);
            send(p, out)
        })
        .on(&clouds, |p, m| {
            let view = glance_gpis::CameraView::from_pose(&m.payload.camera_pose);
            let out = p
                .session
                .on_cloud(m.payload.header.trial, m.payload.points(), Some(view));
            send(p, out)
        })
        .on(&models, |p, m| {
            let out = p.session.on_model(m.payload);
            send(p, out)
        })
        .on(&states, |p, m| {
            let out = p.session.on_state(m.payload);
            send(p, out)
        })
        .on_tick(|p| {
            let (awaited, waiting) = (p.session.awaited(), p.session.waiting_for_model());
            for due in p.timeouts.on_tick(awaited, waiting, Instant::now()) {
                match due {
                    // The reply (or the command) was lost, e.g. the driver restarted: the
                    // same command again. A driver that executed it answers with its recorded
                    // reply.
                    Due::Resend(command) => {
                        tracing::info!(
                            attempt = command.header.attempt,
                            step = command.step,
                            "no reply yet: sending the command again"
                        );
                        commands.publish(|out| *out = *command)?;
                    }
                    Due::HandTimeout => {
                        let out = p.session.on_hand_timeout();
                        send(p, out)?;
                    }
                    Due::ModelTimeout => {
                        let out = p.session.on_model_timeout();
                        send(p, out)?;
                    }
                }
            }
            ctx.dump_metrics().map(|_| Flow::Continue)
        });
    EventLoop::new()
        .tick(Duration::from_millis(500))
        .serve(&mut planner, handlers)?;
    Ok(())
}
