//! Inverse kinematics of the fingers: an analytic planar two-link solution in each finger's
//! flexion plane (the knuckle of finger 1 turns that plane towards its target), then a
//! projected Gauss-Newton refinement inside the joint limits, so an unreachable target gives
//! the closest reachable fingertip and its distance.

use nalgebra::Point3;

use super::{HandModel, JointAngles};
use crate::finger::{Finger, FingerChain};

/// Which point of a finger an IK target is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndPoint {
    /// The end of the distal link.
    Fingertip,
    /// The centre of the distal pad: where a finger is meant to touch.
    DistalPad,
}

/// A finger's solution: its flexion angles, the end point reached, and how far it is from the
/// target (0 when reachable).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FingerSolution {
    /// Proximal flexion, radians.
    pub proximal: f64,
    /// Distal flexion, radians.
    pub distal: f64,
    /// The end point reached, palm frame.
    pub reached: Point3<f64>,
    /// Its distance from the target, metres (0: reached).
    pub distance: f64,
}

/// The hand's solution for three fingertip targets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HandSolution {
    /// All seven joint angles.
    pub joints: JointAngles,
    /// Per finger, in [`Finger::ALL`]'s order.
    pub fingers: [FingerSolution; 3],
}

impl HandSolution {
    /// The worst finger's distance to its target, metres.
    pub fn max_distance(&self) -> f64 {
        self.fingers.iter().map(|f| f.distance).fold(0.0, f64::max)
    }
}

fn solve_planar(
    chain: &FingerChain,
    knuckle: f64,
    target: &Point3<f64>,
    end: &Point3<f64>,
) -> FingerSolution {
    let base = chain.mount.transform(chain.knuckle_sign * knuckle);
    let local = base.inverse() * target;
    let (y, z) = (local.y, local.z);
    // The distal link as a virtual link from its joint to the end point, turned by `offset`
    // towards +y from the link axis.
    let (l1, l2) = (chain.proximal_length, end.y.hypot(end.z));
    let offset = end.y.atan2(end.z);
    // Angles from the link's rest direction (+z) towards +y; elbow bent towards +y.
    let r = (y * y + z * z)
        .sqrt()
        .clamp((l1 - l2).abs() + 1e-9, l1 + l2);
    let cos2 = ((r * r - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)).clamp(-1.0, 1.0);
    let t2 = cos2.acos();
    let t1 = y.atan2(z) - (l2 * t2.sin()).atan2(l1 + l2 * t2.cos());
    let mut q = [chain.proximal.clamp(t1), chain.distal.clamp(t2 - offset)];
    let point = |q: &[f64; 2]| chain.frames(knuckle, q[0], q[1]).distal * end;
    refine(chain, target, &mut q, point);
    let reached = point(&q);
    FingerSolution {
        proximal: q[0],
        distal: q[1],
        reached,
        distance: (reached - target).norm(),
    }
}

/// Damped, projected Gauss-Newton on the two flexion angles (numeric Jacobian).
fn refine(
    chain: &FingerChain,
    target: &Point3<f64>,
    q: &mut [f64; 2],
    tip: impl Fn(&[f64; 2]) -> Point3<f64>,
) {
    for _ in 0..30 {
        let e = tip(q) - target;
        if e.norm() < 1e-12 {
            return;
        }
        let h = 1e-7;
        let j0 = (tip(&[q[0] + h, q[1]]) - tip(q)) / h;
        let j1 = (tip(&[q[0], q[1] + h]) - tip(q)) / h;
        // (J^T J + lambda I) dq = -J^T e
        let lambda = 1e-9;
        let (a, b, c) = (j0.dot(&j0) + lambda, j0.dot(&j1), j1.dot(&j1) + lambda);
        let (g0, g1) = (-j0.dot(&e), -j1.dot(&e));
        let det = a * c - b * b;
        if det.abs() < 1e-18 {
            return;
        }
        let step = [(c * g0 - b * g1) / det, (a * g1 - b * g0) / det];
        let next = [
            chain.proximal.clamp(q[0] + step[0]),
            chain.distal.clamp(q[1] + step[1]),
        ];
        if (tip(&next) - target).norm() >= e.norm() {
            return;
        }
        *q = next;
    }
}

impl HandModel {
    /// The knuckle angle that turns finger 1's flexion plane through `target` (clamped).
    pub fn knuckle_towards(&self, target: &Point3<f64>) -> f64 {
        let chain = self.chain(Finger::Finger1);
        let local = chain.mount.origin.inverse() * target;
        // The flexion plane is x = 0 of the rotated frame: x cos(phi) + y sin(phi) = 0.
        let phi = (-local.x).atan2(local.y);
        let (lo, hi) = chain.knuckle_limits();
        let wrap = |a: f64| {
            (a + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI
        };
        // phi and phi + pi both contain the target, turned either way (the URDF's axis may
        // be +z or -z); take the one that, clamped into the range, misses it least.
        [
            phi,
            -phi,
            phi + std::f64::consts::PI,
            -phi - std::f64::consts::PI,
        ]
        .into_iter()
        .map(wrap)
        .map(|a| a.clamp(lo, hi))
        .min_by(|a, b| {
            let miss = |k: f64| {
                let p = chain.mount.transform(k).inverse() * target;
                p.x.abs()
            };
            miss(*a).total_cmp(&miss(*b))
        })
        .expect("two candidates")
    }

    /// IK of one fingertip for a palm-frame target with the knuckle at `knuckle`.
    pub fn solve_finger(
        &self,
        finger: Finger,
        knuckle: f64,
        target: &Point3<f64>,
    ) -> FingerSolution {
        self.solve_finger_at(finger, knuckle, target, EndPoint::Fingertip)
    }

    /// IK of one finger's `end` point for a palm-frame target.
    pub fn solve_finger_at(
        &self,
        finger: Finger,
        knuckle: f64,
        target: &Point3<f64>,
        end: EndPoint,
    ) -> FingerSolution {
        let chain = self.chain(finger);
        let point = match end {
            EndPoint::Fingertip => Point3::from(chain.tip.vector),
            EndPoint::DistalPad => {
                Point3::from(self.pad_in_link(2 * finger as usize + 1).translation.vector)
            }
        };
        solve_planar(chain, knuckle, target, &point)
    }

    /// Joint angles for fingertip targets (thumb, finger 1, finger 3) in the palm frame: the
    /// knuckle follows finger 1's target, finger 3 shares it.
    pub fn solve(&self, targets: &[Point3<f64>; 3]) -> HandSolution {
        self.solve_with_knuckle(self.knuckle_towards(&targets[1]), targets)
    }

    /// Joint angles for fingertip targets with the knuckle already chosen.
    pub fn solve_with_knuckle(&self, knuckle: f64, targets: &[Point3<f64>; 3]) -> HandSolution {
        self.solve_with_knuckle_at(knuckle, targets, EndPoint::Fingertip)
    }

    /// Joint angles that put each finger's `end` point on its target, knuckle chosen.
    pub fn solve_with_knuckle_at(
        &self,
        knuckle: f64,
        targets: &[Point3<f64>; 3],
        end: EndPoint,
    ) -> HandSolution {
        let fingers = [Finger::Thumb, Finger::Finger1, Finger::Finger3]
            .map(|f| self.solve_finger_at(f, knuckle, &targets[f as usize], end));
        let mut joints = [0.0; 7];
        joints[0] = knuckle;
        for (f, s) in Finger::ALL.iter().zip(&fingers) {
            let (p, d) = f.flexion_joints();
            joints[p] = s.proximal;
            joints[d] = s.distal;
        }
        HandSolution { joints, fingers }
    }
}
