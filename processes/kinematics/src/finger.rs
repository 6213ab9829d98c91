//! One finger's kinematic chain: mount (with the knuckle rotation for fingers 1 and 3), a
//! proximal and a distal flexion joint, and the fingertip.

use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};

/// The three fingers, in the order of contact sets and queries.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Finger {
    /// The thumb (fixed base).
    Thumb,
    /// Finger 1 (on the coupled knuckle).
    Finger1,
    /// Finger 3 (on the coupled knuckle, mirrored).
    Finger3,
}

impl Finger {
    /// Every finger, in the payloads' order.
    pub const ALL: [Finger; 3] = [Finger::Thumb, Finger::Finger1, Finger::Finger3];

    /// URDF name prefix.
    pub const fn name(self) -> &'static str {
        match self {
            Finger::Thumb => "thumb",
            Finger::Finger1 => "finger1",
            Finger::Finger3 => "finger3",
        }
    }

    /// Indices of (proximal, distal) in the 7 joint angles.
    pub const fn flexion_joints(self) -> (usize, usize) {
        match self {
            Finger::Thumb => (1, 2),
            Finger::Finger1 => (3, 4),
            Finger::Finger3 => (5, 6),
        }
    }
}

/// A revolute joint: where it sits in its parent, its axis and limits.
#[derive(Debug, Clone, PartialEq)]
pub struct Revolute {
    /// Its frame in the parent link's.
    pub origin: Isometry3<f64>,
    /// Its rotation axis, in that frame.
    pub axis: Unit<Vector3<f64>>,
    /// Lower limit, radians.
    pub lower: f64,
    /// Upper limit, radians.
    pub upper: f64,
    /// The most torque it gives, N m (the URDF's effort; 0 for a fixed mount).
    pub effort: f64,
}

impl Revolute {
    /// The joint's transform at `angle`.
    pub fn transform(&self, angle: f64) -> Isometry3<f64> {
        self.origin * UnitQuaternion::from_axis_angle(&self.axis, angle)
    }

    /// `angle` clamped to the limits.
    pub fn clamp(&self, angle: f64) -> f64 {
        angle.clamp(self.lower, self.upper)
    }
}

/// The chain of one finger in the palm frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FingerChain {
    /// Which finger.
    pub finger: Finger,
    /// Mount on the palm; rotates with the knuckle (multiplied by `knuckle_sign`) when present.
    pub mount: Revolute,
    /// 0 for the thumb (fixed), +1 for finger 1, -1 for finger 3 (the mimic).
    pub knuckle_sign: f64,
    /// The proximal flexion joint.
    pub proximal: Revolute,
    /// The distal flexion joint.
    pub distal: Revolute,
    /// Fingertip in the distal link frame.
    pub tip: Translation3<f64>,
    /// Lengths of the proximal and distal links, metres.
    pub proximal_length: f64,
    /// Distal joint to fingertip, metres.
    pub distal_length: f64,
}

/// Frames of one finger for given angles, in the palm frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerFrames {
    /// After the mount and knuckle: the frame the flexion plane lives in (x is its normal).
    pub base: Isometry3<f64>,
    /// The proximal link's frame.
    pub proximal: Isometry3<f64>,
    /// The distal link's frame.
    pub distal: Isometry3<f64>,
    /// The fingertip.
    pub tip: Point3<f64>,
}

impl FingerChain {
    /// Frames for knuckle angle `knuckle` and flexion angles.
    pub fn frames(&self, knuckle: f64, proximal: f64, distal: f64) -> FingerFrames {
        let base = self.mount.transform(self.knuckle_sign * knuckle);
        let p = base * self.proximal.transform(proximal);
        let d = p * self.distal.transform(distal);
        FingerFrames {
            base,
            proximal: p,
            distal: d,
            tip: d * Point3::from(self.tip.vector),
        }
    }

    /// The knuckle angle range of this finger (a single point for the thumb).
    pub fn knuckle_limits(&self) -> (f64, f64) {
        if self.knuckle_sign == 0.0 {
            (0.0, 0.0)
        } else {
            let (a, b) = (
                self.knuckle_sign * self.mount.lower,
                self.knuckle_sign * self.mount.upper,
            );
            (a.min(b), a.max(b))
        }
    }
}
