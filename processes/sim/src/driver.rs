//! The driver role over the simulated world: trials and hand commands in, clouds and hand
//! states out. A hardware driver would implement the same behaviour over a real hand.

use glance_kinematics::pose::{from_isometry, to_isometry};
use glance_kinematics::{HandModel, JointAngles};
use nalgebra::Isometry3;
use shared_types::{FINGERS, HandCommand, HandMode, HandState, HandStatus};
use tracing::{info, warn};

use crate::config::SimConfig;
use crate::error::SimError;
use crate::grasp::Reflex;
use crate::objects::ObjectModel;
use crate::world::SimWorld;

/// What a command did, for `hand/state`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Report {
    /// The command's mode name (for the stage histogram).
    pub mode: &'static str,
    pub status: HandStatus,
    pub joints: JointAngles,
    pub wrist: Isometry3<f64>,
    pub fingertips: [Isometry3<f64>; FINGERS],
    pub object_displacement: f64,
}

impl Report {
    /// Writes the report as the hand state answering `cmd`.
    pub fn fill(&self, cmd: &HandCommand, out: &mut HandState) {
        out.header.seq = cmd.header.seq;
        out.header.trial = cmd.header.trial;
        out.header.attempt = cmd.header.attempt;
        out.joints = self.joints;
        out.wrist = from_isometry(&self.wrist);
        out.fingertips = self.fingertips.map(|t| from_isometry(&t));
        out.status = self.status.as_u32();
        out.object_displacement = self.object_displacement;
    }
}

/// The simulated hand between trials: no world until a trial names its object.
pub struct Driver {
    config: SimConfig,
    hand: HandModel,
    world: Option<SimWorld>,
}

impl Driver {
    pub fn new(config: SimConfig, hand: HandModel) -> Self {
        Self {
            config,
            hand,
            world: None,
        }
    }

    /// The object of that name: an OBJ mesh from the config, else a built-in one.
    pub fn object(&self, name: &str) -> Result<ObjectModel, SimError> {
        match self.config.objects.get(name) {
            Some(m) => ObjectModel::from_obj(name, &m.mesh, m.mass_kg),
            None => ObjectModel::builtin(name),
        }
    }

    /// Builds the world for a trial and takes the camera cloud.
    pub fn start_trial(
        &mut self,
        object: &str,
        trial: u32,
        seed: u64,
    ) -> Result<(Vec<[f32; 3]>, Isometry3<f64>), SimError> {
        let model = self.object(object)?;
        let seed = seed ^ u64::from(trial).rotate_left(32);
        let world = self.world.insert(SimWorld::new(
            self.config.clone(),
            self.hand.clone(),
            model,
            seed,
        )?);
        Ok(world.capture())
    }

    /// Writes the trial object's true surface, where it stands, as OBJ (see
    /// `glance_runtime::run_files::truth_mesh`); false when no trial has started.
    pub fn write_truth(&self, path: &std::path::Path) -> std::io::Result<bool> {
        let Some(world) = &self.world else {
            return Ok(false);
        };
        world.object.mesh.write_obj(path, &world.object_pose())?;
        Ok(true)
    }

    /// Executes one command; a command before any trial is a fault.
    pub fn execute(&mut self, cmd: &HandCommand, reflex: &mut impl Reflex) -> Report {
        let mode = HandMode::try_from(cmd.mode).unwrap_or(HandMode::Open);
        let Some(world) = self.world.as_mut() else {
            warn!("hand/command before any trial: no world to act in");
            return Report {
                mode: mode.label(),
                status: HandStatus::Fault,
                joints: [0.0; 7],
                wrist: Isometry3::identity(),
                fingertips: [Isometry3::identity(); FINGERS],
                object_displacement: 0.0,
            };
        };
        let wrist = to_isometry(&cmd.wrist);
        let force = if cmd.holding_force > 0.0 {
            cmd.holding_force
        } else {
            world.config.hold.holding_force
        };
        let mut displacement = 0.0;
        let status = match mode {
            HandMode::Move => match world.place(&wrist, &cmd.joint_targets) {
                Ok(()) => HandStatus::Done,
                Err(e) => infeasible(cmd, &e.reason),
            },
            HandMode::CloseGuarded => {
                let mut frame: Box<shared_types::TactileFrame> = bytemuck::zeroed_box();
                match world.close_guarded(&wrist, &cmd.joint_targets, &mut frame, reflex) {
                    Ok(out) => {
                        info!(
                            trial = cmd.header.trial,
                            attempt = cmd.header.attempt,
                            steps = out.steps,
                            missed = out.missed,
                            "close done, first contacts at steps {:?}",
                            out.first_contact
                        );
                        HandStatus::Done
                    }
                    Err(e) => infeasible(cmd, &e.reason),
                }
            }
            HandMode::Squeeze => {
                world.squeeze(force);
                HandStatus::Done
            }
            HandMode::Lift | HandMode::Shake => {
                let out = if mode == HandMode::Lift {
                    world.lift()
                } else {
                    world.shake()
                };
                displacement = out.displacement;
                info!(
                    attempt = cmd.header.attempt,
                    held = out.held,
                    "{}: object moved {:.1} mm in the hand",
                    mode.label(),
                    out.displacement * 1e3
                );
                if out.held {
                    HandStatus::Done
                } else {
                    HandStatus::Dropped
                }
            }
            HandMode::Open => {
                world.park();
                HandStatus::Done
            }
        };
        Report {
            mode: mode.label(),
            status,
            joints: world.hand.joint_angles(&world.physics),
            wrist: world.hand.palm_pose(&world.physics),
            fingertips: world.hand.fingertips(&world.physics),
            object_displacement: displacement,
        }
    }
}

fn infeasible(cmd: &HandCommand, reason: &str) -> HandStatus {
    warn!(
        trial = cmd.header.trial,
        attempt = cmd.header.attempt,
        "infeasible command: {reason}"
    );
    HandStatus::Infeasible
}
