//! Soft-finger contacts: a rubber pad pressed on an object touches it over a patch, so it
//! resists the object turning about the contact normal up to a torsional friction torque
//! (torsion coefficient x normal force), as MuJoCo's condim 4 and PyBullet's spinning
//! friction do. rapier gives contacts with multibody links only per-point Coulomb friction,
//! so a point or line contact could not resist that turn at all. Each pad touching the
//! object gets a joint with free translations and free rotations whose motor about the
//! normal stops the relative turn, its torque limited to the torsional friction of the last
//! step's normal force. While the pad sticks (`stick`), the joint's frames stay where the
//! pad took the object and the motor is a spring back to that twist, so the twist does not
//! creep; with sticking off they follow the contact every step (velocity-level friction).

use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::*;

use super::SimWorld;
use super::contacts::StepLoad;

/// Damping of the twist motor, N m s/rad: large, so the friction sticks until its limit; its
/// stiffness is this times the stick rate, so the twist relaxes to the anchor at that rate.
const STICK_DAMPING: f32 = 1.0e3;

impl SimWorld {
    /// Sets each pad's torsional friction from its current contact with the object, before
    /// a step; a no-op when the torsion coefficient is 0 (hard fingers).
    pub(super) fn update_torsion(&mut self, loads: &[StepLoad; 6], fresh: &[bool; 6]) {
        let torsion = self.config.physics.torsion_m;
        if torsion <= 0.0 {
            return;
        }
        for (pad, load) in loads.iter().enumerate() {
            let collider = self.hand.link_colliders[pad];
            let limit = if load.touches() {
                torsion * load.normal as f32
            } else {
                0.0
            };
            let Some(link) = self.physics.colliders[collider].parent() else {
                continue;
            };
            let handle = match self.torsion_joints[pad] {
                Some(h) => h,
                None if limit > 0.0 => {
                    let joint = GenericJointBuilder::new(JointAxesMask::empty())
                        .contacts_enabled(true)
                        .motor_model(JointAxis::AngX, MotorModel::ForceBased)
                        .build();
                    let h = self
                        .physics
                        .insert_impulse_joint(link, self.object_body, joint);
                    self.torsion_joints[pad] = Some(h);
                    h
                }
                None => continue,
            };
            let n = Vector::new(
                load.normal_dir.x as f32,
                load.normal_dir.y as f32,
                load.normal_dir.z as f32,
            );
            let frame = if limit > 0.0 && fresh[pad] {
                let p = Vector::new(
                    load.point.x as f32,
                    load.point.y as f32,
                    load.point.z as f32,
                );
                Some(Pose::from_parts(
                    p,
                    Rotation::from_rotation_arc(Vector::X, n),
                ))
            } else {
                None
            };
            let link_pose = *self.physics.bodies[link].position();
            let object_pose = *self.physics.bodies[self.object_body].position();
            if let Some(joint) = self.physics.impulse_joints.get_mut(handle, true) {
                if let Some(frame) = frame {
                    joint
                        .data
                        .set_local_frame1(link_pose.inverse() * frame)
                        .set_local_frame2(object_pose.inverse() * frame);
                }
                joint
                    .data
                    .set_motor(
                        JointAxis::AngX,
                        0.0,
                        0.0,
                        STICK_DAMPING * self.config.physics.stick.rate_hz,
                        STICK_DAMPING,
                    )
                    .set_motor_max_force(JointAxis::AngX, limit);
            }
        }
    }

    /// Forgets the torsion joints (the scene they were in was restored without them).
    pub(super) fn clear_torsion(&mut self) {
        self.torsion_joints = [None; 6];
    }
}
