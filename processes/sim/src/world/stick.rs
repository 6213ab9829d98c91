//! Sticking pads. rapier solves friction at the velocity level only: a contact that should
//! stick keeps whatever slip the solver leaves unconverged each step, with nothing that
//! remembers where the object was, so a held object creeps out of the hand (about a
//! millimetre a second at rest, 5 mm per shake cycle, whatever its mass or friction).
//! Each pad touching the object keeps an anchor, the object's pose relative to the pad when
//! the contact began; a contact-modification hook gives every solver contact of that pad a
//! target tangential velocity that carries the object back to its anchor. Friction then
//! corrects position as well as velocity, still within rapier's own Coulomb cone, so the
//! capacity is unchanged: a contact that needs more than mu x normal force slides, and once
//! the object has slid the slip distance from its anchor, the anchor moves to where it is.

use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::*;

use super::SimWorld;
use super::contacts::StepLoad;

/// Where each pad holds the object, read by the contact hook during a step.
pub(super) struct StickHook {
    object: ColliderHandle,
    pads: [(ColliderHandle, Option<Pose>); 6],
    rate: f32,
    max_speed: f32,
}

/// The object's material point that is at `point` now, where it sat at the anchor, minus
/// where it is: how far the contact has slid, in the world frame.
fn drift(link: &Pose, object: &Pose, anchor: &Pose, point: Vector) -> Vector {
    let in_link = link.inverse_transform_point(point);
    let relative = link.inv_mul(object);
    let was = anchor.transform_point(relative.inverse_transform_point(in_link));
    link.transform_vector(was - in_link)
}

impl PhysicsHooks for StickHook {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let (object_first, pad) = if context.collider1 == self.object {
            (true, context.collider2)
        } else if context.collider2 == self.object {
            (false, context.collider1)
        } else {
            return;
        };
        let Some(anchor) = self
            .pads
            .iter()
            .find(|(handle, _)| *handle == pad)
            .and_then(|(_, anchor)| anchor.as_ref())
        else {
            return;
        };
        let (Some(link), Some(object)) = (
            context.colliders[pad].parent(),
            context.colliders[self.object].parent(),
        ) else {
            return;
        };
        let link = *context.bodies[link].position();
        let object = *context.bodies[object].position();
        let Some(rigid) = context.rigid_mut() else {
            return;
        };
        let n = *rigid.normal;
        for contact in rigid.solver_contacts.iter_mut() {
            let point = (contact.anchor1 + contact.anchor2) * 0.5;
            let d = drift(&link, &object, anchor, point);
            let tangential = d - n * d.dot(n);
            let speed = (tangential.length() * self.rate).min(self.max_speed);
            // The object's surface should move towards its anchor relative to the pad; the
            // solver drives (body 1 - body 2) towards minus the tangent velocity.
            let towards = tangential.normalize_or_zero() * speed;
            contact.tangent_velocity = if object_first { -towards } else { towards };
        }
    }
}

impl SimWorld {
    /// Anchors each pad that touches the object where the object sits now, keeps the anchor
    /// of a pad that still sticks, moves the anchor of one that slid the slip distance, and
    /// drops it when the pad lets go; then the hook for the next step (none when sticking is
    /// off) and, per pad, whether its anchor was set this step.
    pub(super) fn update_anchors(
        &mut self,
        loads: &[StepLoad; 6],
    ) -> (Option<StickHook>, [bool; 6]) {
        let stick = self.config.physics.stick;
        if stick.rate_hz <= 0.0 {
            return (None, [true; 6]);
        }
        let mut fresh = [false; 6];
        // A twist slides the patch's rim, not its centre: the rim is the torsion's radius
        // (torsion_m is friction x patch radius) from the load point.
        let rim = self.config.physics.torsion_m / self.pad_friction().max(1e-6) as f32;
        let object = *self.physics.bodies[self.object_body].position();
        for (pad, load) in loads.iter().enumerate() {
            let collider = self.hand.link_colliders[pad];
            let Some(link) = self.physics.colliders[collider].parent() else {
                continue;
            };
            let link = *self.physics.bodies[link].position();
            let now = link.inv_mul(&object);
            let anchor = &mut self.anchors[pad];
            *anchor = match *anchor {
                _ if !load.touches() => None,
                None => {
                    fresh[pad] = true;
                    Some(now)
                }
                Some(held) => {
                    let point = Vector::new(
                        load.point.x as f32,
                        load.point.y as f32,
                        load.point.z as f32,
                    );
                    let slid = drift(&link, &object, &held, point).length();
                    let turned = held.rotation.angle_between(now.rotation);
                    fresh[pad] = slid.max(turned * rim) > stick.slip_distance;
                    Some(if fresh[pad] { now } else { held })
                }
            };
        }
        let hook = StickHook {
            object: self.object_collider,
            pads: std::array::from_fn(|pad| (self.hand.link_colliders[pad], self.anchors[pad])),
            rate: stick.rate_hz,
            max_speed: stick.max_speed,
        };
        (Some(hook), fresh)
    }
}
