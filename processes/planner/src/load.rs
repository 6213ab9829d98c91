//! Whether a grasp carries its load: the largest multiple of a task wrench (the object's
//! weight, tilted and accelerated as the lift and shake move it) that contact forces within
//! the friction cones, the pads' torsional friction and the hand's force limits can resist.
//! It is the second-order cone program it is (exact Coulomb cones, not their polyhedral
//! edges), solved with Clarabel's interior-point method.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SecondOrderConeT,
    SolverStatus, SupportedConeT, ZeroConeT,
};
use nalgebra::Vector3;

use crate::wrench::{Contact, tangents};

/// The task a grasp must carry for a PFC sample to count as a success: the object's weight
/// (an estimate: its mass is not known before the first lift) accelerated by the lift and
/// tilted by the shake, against normal forces no larger than the hand can press.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LoadConfig {
    /// The mass the grasp must carry, kilograms: a worst case for the objects in hand (0:
    /// force closure alone, the paper's PFC).
    pub mass_kg: f64,
    /// The largest normal force of a contact, newtons: what a joint's torque gives at a pad.
    pub max_normal_n: f64,
    /// The lift's acceleration, m/s^2 (the simulator's `hold.lift_acceleration`).
    pub lift_acceleration: f64,
    /// The shake's amplitude, radians: the weight tilts by this about both horizontal axes.
    pub shake_angle_rad: f64,
}

impl Default for LoadConfig {
    fn default() -> Self {
        Self::off()
    }
}

impl LoadConfig {
    /// Off; when on, the SDH2's 2.1 N m proximal effort at a distal pad's centre
    /// (0.0865 + 0.034 m out) gives 17 N, and the simulator's lift and shake (2 m/s^2;
    /// 0.59 rad/s peak at 0.4 Hz is 0.235 rad).
    pub const fn off() -> Self {
        Self {
            mass_kg: 0.0,
            max_normal_n: 17.0,
            lift_acceleration: 2.0,
            shake_angle_rad: 0.235,
        }
    }

    /// The wrenches a grasp must resist (none when off).
    pub fn tasks(&self) -> Vec<Wrench> {
        if self.mass_kg <= 0.0 {
            return Vec::new();
        }
        task_wrenches(
            self.mass_kg,
            shared_types::STANDARD_GRAVITY,
            self.lift_acceleration,
            &[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            self.shake_angle_rad,
        )
    }

    /// The smallest [`load_margin`] of `contacts` with these frictions over the tasks,
    /// torques about `com` (0 where the solver reaches no verdict; [`MAX_MARGIN`] with no
    /// task); it stops at the first task below `floor`, which is then the answer: with
    /// `floor` 1, whether the contacts carry every task costs one program where they do not.
    pub(crate) fn least_margin(
        &self,
        tasks: &[Wrench],
        contacts: &[Contact],
        friction: &[f64],
        torsion_m: f64,
        com: &[f64; 3],
        floor: f64,
    ) -> f64 {
        let limits: Vec<ContactLimits> = friction
            .iter()
            .map(|&mu| ContactLimits {
                friction: mu,
                torsion_m,
                max_normal: self.max_normal_n,
                joints: Vec::new(),
            })
            .collect();
        let mut least = MAX_MARGIN;
        for task in tasks {
            least = least.min(load_margin(contacts, &limits, com, task).unwrap_or(0.0));
            if least < floor {
                break;
            }
        }
        least
    }
}

/// Unknowns per contact: normal force, two friction components, torsional friction torque.
const PER_CONTACT: usize = 4;

/// The largest load multiple the program looks for: a grasp that carries 10 times its load
/// carries it, and the bound keeps the program bounded when the load is zero.
pub const MAX_MARGIN: f64 = 10.0;

/// A joint of the finger that makes a contact: the contact's force must not need more than
/// `effort` about its axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimit {
    /// A point on the axis, metres (world).
    pub origin: [f64; 3],
    /// The unit axis.
    pub axis: [f64; 3],
    /// The joint's torque limit, N m.
    pub effort: f64,
}

/// What one contact can push with.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactLimits {
    /// Coulomb friction coefficient.
    pub friction: f64,
    /// Torsional friction torque per newton of normal force, metres (0: point contact).
    pub torsion_m: f64,
    /// The largest normal force, newtons.
    pub max_normal: f64,
    /// The finger's joints (their torques bound the force as J^T f does); may be empty.
    pub joints: Vec<JointLimit>,
}

/// Why a load margin could not be computed.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum LoadError {
    /// Contacts and limits differ in number.
    #[error("{contacts} contacts but {limits} contact limits")]
    Mismatch {
        /// Contacts given.
        contacts: usize,
        /// Limits given.
        limits: usize,
    },
    /// A number that must be finite and not negative was not.
    #[error("{field} = {value}: must be a finite number, not negative")]
    Invalid {
        /// Which one.
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// The solver did not reach a verdict.
    #[error("the load program ended {0}")]
    Solver(String),
}

/// A wrench on the object about its centre of mass: force (N) and torque (N m).
pub type Wrench = [f64; 6];

/// The task wrenches of a lift and shake for an object of `mass_kg`: its weight accelerated
/// by the lift (`lift_acceleration`, m/s^2, upward) and the weight tilted both ways about
/// each of `shake_axes` by `shake_angle` radians (the shake's amplitude), all at the centre
/// of mass.
pub fn task_wrenches(
    mass_kg: f64,
    gravity: f64,
    lift_acceleration: f64,
    shake_axes: &[[f64; 3]],
    shake_angle: f64,
) -> Vec<Wrench> {
    let down = Vector3::new(0.0, 0.0, -mass_kg * gravity);
    let lifted = down * ((gravity + lift_acceleration) / gravity);
    let mut out = vec![weight(&lifted)];
    for shake_axis in shake_axes {
        let Some(axis) = nalgebra::Unit::try_new(Vector3::from(*shake_axis), 1e-12) else {
            continue;
        };
        for sign in [1.0, -1.0] {
            let turn = nalgebra::UnitQuaternion::from_axis_angle(&axis, sign * shake_angle);
            out.push(weight(&(turn * down)));
        }
    }
    out
}

fn weight(force: &Vector3<f64>) -> Wrench {
    [force.x, force.y, force.z, 0.0, 0.0, 0.0]
}

fn check(field: &'static str, value: f64) -> Result<(), LoadError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(LoadError::Invalid { field, value })
    }
}

/// The largest multiple s (up to [`MAX_MARGIN`]) of `load` that contact forces within the
/// limits can resist, torques about `com`: the grasp carries the load when s >= 1.
pub fn load_margin(
    contacts: &[Contact],
    limits: &[ContactLimits],
    com: &[f64; 3],
    load: &Wrench,
) -> Result<f64, LoadError> {
    if contacts.len() != limits.len() {
        return Err(LoadError::Mismatch {
            contacts: contacts.len(),
            limits: limits.len(),
        });
    }
    for l in limits {
        check("friction", l.friction)?;
        check("torsion_m", l.torsion_m)?;
        check("max_normal", l.max_normal)?;
        for j in &l.joints {
            check("effort", j.effort)?;
        }
    }
    if contacts.is_empty() {
        return Ok(0.0);
    }
    let n = PER_CONTACT * contacts.len() + 1;
    let margin = n - 1;
    // Rows of A x + z = b, z in the cones below, in order.
    let mut rows: Vec<(Vec<(usize, f64)>, f64)> = Vec::new();
    // Balance: the contact wrenches plus s x load sum to zero.
    let units: Vec<[Vector3<f64>; 3]> = contacts.iter().map(force_units).collect();
    let columns: Vec<[Wrench; PER_CONTACT]> = contacts
        .iter()
        .zip(&units)
        .map(|(c, u)| contact_wrenches(c, u, com))
        .collect();
    for k in 0..6 {
        let mut row: Vec<(usize, f64)> = Vec::new();
        for (i, w) in columns.iter().enumerate() {
            for (u, unit) in w.iter().enumerate() {
                row.push((PER_CONTACT * i + u, unit[k]));
            }
        }
        row.push((margin, load[k]));
        rows.push((row, 0.0));
    }
    let mut cones: Vec<SupportedConeT<f64>> = vec![ZeroConeT(6)];
    // Non-negative rows: s <= MAX_MARGIN, and per contact 0 <= normal <= max, the torsion
    // within +-torsion_m x normal, each joint's torque within +-effort.
    let mut nonneg: Vec<(Vec<(usize, f64)>, f64)> = vec![(vec![(margin, 1.0)], MAX_MARGIN)];
    for (i, ((c, l), units)) in contacts.iter().zip(limits).zip(&units).enumerate() {
        let (a, b, t, tau) = (4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3);
        nonneg.push((vec![(a, -1.0)], 0.0));
        nonneg.push((vec![(a, 1.0)], l.max_normal));
        nonneg.push((vec![(tau, 1.0), (a, -l.torsion_m)], 0.0));
        nonneg.push((vec![(tau, -1.0), (a, -l.torsion_m)], 0.0));
        let inward = units[0];
        for j in &l.joints {
            let arm = Vector3::from(c.point) - Vector3::from(j.origin);
            let axis = Vector3::from(j.axis);
            // The torque about the axis of each unit's force (and of the torsion about n).
            let mut torque: Vec<(usize, f64)> = [a, b, t]
                .iter()
                .zip(units)
                .map(|(&var, u)| (var, axis.dot(&arm.cross(u))))
                .collect();
            torque.push((tau, axis.dot(&inward)));
            for sign in [1.0, -1.0] {
                let row = torque.iter().map(|&(v, x)| (v, sign * x)).collect();
                nonneg.push((row, j.effort));
            }
        }
    }
    cones.push(NonnegativeConeT(nonneg.len()));
    rows.extend(nonneg);
    // Friction cones: ||(friction components)|| <= friction x normal.
    for (i, l) in limits.iter().enumerate() {
        let (a, b, t) = (4 * i, 4 * i + 1, 4 * i + 2);
        rows.push((vec![(a, -l.friction)], 0.0));
        rows.push((vec![(b, -1.0)], 0.0));
        rows.push((vec![(t, -1.0)], 0.0));
        cones.push(SecondOrderConeT(3));
    }
    solve(n, margin, &rows, &cones)
}

/// A contact's unit forces: the inward normal and its two tangents.
fn force_units(c: &Contact) -> [Vector3<f64>; 3] {
    let inward = c.normal.map(|v| -v);
    let (t1, t2) = tangents(&inward);
    [inward, t1, t2].map(Vector3::from)
}

/// The object-frame wrenches of one contact's unknowns: unit inward normal force, unit
/// friction along each tangent (`units`), unit torsion about the inward normal.
fn contact_wrenches(
    c: &Contact,
    units: &[Vector3<f64>; 3],
    com: &[f64; 3],
) -> [Wrench; PER_CONTACT] {
    let [inward, t1, t2] = *units;
    let arm = Vector3::from(c.point) - Vector3::from(*com);
    let force = |f: Vector3<f64>| {
        let m = arm.cross(&f);
        [f.x, f.y, f.z, m.x, m.y, m.z]
    };
    [
        force(inward),
        force(t1),
        force(t2),
        [0.0, 0.0, 0.0, inward.x, inward.y, inward.z],
    ]
}

/// Maximises x[margin] subject to the rows; the optimum, clamped to [0, MAX_MARGIN].
fn solve(
    n: usize,
    margin: usize,
    rows: &[(Vec<(usize, f64)>, f64)],
    cones: &[SupportedConeT<f64>],
) -> Result<f64, LoadError> {
    let mut triplets: Vec<(usize, usize, f64)> = Vec::new();
    for (r, (row, _)) in rows.iter().enumerate() {
        for &(c, v) in row {
            if v != 0.0 {
                triplets.push((r, c, v));
            }
        }
    }
    triplets.sort_by_key(|&(r, c, _)| (c, r));
    let mut colptr = vec![0usize; n + 1];
    for &(_, c, _) in &triplets {
        colptr[c + 1] += 1;
    }
    for c in 0..n {
        colptr[c + 1] += colptr[c];
    }
    let rowval = triplets.iter().map(|&(r, _, _)| r).collect();
    let nzval = triplets.iter().map(|&(_, _, v)| v).collect();
    let a = CscMatrix::new(rows.len(), n, colptr, rowval, nzval);
    let p = CscMatrix::zeros((n, n));
    let mut q = vec![0.0; n];
    q[margin] = -1.0;
    let b: Vec<f64> = rows.iter().map(|(_, b)| *b).collect();
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .build()
        .map_err(|e| LoadError::Solver(e.to_string()))?;
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, cones, settings)
        .map_err(|e| LoadError::Solver(format!("{e:?}")))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            Ok(solver.solution.x[margin].clamp(0.0, MAX_MARGIN))
        }
        other => Err(LoadError::Solver(format!("{other:?}"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const G: f64 = shared_types::STANDARD_GRAVITY;

    /// Two contacts facing each other across x at +-3 cm, at the centre of mass's height.
    fn pinch() -> Vec<Contact> {
        vec![
            Contact {
                point: [0.03, 0.0, 0.0],
                normal: [1.0, 0.0, 0.0],
            },
            Contact {
                point: [-0.03, 0.0, 0.0],
                normal: [-1.0, 0.0, 0.0],
            },
        ]
    }

    fn limits(friction: f64, torsion_m: f64, max_normal: f64) -> Vec<ContactLimits> {
        vec![
            ContactLimits {
                friction,
                torsion_m,
                max_normal,
                joints: Vec::new(),
            };
            2
        ]
    }

    fn down(mass_kg: f64) -> Wrench {
        [0.0, 0.0, -mass_kg * G, 0.0, 0.0, 0.0]
    }

    #[test]
    fn a_pinch_carries_what_coulomb_says() {
        // Two fingers of 15 N at friction 1 carry 30 N; 0.5 kg weighs 4.9 N.
        let s = load_margin(&pinch(), &limits(1.0, 0.0, 15.0), &[0.0; 3], &down(0.5)).unwrap();
        assert!((s - 30.0 / (0.5 * G)).abs() < 1e-3 * s, "{s}");
        let s = load_margin(&pinch(), &limits(0.3, 0.0, 15.0), &[0.0; 3], &down(1.0)).unwrap();
        assert!((s - 9.0 / G).abs() < 1e-3, "{s}");
    }

    #[test]
    fn a_load_off_the_contact_line_needs_torsion() {
        // The weight 5 cm off the line through the contacts turns the object about it: point
        // contacts cannot resist, soft ones up to 2 x torsion x normal force.
        let com = [0.0, 0.05, 0.0];
        let point = load_margin(&pinch(), &limits(1.0, 0.0, 15.0), &com, &down(0.5)).unwrap();
        assert!(point < 1e-4, "{point}");
        let soft = load_margin(&pinch(), &limits(1.0, 0.005, 15.0), &com, &down(0.5)).unwrap();
        let expected = 2.0 * 0.005 * 15.0 / (0.5 * G * 0.05);
        assert!((soft - expected).abs() < 1e-3, "{soft} against {expected}");
    }

    #[test]
    fn a_joints_effort_bounds_the_force_at_its_lever() {
        // Each contact's finger has a joint 10 cm from it whose axis is along y: 1 N m gives
        // at most 10 N of inward force, however large max_normal.
        let mut l = limits(1.0, 0.0, 100.0);
        for (limit, x) in l.iter_mut().zip([0.03, -0.03]) {
            limit.joints.push(JointLimit {
                origin: [x, 0.0, 0.1],
                axis: [0.0, 1.0, 0.0],
                effort: 1.0,
            });
        }
        let s = load_margin(&pinch(), &l, &[0.0; 3], &down(1.0)).unwrap();
        // The friction force along z has no lever about the joint (it passes through it).
        assert!((s - 20.0 / G).abs() < 1e-2, "{s}");
    }

    #[test]
    fn the_shake_tilts_the_weight_and_the_lift_adds_to_it() {
        let w = task_wrenches(1.0, G, 2.0, &[[1.0, 0.0, 0.0]], 0.2);
        assert_eq!(w.len(), 3);
        assert!((w[0][2] + (G + 2.0)).abs() < 1e-12);
        assert!((w[1][1].abs() - G * 0.2f64.sin()).abs() < 1e-9);
        assert!((w[1][1] + w[2][1]).abs() < 1e-12);
    }

    #[test]
    fn bad_limits_are_named() {
        let mut l = limits(1.0, 0.0, 15.0);
        l[1].friction = f64::NAN;
        let err = load_margin(&pinch(), &l, &[0.0; 3], &down(1.0)).unwrap_err();
        assert!(err.to_string().contains("friction"), "{err}");
        let err = load_margin(&pinch(), &l[..1], &[0.0; 3], &down(1.0)).unwrap_err();
        assert_eq!(
            err,
            LoadError::Mismatch {
                contacts: 2,
                limits: 1
            }
        );
    }
}
