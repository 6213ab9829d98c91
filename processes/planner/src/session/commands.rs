//! The hand commands the planner sends: the guarded close of a grasp, and the squeeze, lift
//! and shake of a hold test.

use glance_kinematics::HandTarget;
use glance_kinematics::pose::from_isometry;
use shared_types::{HandCommand, HandMode};

/// The step number of an exploring attempt's one command (its guarded close).
pub const EXPLORING_STEP: u32 = 1;

/// The guarded close of a grasp target, as command `step` of its attempt.
pub fn close_command(trial: u32, attempt: u32, step: u32, target: &HandTarget) -> HandCommand {
    let mut command = hand_command(trial, attempt, step, HandMode::CloseGuarded);
    command.wrist = from_isometry(&target.wrist);
    command.joint_targets = target.solution.joints;
    command
}

/// A command of `mode` for an attempt; the wrist and joints are the caller's to set (the
/// squeeze, lift and shake act on the grasp in place).
pub fn hand_command(trial: u32, attempt: u32, step: u32, mode: HandMode) -> HandCommand {
    let mut command: HandCommand = bytemuck::Zeroable::zeroed();
    command.header.trial = trial;
    command.header.attempt = attempt;
    command.step = step;
    command.wrist = shared_types::Pose::IDENTITY;
    command.mode = mode.as_u32();
    command
}
