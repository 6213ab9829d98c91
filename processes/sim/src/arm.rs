//! The arm in rapier (`mount = "iiwa"`): a multibody rooted at the fixed base, one link per
//! joint with the URDF's mass properties and collision shapes, each joint a position servo
//! limited to the joint's torque, its targets limited to the joint's speed. The links carry no
//! weight of their own: the arm's controller compensates its own gravity, as the iiwa's does,
//! so what the servos fight is the hand, the object and the motion.

use glance_kinematics::arm::{ARM_JOINTS, LinkShape, Segment};
use glance_kinematics::{ArmAngles, ArmModel, IkSettings, Unreachable};
use nalgebra::Isometry3;
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::*;

use crate::config::ArmConfig;
use crate::convert::{to_isometry, to_pose};
use crate::groups::{OBJECT_GROUP, TABLE_GROUP};
use crate::hand::revolute_joint;

/// Collision group of the arm's links: they meet the table and the object, not the hand they
/// carry nor each other (neighbours overlap at the joints).
pub const ARM_GROUP: Group = Group::GROUP_5;

/// Handles of the arm's bodies and joints, and its servo settings.
#[derive(Debug, Clone)]
pub struct SimArm {
    /// The kinematic model.
    pub model: ArmModel,
    /// The fixed base body (segment 0).
    pub base: RigidBodyHandle,
    /// Segments 1 to 7: the link each joint turns.
    pub links: [RigidBodyHandle; ARM_JOINTS],
    joints: [MultibodyJointHandle; ARM_JOINTS],
    /// Every arm collider with its segment.
    pub colliders: Vec<(usize, ColliderHandle)>,
    config: ArmConfig,
}

fn collider(shape: &LinkShape, at: &Isometry3<f64>, friction: f32) -> ColliderBuilder {
    let builder = match *shape {
        LinkShape::Cylinder { radius, length } => {
            // rapier's cylinders lie along y; the URDF's along z.
            let along_z = Pose::from_parts(
                Vector::ZERO,
                Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2),
            );
            return ColliderBuilder::cylinder((length / 2.0) as f32, radius as f32)
                .position(to_pose(at) * along_z)
                .density(0.0)
                .friction(friction)
                .collision_groups(groups());
        }
        LinkShape::Cuboid { size } => ColliderBuilder::cuboid(
            (size[0] / 2.0) as f32,
            (size[1] / 2.0) as f32,
            (size[2] / 2.0) as f32,
        ),
        LinkShape::Sphere { radius } => ColliderBuilder::ball(radius as f32),
    };
    builder
        .position(to_pose(at))
        .density(0.0)
        .friction(friction)
        .collision_groups(groups())
}

fn groups() -> InteractionGroups {
    InteractionGroups::new(
        ARM_GROUP,
        TABLE_GROUP | OBJECT_GROUP,
        InteractionTestMode::And,
    )
}

fn mass_properties(segment: &Segment) -> MassProperties {
    let c = segment.com;
    let i = segment.inertia.map(|v| v as f32);
    MassProperties::with_inertia_matrix(
        Vector::new(c.x as f32, c.y as f32, c.z as f32),
        segment.mass.max(1e-3) as f32,
        rapier3d::math::Matrix::from_cols_array(&[
            i[(0, 0)],
            i[(1, 0)],
            i[(2, 0)],
            i[(0, 1)],
            i[(1, 1)],
            i[(2, 1)],
            i[(0, 2)],
            i[(1, 2)],
            i[(2, 2)],
        ]),
    )
}

impl SimArm {
    /// Builds the arm at configuration `q`, its servos holding it there.
    pub fn build(
        world: &mut PhysicsWorld,
        model: ArmModel,
        q: &ArmAngles,
        friction: f32,
        config: ArmConfig,
    ) -> Self {
        let frames = model.frames(q);
        let base = world.insert_body(RigidBodyBuilder::fixed().pose(to_pose(&model.base)));
        let mut colliders = Vec::new();
        let mut attach = |world: &mut PhysicsWorld, index: usize, body| {
            for (at, shape) in &model.segments[index].shapes {
                let handle = world.insert_collider(collider(shape, at, friction), Some(body));
                colliders.push((index, handle));
            }
        };
        attach(world, 0, base);
        let mut parent = base;
        let mut links = [base; ARM_JOINTS];
        let mut joints = Vec::with_capacity(ARM_JOINTS);
        for (i, joint) in model.joints.iter().enumerate() {
            let body = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .pose(to_pose(&frames[i + 1]))
                    .gravity_scale(0.0)
                    .additional_mass_properties(mass_properties(&model.segments[i + 1]))
                    .can_sleep(false),
            );
            attach(world, i + 1, body);
            let r = &joint.revolute;
            let handle = world
                .insert_multibody_joint(
                    parent,
                    body,
                    revolute_joint(&r.origin, &r.axis, [r.lower, r.upper]),
                )
                .expect("a new link joins the arm's multibody");
            joints.push(handle);
            links[i] = body;
            parent = body;
        }
        let arm = Self {
            model,
            base,
            links,
            joints: joints.try_into().expect("7 joints"),
            colliders,
            config,
        };
        arm.teleport(world, q);
        arm
    }

    /// The link the hand is mounted on.
    pub fn flange(&self) -> RigidBodyHandle {
        self.links[ARM_JOINTS - 1]
    }

    /// Puts the arm at `q`, at rest, its servos holding `q`.
    pub fn teleport(&self, world: &mut PhysicsWorld, q: &ArmAngles) {
        let (mb, _) = world
            .multibody_joints
            .get_mut(self.joints[0])
            .expect("the arm's multibody exists");
        let mut disp = vec![0.0; mb.ndofs()];
        for (handle, &target) in self.joints.iter().zip(q) {
            let link = mb
                .links()
                .find(|l| l.rigid_body_handle().0 == handle.0)
                .expect("each joint has a link");
            disp[link.assembly_id()] = target as f32 - link.joint().coords()[3];
        }
        mb.apply_displacements(&disp);
        mb.generalized_velocity_mut().fill(0.0);
        mb.forward_kinematics(&world.bodies, true);
        mb.update_rigid_bodies(&mut world.bodies, true);
        for &body in &self.links {
            let rb = &mut world.bodies[body];
            rb.set_linvel(Vector::ZERO, true);
            rb.set_angvel(Vector::ZERO, true);
        }
        self.set_targets(world, q, &[0.0; ARM_JOINTS]);
    }

    /// Servos every joint to `q` moving at `velocity` (rad/s), with its torque limit.
    pub fn set_targets(&self, world: &mut PhysicsWorld, q: &ArmAngles, velocity: &ArmAngles) {
        let c = &self.config;
        for ((handle, joint), (&target, &speed)) in self
            .joints
            .iter()
            .zip(&self.model.joints)
            .zip(q.iter().zip(velocity))
        {
            // Gains in proportion to the joint's torque: the big joints move the big inertias.
            let effort = joint.revolute.effort as f32;
            if let Some((mb, link)) = world.multibody_joints.get_mut(*handle)
                && let Some(link) = mb.link_mut(link)
            {
                link.joint
                    .data
                    .set_motor(
                        JointAxis::AngX,
                        target as f32,
                        speed as f32,
                        c.stiffness_per_nm * effort,
                        c.damping_per_nm * effort,
                    )
                    .set_motor_max_force(JointAxis::AngX, effort);
            }
        }
    }

    /// The joint angles now.
    pub fn joint_angles(&self, world: &PhysicsWorld) -> ArmAngles {
        self.per_joint(world, |joint| joint.coords()[3])
    }

    /// The angles the servos hold the joints to.
    pub fn targets(&self, world: &PhysicsWorld) -> ArmAngles {
        self.per_joint(world, |joint| {
            joint.data.motors[JointAxis::AngX as usize].target_pos
        })
    }

    /// `read` of each joint's multibody joint.
    fn per_joint(&self, world: &PhysicsWorld, read: impl Fn(&MultibodyJoint) -> f32) -> ArmAngles {
        let mut q = [0.0; ARM_JOINTS];
        for (angle, handle) in q.iter_mut().zip(&self.joints) {
            if let Some((mb, link)) = world.multibody_joints.get(*handle)
                && let Some(link) = mb.link(link)
            {
                *angle = f64::from(read(link.joint()));
            }
        }
        q
    }

    /// Where the palm is, from the flange body (what the servos achieved).
    pub fn palm_pose(&self, world: &PhysicsWorld) -> Isometry3<f64> {
        to_isometry(world.bodies[self.flange()].position()) * self.model.tool
    }

    /// The arm's configuration for palm pose `palm`, near `from`.
    pub fn solve(&self, palm: &Isometry3<f64>, from: &ArmAngles) -> Result<ArmAngles, Unreachable> {
        self.model
            .solve(palm, from, &IkSettings::default())
            .map(|s| s.joints)
    }

    /// The next configuration of a continuous path: the one reached from `from` alone, never
    /// a restart's (another branch of the arm's solutions), its self-motion pulled towards
    /// `reference` (the path's start), so the joints do not drift along it into a limit.
    pub fn track(
        &self,
        palm: &Isometry3<f64>,
        from: &ArmAngles,
        reference: &ArmAngles,
    ) -> Result<ArmAngles, Unreachable> {
        let settings = IkSettings {
            restarts: 0,
            ..IkSettings::default()
        };
        self.model
            .solve_from(palm, from, reference, &settings)
            .map(|s| s.joints)
    }

    /// The next servo targets towards `goal` from the last targets `last`, each joint at most
    /// its speed limit for one step of `dt` seconds: (targets, velocities).
    pub fn step_towards(
        &self,
        last: &ArmAngles,
        goal: &ArmAngles,
        dt: f64,
    ) -> (ArmAngles, ArmAngles) {
        let mut q = *last;
        let mut v = [0.0; ARM_JOINTS];
        for (i, joint) in self.model.joints.iter().enumerate() {
            let max = joint.velocity * dt;
            let step = (goal[i] - last[i]).clamp(-max, max);
            q[i] = last[i] + step;
            v[i] = step / dt;
        }
        (q, v)
    }

    /// The arm's settings.
    pub fn config(&self) -> &ArmConfig {
        &self.config
    }
}
