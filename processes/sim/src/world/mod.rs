//! The simulated scene: a table, one object held in place (or free for lift and shake), the
//! hand, and the sensor noise generator.

pub mod camera;
pub mod contacts;
pub mod grasp;
pub mod motion;
mod stick;
pub mod taxels;
mod torsion;

use glance_kinematics::hand::{PALM_HALF_DEPTH, PALM_RADIUS};
use glance_kinematics::{ArmAngles, ArmModel, Finger, HandModel, JointAngles};
use nalgebra::{Isometry3, Translation3, UnitQuaternion};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rapier3d::math::{Pose, Rotation, Vector};
use rapier3d::prelude::*;

use glance_runtime::refusal_log::Cause;

use crate::arm::SimArm;
use crate::config::{Mount, SimConfig};
use crate::convert::{to_isometry, to_pose};
use crate::error::SimError;
use crate::groups::{OBJECT_GROUP, RAY_GROUP, TABLE_GROUP};
use crate::hand::{Carrier, SimHand};
use crate::objects::ObjectModel;

/// Where the hand waits between attempts: far above the table, out of the camera's view.
pub fn park_pose() -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::new(0.0, 0.0, 1.5), UnitQuaternion::identity())
}

/// The arm's ready configuration, radians.
pub fn ready(config: &SimConfig) -> ArmAngles {
    config.arm.ready_deg.map(f64::to_radians)
}

/// Why a hand pose was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Infeasible {
    /// Why, in a word.
    pub cause: Cause,
    /// Why.
    pub reason: String,
}

/// The world and everything in it.
pub struct SimWorld {
    /// Its settings.
    pub config: SimConfig,
    /// The rapier world.
    pub physics: PhysicsWorld,
    /// The hand.
    pub hand: SimHand,
    /// The arm carrying it (`mount = "iiwa"`), or none for the floating hand.
    pub arm: Option<SimArm>,
    /// The object.
    pub object: ObjectModel,
    /// The object's body.
    pub object_body: RigidBodyHandle,
    /// Its convex collider (the physics).
    pub object_collider: ColliderHandle,
    /// Its exact mesh collider (camera rays).
    pub object_mesh_collider: ColliderHandle,
    /// The table's collider (the camera sees it too).
    pub table_collider: ColliderHandle,
    object_home: Pose,
    /// Sensor noise of the trial.
    pub rng: ChaCha8Rng,
    /// The trial's noise seed; each command draws from its own stream of it.
    seed: u64,
    /// The scene as built, before any command.
    start: SceneState,
    /// Whether the process is stopping: long loops look at it every physics step.
    stop: fn() -> bool,
    /// Physics steps since the world was built (for speed figures).
    steps: u32,
    /// The torsional friction joint of each pad with the object, once it touched.
    torsion_joints: [Option<ImpulseJointHandle>; 6],
    /// Where each sticking pad holds the object: the object's pose in the pad's link frame.
    anchors: [Option<Pose>; 6],
    /// The farthest the palm strayed from its planned path in the last motion, metres.
    tracking: f64,
    /// The arm configuration the self-motion of every motion after a close is pulled
    /// towards: the grasp's, so the lift's and the shake's paths share one reference. A
    /// reference taken afresh at each motion's start breaks the balance the last motion
    /// ended in (the pull back to its start against a limit margin's push) and the first
    /// step jumps: 0.07 rad of joint 3 at a shake's start, the palm 14 mm off its path.
    path_home: Option<ArmAngles>,
}

/// Everything of a [`PhysicsWorld`] that a step changes (the pipelines are workspaces).
#[derive(Clone)]
struct SceneState {
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
}

impl SceneState {
    fn of(w: &PhysicsWorld) -> Self {
        Self {
            islands: w.islands.clone(),
            broad_phase: w.broad_phase.clone(),
            narrow_phase: w.narrow_phase.clone(),
            bodies: w.bodies.clone(),
            colliders: w.colliders.clone(),
            impulse_joints: w.impulse_joints.clone(),
            multibody_joints: w.multibody_joints.clone(),
        }
    }

    fn restore(&self, w: &mut PhysicsWorld) {
        let s = self.clone();
        w.islands = s.islands;
        w.broad_phase = s.broad_phase;
        w.narrow_phase = s.narrow_phase;
        w.bodies = s.bodies;
        w.colliders = s.colliders;
        w.impulse_joints = s.impulse_joints;
        w.multibody_joints = s.multibody_joints;
        w.physics_pipeline = PhysicsPipeline::new();
        w.collision_pipeline = CollisionPipeline::new();
        w.ccd_solver = CCDSolver::new();
    }
}

impl SimWorld {
    /// Builds the scene for `object`; `seed` (the trial's) is mixed with the config's seed.
    /// With `mount = "iiwa"` the hand is on the shipped iiwa.
    pub fn new(
        config: SimConfig,
        hand_model: HandModel,
        object: ObjectModel,
        seed: u64,
    ) -> Result<Self, SimError> {
        Self::with_arm(config, hand_model, None, object, seed)
    }

    /// As [`SimWorld::new`], with `mount = "iiwa"` on `arm` (none: the shipped iiwa).
    pub fn with_arm(
        config: SimConfig,
        hand_model: HandModel,
        arm: Option<ArmModel>,
        object: ObjectModel,
        seed: u64,
    ) -> Result<Self, SimError> {
        config.check()?;
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vector::new(0.0, 0.0, -shared_types::STANDARD_GRAVITY as f32);
        let p = &mut physics.integration_parameters;
        p.dt = config.physics.dt;
        p.num_solver_iterations = config.physics.solver_iterations;
        p.num_internal_pgs_iterations = config.physics.pgs_iterations;
        p.contact_softness.natural_frequency = config.physics.contact_frequency_hz;
        // Grasp scale: 0.1 m, so slop and prediction distances stay sub-millimetre.
        p.length_unit = 0.1;
        // Recycled or clustered manifolds would hide the real touch points the pads need.
        p.contact_recycling = false;
        p.contact_clustering = false;
        let friction = config.physics.friction;
        let (_, table_collider) = physics.insert(
            RigidBodyBuilder::fixed().translation(Vector::new(0.0, 0.0, -0.02)),
            ColliderBuilder::cuboid(0.5, 0.5, 0.02)
                .friction(friction)
                .friction_combine_rule(CoefficientCombineRule::Average)
                .collision_groups(InteractionGroups::new(
                    TABLE_GROUP,
                    Group::ALL,
                    InteractionTestMode::And,
                )),
        );
        let object_home = Pose::IDENTITY;
        let (object_body, object_collider) = physics.insert(
            RigidBodyBuilder::fixed().pose(object_home),
            ColliderBuilder::new(object.body_shape()?)
                .mass(object.mass_kg)
                .friction(friction)
                .friction_combine_rule(CoefficientCombineRule::Average)
                .collision_groups(InteractionGroups::new(
                    OBJECT_GROUP,
                    Group::ALL,
                    InteractionTestMode::And,
                )),
        );
        let object_mesh_collider = physics.insert_collider(
            ColliderBuilder::new(object.trimesh()?)
                .density(0.0)
                .sensor(true)
                .collision_groups(InteractionGroups::new(
                    RAY_GROUP,
                    Group::NONE,
                    InteractionTestMode::And,
                )),
            Some(object_body),
        );
        let q = [0.0; 7];
        let gains = (config.closing.stiffness, config.closing.damping);
        let arm = match config.mount {
            Mount::Floating => None,
            Mount::Iiwa => {
                let model = match arm {
                    Some(model) => model,
                    None => ArmModel::iiwa7()?,
                };
                let ready = ready(&config);
                Some(SimArm::build(
                    &mut physics,
                    model,
                    &ready,
                    friction,
                    config.arm,
                ))
            }
        };
        let (carrier, palm) = match &arm {
            None => (Carrier::Floating, park_pose()),
            Some(arm) => (
                Carrier::Flange {
                    body: arm.flange(),
                    tool: arm.model.tool,
                },
                arm.model.palm(&ready(&config)),
            ),
        };
        let hand = SimHand::build(
            &mut physics,
            hand_model,
            carrier,
            &palm,
            &q,
            friction,
            gains,
        );
        let seed = config.seed ^ seed.wrapping_mul(0x9E37_79B9_7F4A_7C15);
        let rng = ChaCha8Rng::seed_from_u64(seed);
        // Fill the broad phase, so rays and shape queries see the scene before the first step.
        physics.detect_collisions(&(), &());
        let start = SceneState::of(&physics);
        Ok(Self {
            config,
            physics,
            hand,
            arm,
            object,
            object_body,
            object_collider,
            object_mesh_collider,
            table_collider,
            object_home,
            rng,
            seed,
            start,
            stop: || false,
            steps: 0,
            torsion_joints: [None; 6],
            anchors: [None; 6],
            tracking: 0.0,
            path_home: None,
        })
    }

    /// Long loops (squeeze, lift, shake) end early once `stop` returns true.
    pub fn with_stop(mut self, stop: fn() -> bool) -> Self {
        self.stop = stop;
        self
    }

    /// Whether the process is stopping.
    pub fn stopping(&self) -> bool {
        (self.stop)()
    }

    /// Puts the scene back as it was built and draws the noise of `stream` (one per command):
    /// a close then depends on its command alone, not on the closes before it, nor on
    /// whether this process made them (a restarted driver answers the same).
    pub fn reset(&mut self, stream: u64) {
        self.start.restore(&mut self.physics);
        self.clear_torsion();
        self.anchors = [None; 6];
        self.path_home = None;
        self.reseed(stream);
    }

    /// Draws the noise of `stream` from here on, leaving the scene as it is (steps that act
    /// on the grasp in place).
    pub fn reseed(&mut self, stream: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(self.seed);
        self.rng.set_stream(stream);
    }

    /// One physics step.
    pub fn step(&mut self) {
        let loads = self.pad_loads();
        let (hook, fresh) = self.update_anchors(&loads);
        self.update_torsion(&loads, &fresh);
        match hook {
            Some(hook) => self.physics.step_with_events(&hook, &()),
            None => self.physics.step(),
        }
        self.steps += 1;
    }

    /// Physics steps since the world was built.
    pub fn steps_taken(&self) -> u32 {
        self.steps
    }

    /// Holds the object at its place on the table (exploration) or frees it (lift, shake).
    pub fn set_object_held(&mut self, held: bool) {
        let body = &mut self.physics.bodies[self.object_body];
        let kind = if held {
            RigidBodyType::Fixed
        } else {
            RigidBodyType::Dynamic
        };
        body.set_body_type(kind, true);
        if held {
            body.set_position(self.object_home, true);
            body.set_linvel(Vector::ZERO, true);
            body.set_angvel(Vector::ZERO, true);
        }
    }

    /// The friction coefficient of a pad on the object, as the solver combines the two
    /// (rapier's average rule, set on every collider).
    pub fn pad_friction(&self) -> f64 {
        let pad = self.physics.colliders[self.hand.link_colliders[0]].friction();
        let object = self.physics.colliders[self.object_collider].friction();
        f64::from((pad + object) / 2.0)
    }

    /// The object's pose in the world.
    pub fn object_pose(&self) -> Isometry3<f64> {
        to_isometry(self.physics.bodies[self.object_body].position())
    }

    /// What `shape` at `pose` would be inside of: the table or the object (at its place on
    /// the table).
    fn obstacle_at(&self, pose: &Pose, shape: &dyn Shape) -> Option<&'static str> {
        let obstacles = [
            (
                "the table",
                self.table_collider,
                *self.physics.colliders[self.table_collider].position(),
            ),
            ("the object", self.object_collider, self.object_home),
        ];
        obstacles.iter().find_map(|(name, handle, at)| {
            let other = self.physics.colliders[*handle].shape();
            rapier3d::parry::query::intersection_test(pose, shape, at, other)
                .is_ok_and(|hit| hit.intersecting)
                .then_some(*name)
        })
    }

    /// Refuses an arm configuration with a link inside the table or the object; `when` says
    /// where on its way the arm would be.
    pub fn check_arm(&self, q: &ArmAngles, when: &str) -> Result<(), Infeasible> {
        let Some(arm) = &self.arm else {
            return Ok(());
        };
        let frames = arm.model.frames(q);
        for &(segment, handle) in &arm.colliders {
            let collider = &self.physics.colliders[handle];
            let local = collider.position_wrt_parent().copied().unwrap_or_default();
            let pose = to_pose(&frames[segment]) * local;
            if let Some(what) = self.obstacle_at(&pose, collider.shape()) {
                return Err(Infeasible {
                    cause: Cause::ArmCollision,
                    reason: format!("the arm's link {segment} would be inside {what} {when}"),
                });
            }
        }
        Ok(())
    }

    /// Refuses a hand pose whose palm or links would start inside the table or the object
    /// (at its place on the table, where every placement puts it).
    pub fn check_feasible(
        &self,
        wrist: &Isometry3<f64>,
        q: &JointAngles,
    ) -> Result<(), Infeasible> {
        let lying = Rotation::from_rotation_x(std::f32::consts::FRAC_PI_2);
        let inside = |pose: &Pose, shape: &dyn Shape| self.obstacle_at(pose, shape);
        let palm = Cylinder::new(PALM_HALF_DEPTH as f32, PALM_RADIUS as f32);
        let palm_pose = to_pose(wrist)
            * Pose::from_parts(Vector::new(0.0, 0.0, -PALM_HALF_DEPTH as f32), lying);
        if let Some(what) = inside(&palm_pose, &palm) {
            return Err(Infeasible {
                cause: Cause::Hand,
                reason: format!("the palm would be inside {what}"),
            });
        }
        let model = &self.hand.model;
        for f in Finger::ALL {
            let (p, d) = f.flexion_joints();
            let chain = model.chain(f);
            let frames = chain.frames(q[0], q[p], q[d]);
            for (name, frame, length) in [
                ("proximal", frames.proximal, chain.proximal_length),
                ("distal", frames.distal, chain.distal_length),
            ] {
                let half = (length / 2.0) as f32;
                let shape = Cylinder::new(half, glance_kinematics::pad::LINK_RADIUS as f32);
                let pose = to_pose(&(wrist * frame))
                    * Pose::from_parts(Vector::new(0.0, 0.0, half), lying);
                if let Some(what) = inside(&pose, &shape) {
                    return Err(Infeasible {
                        cause: Cause::Hand,
                        reason: format!("the {} {name} link would start inside {what}", f.name()),
                    });
                }
            }
        }
        Ok(())
    }
}
