//! The SDH2 in rapier: a dynamic palm held by a fixed joint to what carries it (a kinematic
//! wrist, the free-floating hand, or the arm's flange), and the fingers as one multibody
//! rooted at the palm, each joint a position motor with the URDF's effort as force limit.
//! Finger links are cylinders of the pad radius along the link.

use glance_kinematics::hand::{PALM_HALF_DEPTH, PALM_RADIUS};
use glance_kinematics::pad::LINK_RADIUS;
use glance_kinematics::{Finger, HandModel, JointAngles};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::*;

use crate::convert::{to_isometry, to_pose};

/// Collision group of every hand collider.
pub const HAND_GROUP: Group = Group::GROUP_1;

const PALM_MASS: f32 = 1.03;
const PROXIMAL_MASS: f32 = 0.167;
const DISTAL_MASS: f32 = 0.093;
const BASE_MASS: f32 = 0.01;

/// One actuated joint of the multibody.
#[derive(Debug, Clone, Copy)]
struct Actuator {
    handle: MultibodyJointHandle,
    max_torque: f32,
}

/// Handles of the hand's bodies, colliders and joints.
#[derive(Debug, Clone)]
pub struct SimHand {
    /// The kinematic model.
    pub model: HandModel,
    /// The body carrying the palm: the kinematic wrist of the floating hand, or the arm's
    /// flange.
    pub wrist: RigidBodyHandle,
    /// Whether the wrist is the floating hand's kinematic body (moved by setting it).
    floating: bool,
    /// The palm body.
    pub palm: RigidBodyHandle,
    /// Link bodies per finger: (proximal, distal).
    pub links: [(RigidBodyHandle, RigidBodyHandle); 3],
    /// Link colliders in pad order: pad 2f proximal, 2f + 1 distal of finger f.
    pub link_colliders: [ColliderHandle; 6],
    /// The 7 actuated joints in `JointAngles` order, then finger 3's knuckle (the mimic).
    actuators: [Actuator; 8],
    /// Motor position gain (N m/rad) and damping (N m s/rad).
    gains: (f32, f32),
}

fn link_collider(length: f64, mass: f32, friction: f32) -> ColliderBuilder {
    let half = (length / 2.0) as f32;
    ColliderBuilder::cylinder(half, LINK_RADIUS as f32)
        .position(Pose::from_parts(
            Vector::new(0.0, 0.0, half),
            Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2),
        ))
        .mass(mass)
        .friction(friction)
        .friction_combine_rule(CoefficientCombineRule::Average)
        // The sticking pads' hook (world::stick) sets the contacts' tangent velocities.
        .active_hooks(ActiveHooks::MODIFY_SOLVER_CONTACTS)
        .collision_groups(InteractionGroups::new(
            HAND_GROUP,
            Group::ALL ^ HAND_GROUP,
            InteractionTestMode::And,
        ))
}

/// A joint frame whose x axis is `axis`: rapier's revolute motor turns about local x.
fn joint_frame(origin: &Isometry3<f64>, axis: &Vector3<f64>) -> (Pose, Pose) {
    let align = UnitQuaternion::rotation_between(&Vector3::x(), axis).unwrap_or_else(|| {
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::PI)
    });
    let frame2 = Isometry3::from_parts(Translation3::identity(), align);
    (to_pose(&(origin * frame2)), to_pose(&frame2))
}

/// A revolute multibody joint at `origin` in its parent, turning about `axis` within `limits`,
/// its motor force-based (the hand's and the arm's joints alike).
pub fn revolute_joint(
    origin: &Isometry3<f64>,
    axis: &Vector3<f64>,
    limits: [f64; 2],
) -> GenericJoint {
    let (frame1, frame2) = joint_frame(origin, axis);
    GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
        .local_frame1(frame1)
        .local_frame2(frame2)
        .limits(JointAxis::AngX, [limits[0] as f32, limits[1] as f32])
        .motor_model(JointAxis::AngX, MotorModel::ForceBased)
        .contacts_enabled(false)
        .build()
}

/// What carries the palm.
#[derive(Debug, Clone, Copy)]
pub enum Carrier {
    /// A kinematic wrist body, created with the hand: the free-floating hand.
    Floating,
    /// A body of the arm, the palm at `tool` in its frame.
    Flange {
        /// The arm's last link.
        body: RigidBodyHandle,
        /// The palm in that link's frame.
        tool: Isometry3<f64>,
    },
}

impl SimHand {
    /// Builds the hand with its palm at `wrist` and joints at `q`, carried by `carrier`.
    pub fn build(
        world: &mut PhysicsWorld,
        model: HandModel,
        carrier: Carrier,
        wrist: &Isometry3<f64>,
        q: &JointAngles,
        friction: f32,
        gains: (f32, f32),
    ) -> Self {
        let wrist_pose = to_pose(wrist);
        let (wrist_body, mount) = match carrier {
            Carrier::Floating => (
                world.insert_body(
                    RigidBodyBuilder::kinematic_velocity_based()
                        .pose(wrist_pose)
                        .can_sleep(false),
                ),
                FixedJointBuilder::new(),
            ),
            Carrier::Flange { body, tool } => {
                (body, FixedJointBuilder::new().local_frame1(to_pose(&tool)))
            }
        };
        let groups = InteractionGroups::new(
            HAND_GROUP,
            Group::ALL ^ HAND_GROUP,
            InteractionTestMode::And,
        );
        let (palm, palm_collider) = world.insert(
            RigidBodyBuilder::dynamic()
                .pose(wrist_pose)
                .can_sleep(false),
            ColliderBuilder::cylinder(PALM_HALF_DEPTH as f32, PALM_RADIUS as f32)
                .position(Pose::from_parts(
                    Vector::new(0.0, 0.0, -PALM_HALF_DEPTH as f32),
                    Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2),
                ))
                .mass(PALM_MASS)
                .friction(friction)
                .friction_combine_rule(CoefficientCombineRule::Average)
                .collision_groups(groups),
        );
        world.insert_impulse_joint(wrist_body, palm, mount);
        let mut link_colliders = [palm_collider; 6];
        let mut links = [(palm, palm); 3];
        let mut actuators = Vec::with_capacity(8);
        let (mut knuckle, mut mimic) = (None, None);
        for f in Finger::ALL {
            let chain = model.chain(f).clone();
            let frames = chain.frames(q[0], q[f.flexion_joints().0], q[f.flexion_joints().1]);
            let parent = if f == Finger::Thumb {
                palm
            } else {
                let base = world.insert_body(
                    RigidBodyBuilder::dynamic()
                        .pose(to_pose(&(wrist * frames.base)))
                        .additional_mass_properties(MassProperties::new(
                            Vector::ZERO,
                            BASE_MASS,
                            Vector::splat(1e-6),
                        ))
                        .can_sleep(false),
                );
                let (lo, hi) = (chain.mount.lower, chain.mount.upper);
                let joint = revolute_joint(&chain.mount.origin, &chain.mount.axis, [lo, hi]);
                let handle = world
                    .insert_multibody_joint(palm, base, joint)
                    .expect("a new link joins the palm's multibody");
                let actuator = Actuator {
                    handle,
                    max_torque: chain.mount.effort as f32,
                };
                if f == Finger::Finger1 {
                    knuckle = Some(actuator);
                } else {
                    mimic = Some(actuator);
                }
                base
            };
            // The thumb's fixed mount folds into its proximal joint frame.
            let proximal_origin = if f == Finger::Thumb {
                chain.mount.origin * chain.proximal.origin
            } else {
                chain.proximal.origin
            };
            let mut add_link = |parent,
                                origin: &Isometry3<f64>,
                                axis,
                                limits,
                                pose: Isometry3<f64>,
                                length,
                                mass,
                                effort| {
                let (body, collider) = world.insert(
                    RigidBodyBuilder::dynamic()
                        .pose(to_pose(&(wrist * pose)))
                        .can_sleep(false),
                    link_collider(length, mass, friction),
                );
                let handle = world
                    .insert_multibody_joint(parent, body, revolute_joint(origin, axis, limits))
                    .expect("a new link joins the palm's multibody");
                (
                    body,
                    collider,
                    Actuator {
                        handle,
                        max_torque: effort,
                    },
                )
            };
            let (proximal, pc, pa) = add_link(
                parent,
                &proximal_origin,
                &chain.proximal.axis,
                [chain.proximal.lower, chain.proximal.upper],
                frames.proximal,
                chain.proximal_length,
                PROXIMAL_MASS,
                chain.proximal.effort as f32,
            );
            let (distal, dc, da) = add_link(
                proximal,
                &chain.distal.origin,
                &chain.distal.axis,
                [chain.distal.lower, chain.distal.upper],
                frames.distal,
                chain.distal_length,
                DISTAL_MASS,
                chain.distal.effort as f32,
            );
            actuators.push(pa);
            actuators.push(da);
            links[f as usize] = (proximal, distal);
            link_colliders[2 * f as usize] = pc;
            link_colliders[2 * f as usize + 1] = dc;
        }
        // Order: knuckle, thumb p/d, finger1 p/d, finger3 p/d, then finger 3's knuckle.
        let mut ordered = vec![knuckle.expect("finger 1 has the knuckle")];
        ordered.extend(actuators);
        ordered.push(mimic.expect("finger 3 has a knuckle"));
        let mut hand = Self {
            model,
            wrist: wrist_body,
            floating: matches!(carrier, Carrier::Floating),
            palm,
            links,
            link_colliders,
            actuators: ordered.try_into().expect("8 actuators"),
            gains,
        };
        hand.teleport(world, wrist, q);
        hand
    }

    /// The joint coordinate and actuator of each of the 8 joints, with its target sign.
    fn joint_targets(q: &JointAngles) -> [f32; 8] {
        [
            q[0] as f32,
            q[1] as f32,
            q[2] as f32,
            q[3] as f32,
            q[4] as f32,
            q[5] as f32,
            q[6] as f32,
            -q[0] as f32,
        ]
    }

    /// Puts the hand at `wrist` with joints at `q`, at rest, motors holding `q` (on the arm,
    /// `wrist` is where the arm, put in place first, holds the palm).
    pub fn teleport(&mut self, world: &mut PhysicsWorld, wrist: &Isometry3<f64>, q: &JointAngles) {
        let pose = to_pose(wrist);
        let carried = self.floating.then_some(self.wrist);
        for body in carried.into_iter().chain([self.palm]) {
            let rb = &mut world.bodies[body];
            rb.set_position(pose, true);
            rb.set_linvel(Vector::ZERO, true);
            rb.set_angvel(Vector::ZERO, true);
        }
        let targets = Self::joint_targets(q);
        let (mb, _) = world
            .multibody_joints
            .get_mut(self.actuators[0].handle)
            .expect("the hand's multibody exists");
        let mut disp = vec![0.0; mb.ndofs()];
        for (a, &target) in self.actuators.iter().zip(&targets) {
            let id = a.handle.0;
            let link = mb
                .links()
                .find(|l| l.rigid_body_handle().0 == id)
                .expect("each actuator has a link");
            disp[link.assembly_id()] = target - link.joint().coords()[3];
        }
        mb.apply_displacements(&disp);
        mb.generalized_velocity_mut().fill(0.0);
        mb.forward_kinematics(&world.bodies, true);
        mb.update_rigid_bodies(&mut world.bodies, true);
        for body in self.links.iter().flat_map(|&(p, d)| [p, d]) {
            let rb = &mut world.bodies[body];
            rb.set_linvel(Vector::ZERO, true);
            rb.set_angvel(Vector::ZERO, true);
        }
        self.set_targets(world, q, 1.0);
    }

    /// Drives the joints towards `q` with the motor gains, the flexion joints with at most
    /// `torque_scale` of their effort limits (the knuckle always with all of it).
    pub fn set_targets(&self, world: &mut PhysicsWorld, q: &JointAngles, torque_scale: f32) {
        let mut limits = [torque_scale; 7];
        limits[0] = 1.0;
        self.drive(world, q, self.gains.0, &limits);
    }

    /// Drives the joints towards `q` with position gain `stiffness`, each of the 7 joints
    /// with at most `limits[j]` of its effort (finger 3's knuckle follows the knuckle's).
    fn drive(&self, world: &mut PhysicsWorld, q: &JointAngles, stiffness: f32, limits: &[f32; 7]) {
        let damping = self.gains.1;
        for (i, (a, target)) in self
            .actuators
            .iter()
            .zip(Self::joint_targets(q))
            .enumerate()
        {
            let scale = limits[if i == 7 { 0 } else { i }];
            if let Some((mb, link)) = world.multibody_joints.get_mut(a.handle)
                && let Some(link) = mb.link_mut(link)
            {
                link.joint
                    .data
                    .set_motor(JointAxis::AngX, target, 0.0, stiffness, damping)
                    .set_motor_max_force(JointAxis::AngX, a.max_torque * scale);
            }
        }
    }

    /// Holds the fingers where they are, pressing each distal pad's centre with `force`
    /// newtons when the distal link is parallel to the palm normal: each flexion joint's
    /// target lies its holding torque / `stiffness` past its angle, so the motor gives that
    /// torque at rest and resists being pushed with `stiffness` (N m/rad) up to its effort,
    /// a servo that does not saturate. The holding torques are J^T f of that posture: the
    /// force at half the distal link for the distal joint, at the proximal link plus half
    /// the distal one for the proximal joint.
    pub fn hold_at_pads(&self, world: &mut PhysicsWorld, force: f64, stiffness: f32) {
        let q = self.joint_angles(world);
        let mut targets = q;
        for f in Finger::ALL {
            let chain = self.model.chain(f);
            let (p, d) = f.flexion_joints();
            let half = chain.distal_length / 2.0;
            let torques = [
                (
                    p,
                    force * (chain.proximal_length + half),
                    chain.proximal.effort,
                ),
                (d, force * half, chain.distal.effort),
            ];
            for (joint, torque, effort) in torques {
                let torque = torque.min(effort);
                targets[joint] = q[joint] + torque / f64::from(stiffness);
            }
        }
        let targets = self.model.clamp(&targets);
        self.drive(world, &targets, stiffness, &[1.0; 7]);
    }

    /// Current angles of the 7 actuated joints.
    pub fn joint_angles(&self, world: &PhysicsWorld) -> JointAngles {
        let mut q = [0.0; 7];
        for (angle, a) in q.iter_mut().zip(&self.actuators) {
            if let Some((mb, link)) = world.multibody_joints.get(a.handle)
                && let Some(link) = mb.link(link)
            {
                *angle = f64::from(link.joint().coords()[3]);
            }
        }
        q
    }

    /// Palm pose in the world.
    pub fn palm_pose(&self, world: &PhysicsWorld) -> Isometry3<f64> {
        to_isometry(world.bodies[self.palm].position())
    }

    /// Pad poses in the world, from the simulated link bodies.
    pub fn pad_poses(&self, world: &PhysicsWorld) -> [Isometry3<f64>; 6] {
        std::array::from_fn(|pad| {
            let (p, d) = self.links[pad / 2];
            let body = if pad.is_multiple_of(2) { p } else { d };
            to_isometry(world.bodies[body].position()) * self.model.pad_in_link(pad)
        })
    }

    /// Finger `f`'s proximal and distal flexion joints in the world: a point on each axis and
    /// its unit direction (a link body's origin is its joint, the axis in the link's frame).
    pub fn flexion_axes(
        &self,
        world: &PhysicsWorld,
        f: Finger,
    ) -> [(Point3<f64>, Vector3<f64>); 2] {
        let chain = self.model.chain(f);
        let (p, d) = self.links[f as usize];
        [(p, chain.proximal.axis), (d, chain.distal.axis)].map(|(body, axis)| {
            let pose = to_isometry(world.bodies[body].position());
            (
                Point3::from(pose.translation.vector),
                pose.rotation * axis.into_inner(),
            )
        })
    }

    /// Fingertip poses in the world (orientation of the distal link).
    pub fn fingertips(&self, world: &PhysicsWorld) -> [Isometry3<f64>; 3] {
        Finger::ALL.map(|f| {
            let link = to_isometry(world.bodies[self.links[f as usize].1].position());
            link * Isometry3::from_parts(self.model.chain(f).tip, UnitQuaternion::identity())
        })
    }
}
