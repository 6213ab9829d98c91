//! The hand model built from a URDF: one chain per finger, the coupled knuckle, and forward
//! kinematics of fingertips and tactile pads.

pub mod ik;
pub mod query;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use urdf_rs::Robot;

use crate::error::KinematicsError;
use crate::finger::{Finger, FingerChain, Revolute};
use crate::pad::LINK_RADIUS;
use crate::urdf::{find, fixed, revolute};

/// The 7 actuated joints, in the order of `HandCommand::joint_targets`.
pub const JOINT_NAMES: [&str; 7] = [
    "knuckle",
    "thumb_proximal",
    "thumb_distal",
    "finger1_proximal",
    "finger1_distal",
    "finger3_proximal",
    "finger3_distal",
];

/// Angles of the 7 actuated joints, radians.
pub type JointAngles = [f64; 7];

/// The palm's body, a cylinder about the palm normal (the palm frame's z) behind the palm
/// plane, as the simulator collides it and checks a pose against the scene: its radius,
/// metres.
pub const PALM_RADIUS: f64 = 0.048;

/// Half the palm body's thickness along the normal, metres: it spans z from minus twice
/// this to 0 in the palm frame.
pub const PALM_HALF_DEPTH: f64 = 0.035;

/// The SDH2 hand in its palm frame.
#[derive(Debug, Clone, PartialEq)]
pub struct HandModel {
    chains: [FingerChain; 3],
}

fn chain(robot: &Robot, finger: Finger) -> Result<FingerChain, KinematicsError> {
    let name = finger.name();
    let (mount, knuckle_sign) = match finger {
        Finger::Thumb => {
            let origin = fixed(find(robot, "thumb_mount")?)?;
            let mount = Revolute {
                origin,
                axis: Vector3::z_axis(),
                lower: 0.0,
                upper: 0.0,
                effort: 0.0,
            };
            (mount, 0.0)
        }
        Finger::Finger1 => (revolute(find(robot, "knuckle")?)?, 1.0),
        Finger::Finger3 => {
            let joint = find(robot, "finger3_knuckle")?;
            let coupled = joint
                .mimic
                .as_ref()
                .is_some_and(|m| m.joint == "knuckle" && m.multiplier == Some(-1.0));
            if !coupled {
                return Err(KinematicsError::BadMimic {
                    joint: joint.name.clone(),
                    expected: "knuckle with multiplier -1",
                });
            }
            (revolute(joint)?, -1.0)
        }
    };
    let proximal_joint = find(robot, &format!("{name}_proximal"))?;
    let distal_joint = find(robot, &format!("{name}_distal"))?;
    if distal_joint.parent.link != proximal_joint.child.link {
        return Err(KinematicsError::WrongParent {
            joint: distal_joint.name.clone(),
            parent: distal_joint.parent.link.clone(),
            expected: proximal_joint.child.link.clone(),
        });
    }
    let proximal = revolute(proximal_joint)?;
    let distal = revolute(distal_joint)?;
    let tip = fixed(find(robot, &format!("{name}_tip"))?)?.translation;
    Ok(FingerChain {
        finger,
        proximal_length: distal.origin.translation.vector.norm(),
        distal_length: tip.vector.norm(),
        mount,
        knuckle_sign,
        proximal,
        distal,
        tip,
    })
}

impl HandModel {
    /// Parses and checks an SDH2 URDF.
    pub fn from_urdf(text: &str) -> Result<Self, KinematicsError> {
        let robot =
            urdf_rs::read_from_string(text).map_err(|e| KinematicsError::Urdf(e.to_string()))?;
        Ok(Self {
            chains: [
                chain(&robot, Finger::Thumb)?,
                chain(&robot, Finger::Finger1)?,
                chain(&robot, Finger::Finger3)?,
            ],
        })
    }

    /// The URDF shipped in `configs/sdh2.urdf`.
    pub fn sdh2() -> Result<Self, KinematicsError> {
        Self::from_urdf(crate::SDH2_URDF)
    }

    /// The hand of the URDF file at `path` (an SDH2-like hand: its joints as in
    /// `configs/sdh2.urdf`), or the shipped SDH2 without one; errors name the file.
    pub fn load(path: Option<&std::path::Path>) -> Result<Self, KinematicsError> {
        crate::urdf::load(path, crate::SDH2_URDF, Self::from_urdf)
    }

    /// The kinematic chain of `finger`.
    pub fn chain(&self, finger: Finger) -> &FingerChain {
        &self.chains[finger as usize]
    }

    /// The torque limits of `finger`'s proximal and distal flexion joints, N m: the URDF's
    /// efforts, what a pad's force can cost its joints.
    pub fn flexion_efforts(&self, finger: Finger) -> [f64; 2] {
        let chain = self.chain(finger);
        [chain.proximal.effort, chain.distal.effort]
    }

    fn angles(q: &JointAngles, finger: Finger) -> (f64, f64, f64) {
        let (p, d) = finger.flexion_joints();
        (q[0], q[p], q[d])
    }

    /// Fingertip positions in the palm frame (thumb, finger 1, finger 3).
    pub fn fingertips(&self, q: &JointAngles) -> [Point3<f64>; 3] {
        Finger::ALL.map(|f| {
            let (k, p, d) = Self::angles(q, f);
            self.chain(f).frames(k, p, d).tip
        })
    }

    /// Tactile pad poses in the palm frame: pad 2f proximal, 2f + 1 distal of finger f, each
    /// at the middle of the link's inner face with its z axis along the inward normal.
    pub fn pad_poses(&self, q: &JointAngles) -> [Isometry3<f64>; 6] {
        let mut pads = [Isometry3::identity(); 6];
        for f in Finger::ALL {
            let (k, p, d) = Self::angles(q, f);
            let frames = self.chain(f).frames(k, p, d);
            pads[2 * f as usize] = frames.proximal * self.pad_in_link(2 * f as usize);
            pads[2 * f as usize + 1] = frames.distal * self.pad_in_link(2 * f as usize + 1);
        }
        pads
    }

    /// Centres of the distal pads in the palm frame (thumb, finger 1, finger 3): where a grasp
    /// query asks each finger to touch.
    pub fn pad_centres(&self, q: &JointAngles) -> [Point3<f64>; 3] {
        let pads = self.pad_poses(q);
        Finger::ALL.map(|f| Point3::from(pads[2 * f as usize + 1].translation.vector))
    }

    /// Pose of pad `pad` (2f proximal, 2f + 1 distal of finger f) in its link's frame: on the
    /// inner (+y) side of the link cylinder, halfway along it, z pointing out of the link.
    pub fn pad_in_link(&self, pad: usize) -> Isometry3<f64> {
        let chain = &self.chains[(pad / 2).min(2)];
        let length = if pad.is_multiple_of(2) {
            chain.proximal_length
        } else {
            chain.distal_length
        };
        Isometry3::from_parts(
            Translation3::new(0.0, LINK_RADIUS, length / 2.0),
            UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -std::f64::consts::FRAC_PI_2),
        )
    }

    /// The fingertip of `finger` in the frame of its distal pad, so a reader of tactile frames
    /// (which carry pad poses, not joint angles) can place the fingertip.
    pub fn fingertip_in_distal_pad(&self, finger: Finger) -> Point3<f64> {
        Point3::new(0.0, -self.chain(finger).distal_length / 2.0, -LINK_RADIUS)
    }

    /// How high a distal pad's centre sits above its fingertip with the distal link upright,
    /// metres (the most of the three fingers): the lowest a pad can touch an object from
    /// above without the fingertip meeting the support.
    pub fn pad_above_tip(&self) -> f64 {
        Finger::ALL
            .map(|f| -self.fingertip_in_distal_pad(f).y)
            .into_iter()
            .fold(0.0, f64::max)
    }

    /// Every joint angle clamped into its limits.
    pub fn clamp(&self, q: &JointAngles) -> JointAngles {
        let mut out = *q;
        let (lo, hi) = self.chain(Finger::Finger1).knuckle_limits();
        out[0] = q[0].clamp(lo, hi);
        for f in Finger::ALL {
            let (p, d) = f.flexion_joints();
            out[p] = self.chain(f).proximal.clamp(q[p]);
            out[d] = self.chain(f).distal.clamp(q[d]);
        }
        out
    }
}
