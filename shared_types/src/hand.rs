//! `hand/command` and `hand/state`: what the planner asks of the hand and what the hand reports.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::contacts::FingerContact;
use crate::error::{Checker, Field, ValidationError};
use crate::geometry::Pose;
use crate::header::Header;
use crate::hold::{HoldFields, HoldLoads};
use crate::payload::Payload;
use crate::{FINGERS, HAND_JOINTS};

checked_enum! {
    /// What the driver does with a command.
    pub enum HandMode {
        /// Move the wrist and joints to the targets.
        Move = 1 => "move",
        /// Close each finger until its first contact (the reflex loop).
        CloseGuarded = 2 => "close-guarded",
        /// Close with the holding force.
        Squeeze = 3 => "squeeze",
        /// Raise the wrist 20 cm with the object free.
        Lift = 4 => "lift",
        /// Rotate the wrist sinusoidally with the object free.
        Shake = 5 => "shake",
        /// Open the fingers.
        Open = 6 => "open",
    }
}

checked_enum! {
    /// The driver's view of the last command.
    pub enum HandStatus {
        /// No command yet.
        Idle = 1 => "idle",
        /// Executing the command.
        Moving = 2 => "moving",
        /// The command completed.
        Done = 3 => "done",
        /// Refused before execution (e.g. the palm would enter the table).
        Infeasible = 4 => "infeasible",
        /// A lift or shake lost the object.
        Dropped = 5 => "dropped",
        /// The driver failed to execute it.
        Fault = 6 => "fault",
        /// The step acts on a grasp this driver did not make (it restarted since the step
        /// before): the sender starts the sequence again from its close.
        Lost = 7 => "lost",
    }
}

/// A wrist pose, seven joint targets (radians) and a mode. `(header.trial, header.attempt,
/// step)` names the command: a driver that has executed it answers again with the reply it
/// recorded instead of executing it twice, so a sender may repeat a command whose reply it
/// did not see.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, ZeroCopySend)]
#[type_name("glance::HandCommand")]
pub struct HandCommand {
    /// The common header: request tag, trial, attempt, stage stamps.
    pub header: Header,
    /// The wrist pose to reach, world frame.
    pub wrist: Pose,
    /// Joint targets, radians, in the order of `glance_kinematics::JOINT_NAMES`.
    pub joint_targets: [f64; HAND_JOINTS],
    /// Holding force for squeeze, lift and shake, in newtons.
    pub holding_force: f64,
    /// [`HandMode`] as an integer.
    pub mode: u32,
    /// The command's place in its attempt, from 1 (close, squeeze, lift, shake of a hold test).
    pub step: u32,
}

impl Payload for HandCommand {
    const NAME: &'static str = "HandCommand";
    payload_header!();

    fn validate(&self) -> Result<(), ValidationError> {
        let check = Checker::new(Self::NAME);
        self.header.validate(Self::NAME)?;
        self.wrist.validate(
            &check,
            Field::new("wrist.position"),
            Field::new("wrist.orientation"),
        )?;
        check.finite(Field::new("joint_targets"), &self.joint_targets)?;
        check.range(
            Field::new("holding_force"),
            self.holding_force,
            0.0,
            f64::MAX,
        )?;
        check.enumeration::<HandMode>(Field::new("mode"), "hand mode", self.mode)?;
        Ok(())
    }
}

/// Joint angles, wrist and fingertip poses, and the status of the command it answers (same
/// trial, attempt and step). It carries the contact set the command ended on, so every
/// consumer scores and learns from exactly the contacts the driver acted on, whatever order
/// the topics are delivered in.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, ZeroCopySend)]
#[type_name("glance::HandState")]
pub struct HandState {
    /// The common header: request tag, trial, attempt, stage stamps.
    pub header: Header,
    /// Joint angles, radians.
    pub joints: [f64; HAND_JOINTS],
    /// The wrist pose, world frame.
    pub wrist: Pose,
    /// Fingertip poses, world frame.
    pub fingertips: [Pose; FINGERS],
    /// [`HandStatus`] as an integer.
    pub status: u32,
    /// The step of the command answered.
    pub step: u32,
    /// After a lift or shake: how far the object moved in the hand, metres (0 otherwise).
    pub object_displacement: f64,
    /// `header.seq` of the `tactile/contacts` set the command ended on (0: none, e.g. a
    /// refused close or a lift).
    pub contacts_seq: u64,
    /// That contact set: per finger whether it touches, where, the fingertip.
    pub contacts: [FingerContact; FINGERS],
    /// After a squeeze, lift or shake: what the fingers did to the object (zeros otherwise).
    pub loads: HoldLoads,
}

impl Payload for HandState {
    const NAME: &'static str = "HandState";
    payload_header!();

    fn validate(&self) -> Result<(), ValidationError> {
        let check = Checker::new(Self::NAME);
        self.header.validate(Self::NAME)?;
        check.finite(Field::new("joints"), &self.joints)?;
        self.wrist.validate(
            &check,
            Field::new("wrist.position"),
            Field::new("wrist.orientation"),
        )?;
        for (i, tip) in self.fingertips.iter().enumerate() {
            tip.validate(
                &check,
                Field::at("fingertips.position", i),
                Field::at("fingertips.orientation", i),
            )?;
        }
        check.enumeration::<HandStatus>(Field::new("status"), "hand status", self.status)?;
        check.range(
            Field::new("object_displacement"),
            self.object_displacement,
            0.0,
            f64::MAX,
        )?;
        for (i, c) in self.contacts.iter().enumerate() {
            c.validate(&check, i)?;
        }
        self.loads.validate(&check, &HoldFields::STATE)
    }
}
