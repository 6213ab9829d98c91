//! The reach of a shoulder-elbow-wrist arm (the iiwa's kind: joints 1 and 2 meet at the
//! shoulder, 3 runs through shoulder and elbow, 5 through elbow and wrist, 6 and 7 meet at the
//! wrist): the wrist centre of a palm pose lies within a shell around the shoulder whose radii
//! follow from the two link lengths and joint 4's limits. A pose outside it is refused with
//! the distances, before any search.

use nalgebra::{Isometry3, Point3, Vector3};

use super::{ARM_JOINTS, ArmModel};

/// The shell the wrist centre can reach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reach {
    /// The shoulder (joint 2's centre) in the world.
    pub shoulder: Point3<f64>,
    /// The wrist centre (joint 6's centre) in the palm frame.
    pub wrist_in_palm: Point3<f64>,
    /// The farthest the wrist centre gets from the shoulder, metres.
    pub max: f64,
    /// The nearest, with joint 4 at its limit, metres.
    pub min: f64,
}

fn off_line(p: &Point3<f64>, at: &Point3<f64>, axis: &Vector3<f64>) -> f64 {
    let d = p - at;
    (d - axis * d.dot(axis)).norm()
}

impl Reach {
    /// The reach of `arm`, or none when its joints are not of that kind (only the search
    /// then decides).
    pub fn of(arm: &ArmModel) -> Option<Self> {
        const TOL: f64 = 1e-6;
        let q = [0.0; ARM_JOINTS];
        let axes = arm.axes(&q);
        let point = |i: usize| axes[i].0;
        let on = |p: Point3<f64>, j: usize| off_line(&p, &axes[j].0, &axes[j].1) < TOL;
        let (shoulder, elbow, wrist) = (point(1), point(3), point(5));
        let spherical = on(shoulder, 0)
            && on(shoulder, 2)
            && on(elbow, 2)
            && on(elbow, 4)
            && on(wrist, 4)
            && on(wrist, 6)
            && axes[1].1.cross(&axes[3].1).norm() < TOL;
        if !spherical {
            return None;
        }
        let (upper, lower) = ((elbow - shoulder).norm(), (wrist - elbow).norm());
        let j4 = &arm.joints[3].revolute;
        let bend = j4.lower.abs().max(j4.upper.abs()).min(std::f64::consts::PI);
        let min = (upper * upper + lower * lower + 2.0 * upper * lower * bend.cos())
            .max(0.0)
            .sqrt();
        Some(Self {
            shoulder,
            wrist_in_palm: arm.palm(&q).inverse() * wrist,
            max: upper + lower,
            min,
        })
    }

    /// The wrist centre of a palm pose, in the world.
    pub fn wrist_centre(&self, palm: &Isometry3<f64>) -> Point3<f64> {
        palm * self.wrist_in_palm
    }

    /// How far the wrist centre of `palm` is from the shoulder.
    pub fn distance(&self, palm: &Isometry3<f64>) -> f64 {
        (self.wrist_centre(palm) - self.shoulder).norm()
    }
}
