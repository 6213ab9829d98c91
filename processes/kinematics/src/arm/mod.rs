//! The arm the hand is mounted on (the KUKA LBR iiwa 7 R800 of `configs/iiwa7.urdf`): its
//! serial chain of 7 revolute joints from the world to the hand's palm, read from a URDF with
//! urdf-rs and checked, with forward kinematics, the geometric Jacobian, and the bodies the
//! simulator builds (mass, centre of mass, collision shapes per link).

pub mod ik;
pub mod reach;

use std::collections::HashMap;

use nalgebra::{Isometry3, Matrix3, Matrix6x1, Point3, SMatrix, Vector3};
use urdf_rs::{Geometry, JointType, Robot};

use crate::error::KinematicsError;
use crate::finger::Revolute;
use crate::urdf::{pose, revolute, type_name};

pub use ik::{ArmSolution, IkSettings, Unreachable};
pub use reach::Reach;

/// Number of arm joints.
pub const ARM_JOINTS: usize = 7;

/// Angles of the arm's joints, base to flange, radians.
pub type ArmAngles = [f64; ARM_JOINTS];

/// The shipped iiwa's ready configuration, degrees: the palm facing down 0.3 m in front of
/// its base (`configs/iiwa7.urdf`'s placement), out of the camera's view; where the
/// simulator's arm waits and every inverse kinematics of a wrist pose starts from.
pub const READY_DEG: [f64; ARM_JOINTS] = [0.0, -15.0, 0.0, -100.0, 0.0, 95.0, 0.0];

/// The link the arm's chain ends at: the hand's palm (the root of `configs/sdh2.urdf`).
pub const PALM_LINK: &str = "palm";

/// The Jacobian of the palm: rows linear (x, y, z) then angular velocity, world frame.
pub type Jacobian = SMatrix<f64, 6, ARM_JOINTS>;

/// One revolute joint of the arm with its speed and torque limits.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmJoint {
    /// Its URDF name.
    pub name: String,
    /// Where it sits in the previous segment's frame (fixed joints in between folded in), its
    /// axis, limits and torque limit.
    pub revolute: Revolute,
    /// Speed limit, rad/s.
    pub velocity: f64,
}

/// A collision primitive of a link, in its segment's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LinkShape {
    /// A cylinder along the local z axis.
    Cylinder {
        /// Radius, metres.
        radius: f64,
        /// Length, metres.
        length: f64,
    },
    /// A box of these full side lengths.
    Cuboid {
        /// Side lengths, metres.
        size: [f64; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius, metres.
        radius: f64,
    },
}

/// What moves with one joint of the arm (segment 0: the base, fixed in the world): mass
/// properties and collision shapes, in the segment's frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// The URDF links it is made of.
    pub links: Vec<String>,
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass.
    pub com: Point3<f64>,
    /// Inertia tensor about the centre of mass, kg m^2.
    pub inertia: Matrix3<f64>,
    /// Collision shapes and their poses.
    pub shapes: Vec<(Isometry3<f64>, LinkShape)>,
}

/// A 7-joint serial arm from the world to the hand's palm.
#[derive(Debug, Clone, PartialEq)]
pub struct ArmModel {
    /// The frame of segment 0 (the base link) in the world.
    pub base: Isometry3<f64>,
    /// The joints, base to flange.
    pub joints: [ArmJoint; ARM_JOINTS],
    /// The palm in the frame of the last segment (flange adapter included).
    pub tool: Isometry3<f64>,
    /// Segment 0 (base) to 7 (the link after the last joint).
    pub segments: [Segment; ARM_JOINTS + 1],
}

/// Joints by the link they lead to, and links by name, of a URDF.
struct Tree<'a> {
    parent_joint: HashMap<&'a str, &'a urdf_rs::Joint>,
    links: HashMap<&'a str, &'a urdf_rs::Link>,
}

impl<'a> Tree<'a> {
    fn of(robot: &'a Robot) -> Self {
        Self {
            parent_joint: robot
                .joints
                .iter()
                .map(|j| (j.child.link.as_str(), j))
                .collect(),
            links: robot.links.iter().map(|l| (l.name.as_str(), l)).collect(),
        }
    }

    /// The joints from the root down to `link`, root first.
    fn path_to(&self, link: &str) -> Result<Vec<&'a urdf_rs::Joint>, KinematicsError> {
        if !self.links.contains_key(link) {
            return Err(KinematicsError::ArmChain(format!(
                "no link '{link}' (the arm's chain ends at the hand's palm)"
            )));
        }
        let mut path = Vec::new();
        let mut at = link;
        while let Some(joint) = self.parent_joint.get(at) {
            if path.len() > self.links.len() {
                return Err(KinematicsError::ArmChain(format!(
                    "the joints above '{link}' form a loop"
                )));
            }
            path.push(*joint);
            at = joint.parent.link.as_str();
        }
        path.reverse();
        Ok(path)
    }
}

/// Mass properties and shapes of one URDF link placed at `offset` in its segment.
fn add_link(
    segment: &mut Segment,
    link: &urdf_rs::Link,
    offset: &Isometry3<f64>,
) -> Result<(), KinematicsError> {
    let bad = |detail: String| KinematicsError::BadLink {
        link: link.name.clone(),
        detail,
    };
    let i = &link.inertial;
    let mass = i.mass.value;
    if !(mass.is_finite() && mass >= 0.0) {
        return Err(bad(format!("mass {mass} (need >= 0, finite)")));
    }
    if mass > 0.0 {
        let at = offset * pose(&i.origin);
        let t = &i.inertia;
        let local = Matrix3::new(
            t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
        );
        if local.iter().any(|v| !v.is_finite()) || local.diagonal().iter().any(|&v| v < 0.0) {
            return Err(bad("inertia not finite or with a negative moment".into()));
        }
        let r = at.rotation.to_rotation_matrix();
        let inertia = r * local * r.transpose();
        let com = Point3::from(at.translation.vector);
        // Parallel-axis theorem: both parts about the combined centre of mass.
        let total = segment.mass + mass;
        let combined =
            Point3::from((segment.com.coords * segment.mass + com.coords * mass) / total);
        let shift = |m: f64, p: &Point3<f64>| {
            let d = p - combined;
            m * (Matrix3::identity() * d.norm_squared() - d * d.transpose())
        };
        segment.inertia =
            segment.inertia + shift(segment.mass, &segment.com) + inertia + shift(mass, &com);
        segment.com = combined;
        segment.mass = total;
    }
    for c in &link.collision {
        let shape = match &c.geometry {
            Geometry::Cylinder { radius, length } => LinkShape::Cylinder {
                radius: *radius,
                length: *length,
            },
            Geometry::Box { size } => LinkShape::Cuboid { size: size.0 },
            Geometry::Sphere { radius } => LinkShape::Sphere { radius: *radius },
            other => {
                return Err(bad(format!(
                    "collision geometry {other:?} (the arm's links take cylinders, boxes and spheres)"
                )));
            }
        };
        let sizes = match shape {
            LinkShape::Cylinder { radius, length } => vec![radius, length],
            LinkShape::Cuboid { size } => size.to_vec(),
            LinkShape::Sphere { radius } => vec![radius],
        };
        if sizes.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(bad(format!("collision sizes {sizes:?} (need > 0)")));
        }
        segment.shapes.push((offset * pose(&c.origin), shape));
    }
    segment.links.push(link.name.clone());
    Ok(())
}

impl ArmModel {
    /// Parses and checks an arm URDF: the chain from its root link to [`PALM_LINK`] must hold
    /// exactly 7 revolute joints (fixed ones fold into their neighbours), each with finite
    /// ordered limits and positive speed and torque limits.
    pub fn from_urdf(text: &str) -> Result<Self, KinematicsError> {
        let robot =
            urdf_rs::read_from_string(text).map_err(|e| KinematicsError::Urdf(e.to_string()))?;
        let tree = Tree::of(&robot);
        let path = tree.path_to(PALM_LINK)?;
        let revolutes = path
            .iter()
            .filter(|j| matches!(j.joint_type, JointType::Revolute))
            .count();
        if revolutes != ARM_JOINTS {
            return Err(KinematicsError::ArmChain(format!(
                "the chain to '{PALM_LINK}' has {revolutes} revolute joints, an arm needs {ARM_JOINTS}"
            )));
        }
        let empty = || Segment {
            links: Vec::new(),
            mass: 0.0,
            com: Point3::origin(),
            inertia: Matrix3::zeros(),
            shapes: Vec::new(),
        };
        let mut segments: Vec<Segment> = vec![empty()];
        let mut joints = Vec::with_capacity(ARM_JOINTS);
        // The pose of the link reached so far in the current segment's frame (before the
        // first revolute joint: in the world, which becomes the base once it is known).
        let mut offset = Isometry3::identity();
        let mut before_base = Vec::new();
        let root = path.first().map_or(PALM_LINK, |j| j.parent.link.as_str());
        before_base.push((root, Isometry3::identity()));
        let mut base = None;
        for joint in &path {
            let child = joint.child.link.as_str();
            match joint.joint_type {
                JointType::Fixed => {
                    offset *= pose(&joint.origin);
                    if child != PALM_LINK {
                        if base.is_none() {
                            before_base.push((child, offset));
                        } else {
                            let seg = segments.last_mut().expect("one segment at least");
                            add_link(seg, tree.links[child], &offset)?;
                        }
                    }
                }
                JointType::Revolute => {
                    if base.is_none() {
                        base = Some(offset);
                        let seg = segments.last_mut().expect("segment 0");
                        for (link, at) in &before_base {
                            add_link(seg, tree.links[link], &(offset.inverse() * at))?;
                        }
                        offset = Isometry3::identity();
                    }
                    let mut r = revolute(joint)?;
                    r.origin = offset * r.origin;
                    joints.push(ArmJoint {
                        name: joint.name.clone(),
                        revolute: r,
                        velocity: joint.limit.velocity,
                    });
                    offset = Isometry3::identity();
                    let mut seg = empty();
                    if child != PALM_LINK {
                        add_link(&mut seg, tree.links[child], &offset)?;
                    }
                    segments.push(seg);
                }
                ref other => {
                    return Err(KinematicsError::WrongType {
                        joint: joint.name.clone(),
                        found: type_name(other),
                        expected: "revolute or fixed",
                    });
                }
            }
        }
        if let Some(last) = path.last()
            && !matches!(last.joint_type, JointType::Fixed)
        {
            return Err(KinematicsError::ArmChain(format!(
                "joint '{}' moves the palm itself: the hand mounts by a fixed joint",
                last.name
            )));
        }
        Ok(Self {
            base: base.expect("7 revolute joints were found"),
            joints: joints.try_into().expect("7 revolute joints"),
            tool: offset,
            segments: segments
                .try_into()
                .expect("a segment per joint and the base"),
        })
    }

    /// The iiwa 7 with the SDH2 shipped in `configs/iiwa7.urdf`.
    pub fn iiwa7() -> Result<Self, KinematicsError> {
        Self::from_urdf(crate::IIWA7_URDF)
    }

    /// The arm of the URDF file at `path`, or the shipped iiwa 7 without one; errors name the
    /// file.
    pub fn load(path: Option<&std::path::Path>) -> Result<Self, KinematicsError> {
        crate::urdf::load(path, crate::IIWA7_URDF, Self::from_urdf)
    }

    /// The frames of segments 0 to 7 in the world at `q`.
    pub fn frames(&self, q: &ArmAngles) -> [Isometry3<f64>; ARM_JOINTS + 1] {
        let mut frames = [self.base; ARM_JOINTS + 1];
        for (i, joint) in self.joints.iter().enumerate() {
            frames[i + 1] = frames[i] * joint.revolute.transform(q[i]);
        }
        frames
    }

    /// The palm's pose in the world at `q` (the wrist pose of a hand command).
    pub fn palm(&self, q: &ArmAngles) -> Isometry3<f64> {
        self.frames(q)[ARM_JOINTS] * self.tool
    }

    /// Each joint's position and world axis at `q`.
    pub fn axes(&self, q: &ArmAngles) -> [(Point3<f64>, Vector3<f64>); ARM_JOINTS] {
        let frames = self.frames(q);
        std::array::from_fn(|i| {
            let at = frames[i] * self.joints[i].revolute.origin;
            (
                Point3::from(at.translation.vector),
                at.rotation * self.joints[i].revolute.axis.into_inner(),
            )
        })
    }

    /// The geometric Jacobian of the palm at `q`: palm velocity (linear, angular; world
    /// frame) per joint velocity.
    pub fn jacobian(&self, q: &ArmAngles) -> Jacobian {
        let palm = Point3::from(self.palm(q).translation.vector);
        let mut j = Jacobian::zeros();
        for (i, (at, axis)) in self.axes(q).iter().enumerate() {
            let linear = axis.cross(&(palm - at));
            j.set_column(
                i,
                &Matrix6x1::new(linear.x, linear.y, linear.z, axis.x, axis.y, axis.z),
            );
        }
        j
    }

    /// Every angle clamped into its joint's limits.
    pub fn clamp(&self, q: &ArmAngles) -> ArmAngles {
        std::array::from_fn(|i| self.joints[i].revolute.clamp(q[i]))
    }

    /// The joints of `q` at (within `margin` radians of) a limit, by name.
    pub fn at_limits(&self, q: &ArmAngles, margin: f64) -> Vec<&str> {
        self.joints
            .iter()
            .zip(q)
            .filter(|(j, a)| **a <= j.revolute.lower + margin || **a >= j.revolute.upper - margin)
            .map(|(j, _)| j.name.as_str())
            .collect()
    }
}
