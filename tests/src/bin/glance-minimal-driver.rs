//! The smallest driver that keeps the driver contract (README, "Writing a driver"): each trial
//! it shows the camera the near side of a ball standing on the table, and it answers every
//! hand command of that trial, the same way each time it is asked, as a pose the hand cannot
//! reach (a squeeze, lift or shake as a grasp it did not make).

use std::time::Duration;

use anyhow::Result;
use glance_runtime::{EventLoop, Flow, Handlers, ProcessContext};
use shared_types::{HandMode, HandStatus, Phase, Pose, Stage, topics};

/// The ball: radius and centre (world frame, metres; the table is z = 0).
const RADIUS: f32 = 0.048;
const CENTRE: [f32; 3] = [0.0, 0.0, 0.048];

fn main() -> Result<()> {
    glance_runtime::logging::init();
    let ctx = ProcessContext::from_env("driver", Stage::Driver)?;
    let control = ctx.subscriber(&topics::TRIAL_CONTROL)?;
    let commands = ctx.subscriber(&topics::HAND_COMMAND)?;
    let clouds = ctx.publisher(&topics::CAMERA_CLOUD)?;
    let states = ctx.publisher(&topics::HAND_STATE)?;
    ctx.notify_ready()?;
    let handlers = Handlers::new()
        .on(&control, |started: &mut Option<u32>, m| {
            match Phase::try_from(m.payload.phase) {
                Ok(Phase::Start) => {
                    *started = Some(m.payload.header.trial);
                    clouds.publish(|cloud| {
                        cloud.header.trial = m.payload.header.trial;
                        cloud.camera_pose = Pose::IDENTITY;
                        let mut n = 0;
                        // The half of the ball that faces a camera on the +x side.
                        for i in 0..20 {
                            for j in 0..20 {
                                let (polar, azimuth) = (0.157 * i as f32, -1.57 + 0.157 * j as f32);
                                cloud.points[n] = [
                                    CENTRE[0] + RADIUS * polar.sin() * azimuth.cos(),
                                    CENTRE[1] + RADIUS * polar.sin() * azimuth.sin(),
                                    CENTRE[2] + RADIUS * polar.cos(),
                                ];
                                n += 1;
                            }
                        }
                        cloud.count = n as u32;
                    })?;
                    Ok(Flow::Continue)
                }
                Ok(Phase::Shutdown) => Ok(Flow::Stop),
                _ => Ok(Flow::Continue),
            }
        })
        .on(&commands, |started, m| {
            let command = m.payload;
            // A trial not started here: the planner repeats the command after the start.
            if *started != Some(command.header.trial) {
                return Ok(Flow::Continue);
            }
            let status = match HandMode::try_from(command.mode) {
                Ok(HandMode::Squeeze | HandMode::Lift | HandMode::Shake) => HandStatus::Lost,
                _ => HandStatus::Infeasible,
            };
            states.publish(|state| {
                state.header.trial = command.header.trial;
                state.header.attempt = command.header.attempt;
                state.step = command.step;
                state.wrist = command.wrist;
                state.fingertips = [Pose::IDENTITY; 3];
                state.status = status.as_u32();
            })?;
            Ok(Flow::Continue)
        })
        // A restarted process gets the cloud and the last reply from the histories.
        .on_tick(|_| {
            clouds.offer_history()?;
            states.offer_history()?;
            ctx.dump_metrics().map(|_| Flow::Continue)
        });
    EventLoop::new()
        .tick(Duration::from_secs(1))
        .serve(&mut None, handlers)?;
    Ok(())
}
