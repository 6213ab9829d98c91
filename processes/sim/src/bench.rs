//! Canonical grasps whose outcome Coulomb friction predicts: a two-finger antipodal pinch of
//! a box and a three-finger tripod on an upright cylinder, for any mass, friction and
//! holding force. The physics is right when every case Coulomb says holds passes lift and
//! shake, and every case it says slips drops the object.

use glance_kinematics::{Finger, HandModel, JointAngles};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rapier3d::math::Vector;
use shared_types::{FINGERS, HoldLoads, TactileFrame};

use crate::config::SimConfig;
use crate::error::SimError;
use crate::mesh::Mesh;
use crate::objects::ObjectModel;
use crate::world::SimWorld;
use crate::world::grasp::{CloseOutcome, HoldOutcome, Reflex, parallel_grasp};

/// How the hand takes the object.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Grip {
    /// Fingers 1 and 3 face each other (knuckle at 90 degrees) on two faces of a 60 mm
    /// box; the thumb stays open.
    Pinch,
    /// All three fingers at 120 degrees (knuckle at 60 degrees) round a 70 mm cylinder.
    Tripod,
}

impl Grip {
    /// Both grips.
    pub const ALL: [Grip; 2] = [Grip::Pinch, Grip::Tripod];

    /// Its name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Grip::Pinch => "pinch",
            Grip::Tripod => "tripod",
        }
    }

    /// The fingers that touch.
    pub fn fingers(self) -> &'static [Finger] {
        match self {
            Grip::Pinch => &[Finger::Finger1, Finger::Finger3],
            Grip::Tripod => &Finger::ALL,
        }
    }
}

/// What Coulomb friction says of a case.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Friction capacity is at least twice the weight.
    Holds,
    /// Friction capacity is below the weight.
    Slips,
    /// In between: no claim.
    Marginal,
}

/// One canonical grasp.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    /// How the hand takes the object.
    pub grip: Grip,
    /// The object's mass, kilograms.
    pub mass_kg: f64,
    /// Friction coefficient of pads, object and table.
    pub friction: f32,
    /// Holding force per finger, newtons.
    pub holding_force: f64,
}

/// Half the pinched box's width and the tripod cylinder's radius, metres.
const HALF_WIDTH: f64 = 0.03;
const RADIUS: f64 = 0.035;
/// The object's height.
const HEIGHT: f64 = 0.15;
/// How far below the object's top the distal pads' centres touch it: the distal joints stay
/// above the top, so only the distal links touch, and the object hangs below the contacts.
const PAD_DEPTH: f64 = 0.02;
/// How far each distal link is planned inside the surface, so the close presses on it.
const SQUEEZE: f64 = 0.003;

/// What a case did.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseOutcome {
    /// The guarded close.
    pub close: CloseOutcome,
    /// The squeeze's loads (object still held in place).
    pub squeeze: HoldLoads,
    /// The lift.
    pub lift: HoldOutcome,
    /// The shake after it.
    pub shake: HoldOutcome,
    /// Physics steps the case took, close to shake.
    pub steps: u32,
    /// Wall time of the guarded close (the simulator's speed where it matters most).
    pub close_wall: std::time::Duration,
}

impl CaseOutcome {
    /// Whether the object survived lift and shake.
    pub fn held(&self) -> bool {
        self.lift.held && self.shake.held
    }
}

impl Case {
    /// The object's weight, newtons.
    pub fn weight(&self) -> f64 {
        self.mass_kg * shared_types::STANDARD_GRAVITY
    }

    /// Coulomb's friction capacity of the grasp: friction x holding force x fingers, newtons.
    pub fn capacity(&self) -> f64 {
        f64::from(self.friction) * self.holding_force * self.grip.fingers().len() as f64
    }

    /// What Coulomb says: holds at capacity >= 2 x weight, slips below the weight.
    pub fn verdict(&self) -> Verdict {
        let ratio = self.capacity() / self.weight();
        if ratio >= 2.0 {
            Verdict::Holds
        } else if ratio < 1.0 {
            Verdict::Slips
        } else {
            Verdict::Marginal
        }
    }

    /// The object: a box or cylinder standing on the table at the origin.
    pub fn object(&self) -> ObjectModel {
        let (w, r, h) = (HALF_WIDTH as f32, RADIUS as f32, HEIGHT as f32);
        let mesh = match self.grip {
            Grip::Pinch => Mesh::cuboid(Vector::new(-w, -w, 0.0), Vector::new(w, w, h)),
            Grip::Tripod => Mesh::cylinder(0.0, 0.0, r, r, 0.0, h, 64),
        };
        ObjectModel::convex(self.grip.name(), mesh, self.mass_kg as f32)
    }

    /// The wrist pose and joint targets: palm down, distal links vertical, each planned
    /// `SQUEEZE` inside the surface with its pad centre `PAD_DEPTH` below the top.
    pub fn grasp(&self, model: &HandModel) -> (Isometry3<f64>, JointAngles) {
        let (knuckle, reach) = match self.grip {
            Grip::Pinch => (std::f64::consts::FRAC_PI_2, HALF_WIDTH),
            Grip::Tripod => (std::f64::consts::FRAC_PI_3, RADIUS),
        };
        let radius = glance_kinematics::pad::LINK_RADIUS;
        let mut offsets = [0.0; FINGERS];
        let mut centre = Vector3::zeros();
        for f in Finger::ALL {
            let base = model
                .chain(f)
                .frames(knuckle, 0.0, 0.0)
                .base
                .translation
                .vector;
            // The distance from the base to the object's axis along the closing direction.
            let across = match self.grip {
                Grip::Pinch => base.x.abs(),
                Grip::Tripod => Vector3::new(base.x, base.y, 0.0).norm(),
            };
            offsets[f as usize] = if self.grip.fingers().contains(&f) {
                centre += Vector3::new(base.x, base.y, 0.0);
                across - (reach + radius - SQUEEZE)
            } else {
                // The thumb folds outwards, clear of the box.
                -0.08
            };
        }
        centre /= self.grip.fingers().len() as f64;
        let proximal = model.chain(Finger::Finger1).proximal_length;
        let q = model.clamp(&parallel_grasp(knuckle, offsets, proximal));
        let f = self.grip.fingers()[0];
        let (p, d) = f.flexion_joints();
        let chain = model.chain(f);
        let frames = chain.frames(knuckle, q[p], q[d]);
        let pad = frames.distal * Point3::new(0.0, 0.0, chain.distal_length / 2.0);
        // Palm down: palm z is world -z and palm y is world -y.
        let rotation = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
        let wrist = Isometry3::from_parts(
            Translation3::new(-centre.x, centre.y, HEIGHT - PAD_DEPTH + pad.z),
            rotation,
        );
        (wrist, q)
    }

    /// Builds the world, closes with `reflex`, squeezes, lifts and shakes.
    pub fn run(
        &self,
        config: &SimConfig,
        model: HandModel,
        reflex: &mut impl Reflex,
    ) -> Result<CaseOutcome, SimError> {
        let mut config = config.clone();
        config.physics.friction = self.friction;
        let mut world = SimWorld::new(config, model, self.object(), 1)?;
        let (wrist, q) = self.grasp(&world.hand.model);
        let mut frame: Box<TactileFrame> = bytemuck::zeroed_box();
        let started = std::time::Instant::now();
        let close = world
            .close_guarded(&wrist, &q, &mut frame, reflex)
            .map_err(|e| SimError::Shape {
                object: self.grip.name().into(),
                reason: format!("the canonical grasp is infeasible: {}", e.reason),
            })?;
        let close_wall = started.elapsed();
        let squeeze = world.squeeze(self.holding_force);
        let lift = world.lift();
        let shake = world.shake();
        Ok(CaseOutcome {
            close,
            squeeze,
            lift,
            shake,
            steps: world.steps_taken(),
            close_wall,
        })
    }
}

/// The bench's cases: both grips x masses 0.1-1.5 kg x friction 0.3-1.0 at `holding_force`.
pub fn cases(holding_force: f64) -> Vec<Case> {
    let mut out = Vec::new();
    for grip in Grip::ALL {
        for friction in [0.3, 0.6, 1.0] {
            for mass_kg in [0.1, 0.5, 1.0, 1.5] {
                out.push(Case {
                    grip,
                    mass_kg,
                    friction,
                    holding_force,
                });
            }
        }
    }
    out
}
