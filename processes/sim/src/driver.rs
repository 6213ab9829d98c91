//! The driver role over the simulated world: trials and hand commands in, clouds and hand
//! states out. A hardware driver would implement the same behaviour over a real hand.

use glance_kinematics::pose::{from_isometry, to_isometry};
use glance_kinematics::{ArmModel, HandModel, JointAngles};
use nalgebra::Isometry3;
use std::collections::HashMap;

use glance_runtime::reflex_log::ReflexLine;
use glance_runtime::refusal_log::{Cause, RefusalLine};

use shared_types::{
    FINGERS, FingerContact, HandCommand, HandMode, HandState, HandStatus, HoldLoads,
};
use tracing::{info, warn};

use crate::config::SimConfig;
use crate::error::SimError;
use crate::objects::ObjectModel;
use crate::world::SimWorld;
use crate::world::grasp::{Reaction, Reflex};

/// What a command did, for `hand/state`.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The command's mode name (for the stage histogram).
    pub mode: &'static str,
    /// How it ended.
    pub status: HandStatus,
    /// Joint angles at the end.
    pub joints: JointAngles,
    /// Wrist pose at the end.
    pub wrist: Isometry3<f64>,
    /// Fingertip poses at the end.
    pub fingertips: [Isometry3<f64>; FINGERS],
    /// After a lift or shake: how far the object moved in the hand, metres.
    pub object_displacement: f64,
    /// The contact set the command ended on and its sequence number (0: none).
    pub contacts: [FingerContact; FINGERS],
    /// See `contacts`.
    pub contacts_seq: u64,
    /// After a squeeze, lift or shake: what the fingers did to the object.
    pub loads: HoldLoads,
    /// After a close: how each finger's reflex met its contact.
    pub reactions: [Option<Reaction>; FINGERS],
    /// Why the command was refused, if it was (`refusals.jsonl`).
    pub refusal: Option<(Cause, String)>,
}

impl Report {
    /// Writes the report as the hand state answering `cmd`.
    pub fn fill(&self, cmd: &HandCommand, out: &mut HandState) {
        out.header.seq = cmd.header.seq;
        out.header.trial = cmd.header.trial;
        out.header.attempt = cmd.header.attempt;
        out.step = cmd.step;
        out.joints = self.joints;
        out.wrist = from_isometry(&self.wrist);
        out.fingertips = self.fingertips.map(|t| from_isometry(&t));
        out.status = self.status.as_u32();
        out.object_displacement = self.object_displacement;
        out.contacts = self.contacts;
        out.contacts_seq = self.contacts_seq;
        out.loads = self.loads;
    }
}

impl Report {
    /// The line of `refusals.jsonl` for this report of `cmd`, if it was refused.
    pub fn refusal_line(&self, cmd: &HandCommand) -> Option<RefusalLine> {
        self.refusal.as_ref().map(|(cause, reason)| RefusalLine {
            trial: cmd.header.trial,
            attempt: cmd.header.attempt,
            step: cmd.step,
            mode: self.mode.to_owned(),
            cause: *cause,
            reason: reason.clone(),
        })
    }

    /// The lines of `reflex.jsonl` for this report of `cmd`: one per finger that touched in a
    /// close, its delay in steps of `dt` seconds.
    pub fn reflex_lines(&self, cmd: &HandCommand, dt: f64) -> Vec<ReflexLine> {
        self.reactions
            .iter()
            .enumerate()
            .filter_map(|(finger, r)| {
                r.map(|r| ReflexLine {
                    trial: cmd.header.trial,
                    attempt: cmd.header.attempt,
                    step: cmd.step,
                    finger: finger as u32,
                    touched: r.touched,
                    stopped: r.stopped,
                    delay_ms: f64::from(r.stopped - r.touched) * dt * 1e3,
                    overshoot_mm: r.overshoot * 1e3,
                })
            })
            .collect()
    }
}

/// Which command (trial, attempt, step) a reply answers.
type CommandId = (u32, u32, u32);

fn command_id(cmd: &HandCommand) -> CommandId {
    (cmd.header.trial, cmd.header.attempt, cmd.step)
}

/// What the driver does with a command it is given.
#[derive(Debug, Clone, PartialEq)]
pub enum Answer {
    /// Executed now.
    Executed(Report),
    /// Executed before: the recorded reply, sent again (the sender repeated the command).
    Repeated(Report),
    /// For a trial this driver has not started (it restarted and has not seen the start
    /// yet): no reply, the sender repeats it.
    NotStarted,
    /// Not finished because the process is stopping: no reply.
    Stopped,
}

/// The simulated hand between trials: no world until a trial names its object.
pub struct Driver {
    config: SimConfig,
    hand: HandModel,
    /// The arm the hand is on with `mount = "iiwa"` (none: the shipped iiwa).
    arm: Option<ArmModel>,
    world: Option<SimWorld>,
    /// The trial the world is built for.
    trial: Option<u32>,
    /// The replies of the trial's executed commands, so a repeated command is answered, not
    /// executed twice.
    replies: HashMap<CommandId, Report>,
    /// The last command executed: a squeeze, lift or shake acts on the grasp it made.
    last: Option<CommandId>,
    stop: fn() -> bool,
}

impl Driver {
    /// A driver of `hand` with `config`.
    pub fn new(config: SimConfig, hand: HandModel) -> Self {
        Self {
            config,
            hand,
            arm: None,
            world: None,
            trial: None,
            replies: HashMap::new(),
            last: None,
            stop: || false,
        }
    }

    /// The hand on `arm` when the config says `mount = "iiwa"`.
    pub fn with_arm(mut self, arm: ArmModel) -> Self {
        self.arm = Some(arm);
        self
    }

    /// Long commands end early, unanswered, once `stop` returns true (a stopping process).
    pub fn with_stop(mut self, stop: fn() -> bool) -> Self {
        self.stop = stop;
        self
    }

    /// The object of that name: an OBJ mesh from the config, else a built-in one.
    pub fn object(&self, name: &str) -> Result<ObjectModel, SimError> {
        ObjectModel::named(name, &self.config)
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
        self.replies.clear();
        self.last = None;
        self.trial = None;
        let world = self.world.insert(
            SimWorld::with_arm(
                self.config.clone(),
                self.hand.clone(),
                self.arm.clone(),
                model,
                seed,
            )?
            .with_stop(self.stop),
        );
        self.trial = Some(trial);
        Ok(world.capture())
    }

    /// Writes the trial object's true surface, where it stands, as OBJ (see
    /// `glance_runtime::RunFolder::truth_mesh`); false when no trial has started.
    pub fn write_truth(&self, path: &std::path::Path) -> std::io::Result<bool> {
        let Some(world) = &self.world else {
            return Ok(false);
        };
        world.object.mesh.write_obj(path, &world.object_pose())?;
        Ok(true)
    }

    /// Answers one command: with the recorded reply when it was executed before, else by
    /// executing it; a command of a trial not started here gets no answer.
    pub fn answer(&mut self, cmd: &HandCommand, reflex: &mut impl Reflex) -> Answer {
        if self.trial != Some(cmd.header.trial) {
            warn!(
                trial = cmd.header.trial,
                "hand/command of a trial not started here: no answer (the sender repeats it)"
            );
            return Answer::NotStarted;
        }
        let id = command_id(cmd);
        if let Some(report) = self.replies.get(&id) {
            return Answer::Repeated(report.clone());
        }
        let report = self.execute(cmd, reflex);
        if (self.stop)() {
            return Answer::Stopped;
        }
        self.replies.insert(id, report.clone());
        self.last = Some(id);
        Answer::Executed(report)
    }

    fn execute(&mut self, cmd: &HandCommand, reflex: &mut impl Reflex) -> Report {
        let mode = HandMode::try_from(cmd.mode).unwrap_or(HandMode::Open);
        let no_grasp = |status| Report {
            mode: mode.label(),
            status,
            joints: [0.0; 7],
            wrist: Isometry3::identity(),
            fingertips: [Isometry3::identity(); FINGERS],
            object_displacement: 0.0,
            contacts: [FingerContact::default(); FINGERS],
            contacts_seq: 0,
            loads: HoldLoads::default(),
            reactions: [None; FINGERS],
            refusal: None,
        };
        let Some(world) = self.world.as_mut() else {
            return no_grasp(HandStatus::Fault);
        };
        let (trial, attempt, step) = command_id(cmd);
        // The noise of a command depends on what it is, not on when it runs.
        let stream = (u64::from(attempt) << 8) | u64::from(cmd.mode);
        let in_place = matches!(mode, HandMode::Squeeze | HandMode::Lift | HandMode::Shake);
        if in_place {
            if self.last != Some((trial, attempt, step.wrapping_sub(1))) {
                warn!(
                    trial,
                    attempt,
                    step,
                    "{} of a grasp this driver did not make (restarted since): lost",
                    mode.label()
                );
                return no_grasp(HandStatus::Lost);
            }
            world.reseed(stream);
        } else {
            world.reset(stream);
        }
        let mut contacts = ([FingerContact::default(); FINGERS], 0);
        let mut reactions = [None; FINGERS];
        let wrist = to_isometry(&cmd.wrist);
        let force = if cmd.holding_force > 0.0 {
            cmd.holding_force
        } else {
            world.config.hold.holding_force
        };
        let mut displacement = 0.0;
        let mut refusal = None;
        let mut refuse = |cause, reason: &str| {
            refusal = Some((cause, reason.to_owned()));
            infeasible(cmd, reason)
        };
        let mut loads = HoldLoads::default();
        let status = match mode {
            HandMode::Move => match world.place(&wrist, &cmd.joint_targets) {
                Ok(()) => HandStatus::Done,
                Err(e) => refuse(e.cause, &e.reason),
            },
            HandMode::CloseGuarded => {
                let mut frame: Box<shared_types::TactileFrame> = bytemuck::zeroed_box();
                match world.close_guarded(&wrist, &cmd.joint_targets, &mut frame, reflex) {
                    Ok(out) => {
                        contacts = (out.contacts, out.contacts_seq);
                        reactions = out.reactions;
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
                    Err(e) => refuse(e.cause, &e.reason),
                }
            }
            HandMode::Squeeze => {
                loads = world.squeeze(force);
                HandStatus::Done
            }
            HandMode::Lift | HandMode::Shake => {
                let out = if mode == HandMode::Lift {
                    world.lift()
                } else {
                    world.shake()
                };
                displacement = out.displacement;
                loads = out.loads;
                info!(
                    attempt = cmd.header.attempt,
                    held = out.held,
                    "{}: object moved {:.1} mm in the hand, the palm {:.1} mm off its path",
                    mode.label(),
                    out.displacement * 1e3,
                    out.loads.tracking * 1e3
                );
                match (&out.cut_short, out.held) {
                    (Some(reason), _) => refuse(Cause::ArmPath, reason),
                    (None, true) => HandStatus::Done,
                    (None, false) => HandStatus::Dropped,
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
            contacts: contacts.0,
            contacts_seq: contacts.1,
            loads,
            reactions,
            refusal,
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
