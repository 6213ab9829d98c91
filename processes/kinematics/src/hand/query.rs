//! The 12-D grasp query of the SDH2 (docs/design.md, section 3) and its translation into a wrist pose
//! and 7 joint targets: thumb target xyz, finger-1 target xyz (world, metres), finger-3 target
//! in its knuckle plane (metres), each the point where that finger's distal pad should touch
//! (the pad, not the link's end, is what senses and holds), wrist Euler angles (roll, pitch,
//! yaw, radians) turning from the grasp frame (palm y from the thumb target to the finger-1
//! target, palm z as near straight down as that allows) and followed by a twist about the palm
//! normal that lets finger 1 oppose the thumb without a knuckle turn, and an approach offset
//! along the palm
//! normal (metres). The wrist position follows from the
//! fingertip targets: the palm is placed so that the midpoint of the thumb and finger-1
//! targets sits at the hand's nominal grasp point in height and depth (backed off by the
//! approach offset), and sideways so that the thumb target lies in the thumb's flexion plane
//! (the thumb has no knuckle, so that plane is the only place it can reach).

use std::ops::Range;

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

use super::HandModel;
use super::ik::{EndPoint, HandSolution};
use crate::finger::Finger;

/// Query dimension: the one of the `trial/result` payload.
pub use shared_types::QUERY_DIM as DIM;
/// Thumb fingertip target, world frame.
pub const THUMB: Range<usize> = 0..3;
/// Finger-1 fingertip target, world frame.
pub const FINGER1: Range<usize> = 3..6;
/// Finger-3 target in its knuckle plane: (y, z) offsets from the mirror image of finger 1's
/// target (zero: finger 3 touches where finger 1 does, on its own side).
pub const FINGER3_PLANE: Range<usize> = 6..8;
/// Wrist roll, pitch, yaw, turning from the [`grasp_frame`] of the thumb and finger-1 targets
/// (before the [`HandModel::pinch_twist`]).
pub const WRIST_EULER: Range<usize> = 8..11;
/// Approach offset along the palm normal (positive: further from the object).
pub const APPROACH: usize = 11;

/// Where, in the palm frame, the midpoint of the thumb and finger-1 targets is placed (y and
/// z): between the fingers' bases, at mid reach.
pub const GRASP_POINT: [f64; 3] = [0.0165, -0.0095, 0.12];

/// A query turned into a hand command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandTarget {
    /// Palm pose in the world.
    pub wrist: Isometry3<f64>,
    /// Joint angles and, per finger, the fingertip reached (palm frame) and its miss.
    pub solution: HandSolution,
}

/// The frame the query's wrist Euler angles turn from, for thumb and finger-1 targets: palm
/// y along the line from the thumb to finger 1 (the thumb's and finger 1's pads face each
/// other across the grasp), palm z (the approach) as near straight down as that allows. Zero
/// angles are the top-down pinch; the second angle swings the approach about the grasp line.
pub fn grasp_frame(thumb: &Point3<f64>, finger1: &Point3<f64>) -> UnitQuaternion<f64> {
    let y = (finger1 - thumb)
        .try_normalize(1e-9)
        .unwrap_or_else(Vector3::x);
    let down = -Vector3::z();
    let z = (down - y * y.dot(&down))
        .try_normalize(1e-6)
        .unwrap_or_else(|| (Vector3::x() - y * y.x).normalize());
    let x = y.cross(&z);
    UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_basis_unchecked(&[x, y, z]))
}

impl HandModel {
    /// The last turn of the palm, about its normal, after the query's Euler angles: finger 1's
    /// target then sits as far across the palm from the thumb's as finger 1's base sits from
    /// the thumb's flexion plane, so finger 1 meets it with the knuckle near zero, flexing
    /// towards the thumb, instead of turned a quarter round to reach into the thumb's plane
    /// (where its flexion would sweep along the object).
    pub fn pinch_twist(&self, thumb: &Point3<f64>, finger1: &Point3<f64>) -> UnitQuaternion<f64> {
        let offset = self.finger1_offset();
        let width = (finger1 - thumb).norm();
        let turn = if width > offset.abs() {
            (offset / width).asin()
        } else {
            offset.signum() * std::f64::consts::FRAC_PI_2
        };
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), turn)
    }

    /// How far finger 1's base sits from the thumb's flexion plane along the palm's x axis,
    /// metres (finger 3's sits as far the other way): a pinch with the knuckle at zero puts
    /// finger 1's target this far across the palm from the thumb's.
    pub fn finger1_offset(&self) -> f64 {
        self.chain(Finger::Finger1).mount.origin.translation.x
            - self.chain(Finger::Thumb).mount.origin.translation.x
    }

    /// Finger 1's target in its own flexion-plane frame (palm-frame input).
    fn finger1_in_plane(&self, knuckle: f64, target: &Point3<f64>) -> Point3<f64> {
        self.chain(Finger::Finger1)
            .frames(knuckle, 0.0, 0.0)
            .base
            .inverse()
            * target
    }

    /// The wrist pose and joints for a 12-D query.
    pub fn target_for(&self, x: &[f64; DIM]) -> HandTarget {
        let p = |r: Range<usize>| Point3::new(x[r.start], x[r.start + 1], x[r.start + 2]);
        let (thumb, finger1) = (p(THUMB), p(FINGER1));
        let rotation = grasp_frame(&thumb, &finger1)
            * UnitQuaternion::from_euler_angles(
                x[WRIST_EULER.start],
                x[WRIST_EULER.start + 1],
                x[WRIST_EULER.start + 2],
            )
            * self.pinch_twist(&thumb, &finger1);
        let midpoint = nalgebra::center(&thumb, &finger1);
        let thumb_plane_x = self.chain(Finger::Thumb).mount.origin.translation.x;
        let sideways = thumb_plane_x - (rotation.inverse() * (thumb - midpoint)).x;
        let grasp = Vector3::new(sideways, GRASP_POINT[1], GRASP_POINT[2] + x[APPROACH]);
        let wrist = Isometry3::from_parts(
            Translation3::from(midpoint.coords - rotation * grasp),
            rotation,
        );
        let to_palm = wrist.inverse();
        let (thumb_palm, finger1_palm) = (to_palm * thumb, to_palm * finger1);
        let knuckle = self.knuckle_towards(&finger1_palm);
        let mirror = self.finger1_in_plane(knuckle, &finger1_palm);
        let plane = self.chain(Finger::Finger3).frames(knuckle, 0.0, 0.0).base;
        let finger3_palm = plane
            * Point3::new(
                0.0,
                mirror.y + x[FINGER3_PLANE.start],
                mirror.z + x[FINGER3_PLANE.start + 1],
            );
        HandTarget {
            wrist,
            solution: self.solve_with_knuckle_at(
                knuckle,
                &[thumb_palm, finger1_palm, finger3_palm],
                EndPoint::DistalPad,
            ),
        }
    }

    /// The query that asks for the distal pad centres of `joints` with the palm at `wrist`, the
    /// approach offset set to the pads' depth in the palm (the inverse of
    /// [`HandModel::target_for`] for reachable queries).
    pub fn query_for(&self, wrist: &Isometry3<f64>, joints: &crate::JointAngles) -> [f64; DIM] {
        let tips = self.pad_centres(joints);
        let plane = self.chain(Finger::Finger3).frames(joints[0], 0.0, 0.0).base;
        let mirror = self.finger1_in_plane(joints[0], &tips[1]);
        let in_plane = plane.inverse() * tips[2] - mirror.coords;
        let (thumb, finger1) = (wrist * tips[0], wrist * tips[1]);
        let relative = grasp_frame(&thumb, &finger1).inverse()
            * wrist.rotation
            * self.pinch_twist(&thumb, &finger1).inverse();
        let (roll, pitch, yaw) = relative.euler_angles();
        let mut x = [0.0; DIM];
        x[THUMB].copy_from_slice(thumb.coords.as_slice());
        x[FINGER1].copy_from_slice(finger1.coords.as_slice());
        x[FINGER3_PLANE.start] = in_plane.y;
        x[FINGER3_PLANE.start + 1] = in_plane.z;
        x[WRIST_EULER.start] = roll;
        x[WRIST_EULER.start + 1] = pitch;
        x[WRIST_EULER.start + 2] = yaw;
        x[APPROACH] = nalgebra::center(&tips[0], &tips[1]).z - GRASP_POINT[2];
        x
    }
}
