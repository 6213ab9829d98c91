//! What the fingers did to the object during a squeeze, lift or shake, as the driver measured
//! it: so a hold that failed says whether the force was missing, a finger lost its contact,
//! or the object slid over the pads. A driver without a sensor for a field leaves it 0.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};

use crate::FINGERS;
use crate::error::{Checker, Field, ValidationError};

/// One finger's load on the object over a hold step.
#[repr(C)]
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable, ZeroCopySend, Serialize, Deserialize,
)]
#[type_name("glance::FingerLoad")]
pub struct FingerLoad {
    /// Fraction of the step's time the finger pushed on the object, 0 to 1.
    pub contact_time: f64,
    /// Mean normal force while it touched, newtons.
    pub normal_force: f64,
    /// The largest normal force over 10 ms (a simulator's: over 10 of its steps) during the
    /// step, newtons: what the finger held, without a collision's instant (0 in results
    /// written before it existed).
    #[serde(default)]
    pub peak_normal_force: f64,
    /// The largest torques its contact forces put on its proximal and distal joints (J^T f),
    /// over 10 ms as `peak_normal_force`, N m: within the joints' efforts when the hand makes
    /// the force (0 unknown).
    #[serde(default)]
    pub joint_torques: [f64; 2],
    /// Mean friction force over the pad while it touched, newtons.
    pub tangential_force: f64,
    /// How far the object slid over the pad while it touched, metres: the largest distance,
    /// in the pad's frame, of the object's point that was under the pad when the contact
    /// began from where it was then (a contact lost and made again starts afresh; 0 in
    /// results written before it existed).
    #[serde(default)]
    pub slip_distance: f64,
    /// Deepest overlap of finger and object, metres (a simulator's; 0 from hardware).
    pub penetration: f64,
    /// Mean contact point while it touched, world frame, metres.
    pub point: [f64; 3],
    /// Mean contact normal, pointing out of the object (zero when it never touched).
    pub normal: [f64; 3],
}

/// The loads of one hold step and the grasp's friction capacity against the load.
#[repr(C)]
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable, ZeroCopySend, Serialize, Deserialize,
)]
#[type_name("glance::HoldLoads")]
pub struct HoldLoads {
    /// Per finger: thumb, finger 1, finger 3.
    pub fingers: [FingerLoad; FINGERS],
    /// Sum of friction coefficient x mean normal force over the fingers, newtons.
    pub friction_capacity: f64,
    /// The object's weight, newtons (0 when the driver does not know it).
    pub weight: f64,
    /// The friction coefficient the driver applied at the pads (0 when unknown).
    pub friction: f64,
    /// Ferrari-Canny epsilon of the contacts made (filled by whoever scores them; 0 unknown).
    pub epsilon: f64,
    /// The farthest the palm strayed from the step's path, metres: an arm's tracking error
    /// (0 for a floating hand, for a squeeze, or unknown).
    #[serde(default)]
    pub tracking: f64,
    /// 1 when the arm could not follow the step's path to its end and stopped where it got
    /// to, so the step failed though the object may still be in the hand (0 otherwise).
    #[serde(default)]
    pub cut_short: u32,
    /// Keeps the layout free of padding.
    #[serde(skip)]
    pub reserved: u32,
}

/// Standard gravity, m/s^2: a driver reports an object's weight in newtons, the grasp
/// models and the report turn it into kilograms and back with this.
pub const STANDARD_GRAVITY: f64 = 9.81;

/// Whether a tested grasp carries the object it holds: its PFC counting a sample only when
/// the contacts also resist the lift's and shake's loads of `mass_kg` with forces the hand
/// makes, and the nominal contacts' load margin (all 0: not rated).
#[repr(C)]
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable, ZeroCopySend, Serialize, Deserialize,
)]
#[type_name("glance::CarryRating")]
pub struct CarryRating {
    /// The mass rated against, kilograms: the weight the driver measured, else the planner's
    /// configured estimate.
    pub mass_kg: f64,
    /// The load-aware PFC of the contacts the test's squeeze made, 0 to 1.
    pub pfc: f64,
    /// The largest multiple of the load those contacts carry with the hand's force limit,
    /// unperturbed (1 or more: they carry it; 0.5: they would need twice the force).
    pub margin: f64,
}

impl CarryRating {
    /// Checks the rating: a mass and margin finite and not negative, a PFC in 0..1.
    pub fn validate(&self, check: &Checker) -> Result<(), ValidationError> {
        check.range(Field::new("carry.mass_kg"), self.mass_kg, 0.0, f64::MAX)?;
        check.range(Field::new("carry.pfc"), self.pfc, 0.0, 1.0)?;
        check.range(Field::new("carry.margin"), self.margin, 0.0, f64::MAX)
    }

    /// Whether the grasp was rated (a mass was known).
    pub fn is_rated(&self) -> bool {
        self.mass_kg > 0.0
    }
}

/// The loads of the three steps of a hold test.
#[repr(C)]
#[derive(
    Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable, ZeroCopySend, Serialize, Deserialize,
)]
#[type_name("glance::HoldSteps")]
pub struct HoldSteps {
    /// The squeeze (the object standing on the table).
    pub squeeze: HoldLoads,
    /// The lift.
    pub lift: HoldLoads,
    /// The shake (zeros when the lift lost the object).
    pub shake: HoldLoads,
}

impl HoldSteps {
    /// Checks the three steps' loads.
    pub fn validate(&self, check: &Checker) -> Result<(), ValidationError> {
        self.squeeze.validate(check, &HoldFields::SQUEEZE)?;
        self.lift.validate(check, &HoldFields::LIFT)?;
        self.shake.validate(check, &HoldFields::SHAKE)
    }
}

/// The names a [`HoldLoads`] check gives its fields, one set per hold step.
#[derive(Debug, Clone, Copy)]
pub struct HoldFields {
    contact_time: &'static str,
    forces: &'static str,
    point: &'static str,
    normal: &'static str,
    grasp: &'static str,
}

macro_rules! hold_fields {
    ($step:literal) => {
        HoldFields {
            contact_time: concat!($step, ".fingers.contact_time"),
            forces: concat!($step, ".fingers.forces"),
            point: concat!($step, ".fingers.point"),
            normal: concat!($step, ".fingers.normal"),
            grasp: concat!($step, ".capacity"),
        }
    };
}

impl HoldFields {
    /// Fields of the squeeze's loads.
    pub const SQUEEZE: Self = hold_fields!("squeeze");
    /// Fields of the lift's loads.
    pub const LIFT: Self = hold_fields!("lift");
    /// Fields of the shake's loads.
    pub const SHAKE: Self = hold_fields!("shake");
    /// Fields of a hand state's loads.
    pub const STATE: Self = hold_fields!("loads");
}

impl HoldLoads {
    /// Checks every field: fractions in 0..1, forces, speeds and depths finite and not
    /// negative, points and normals finite.
    pub fn validate(&self, check: &Checker, names: &HoldFields) -> Result<(), ValidationError> {
        for (i, f) in self.fingers.iter().enumerate() {
            check.range(Field::at(names.contact_time, i), f.contact_time, 0.0, 1.0)?;
            for v in [
                f.normal_force,
                f.peak_normal_force,
                f.joint_torques[0],
                f.joint_torques[1],
                f.tangential_force,
                f.slip_distance,
                f.penetration,
            ] {
                check.range(Field::at(names.forces, i), v, 0.0, f64::MAX)?;
            }
            check.finite(Field::at(names.point, i), &f.point)?;
            check.finite(Field::at(names.normal, i), &f.normal)?;
        }
        for v in [
            self.friction_capacity,
            self.weight,
            self.friction,
            self.tracking,
        ] {
            check.range(Field::new(names.grasp), v, 0.0, f64::MAX)?;
        }
        check.range(Field::new(names.grasp), f64::from(self.cut_short), 0.0, 1.0)?;
        check.finite(Field::new(names.grasp), &[self.epsilon])
    }

    /// Friction capacity over weight: at least 1 for the grasp to carry the object by
    /// friction alone (infinite when the weight is unknown).
    pub fn capacity_ratio(&self) -> f64 {
        if self.weight > 0.0 {
            self.friction_capacity / self.weight
        } else {
            f64::INFINITY
        }
    }
}

impl HoldLoads {
    /// Why this step (a lift or shake) failed, read from its loads and those of the squeeze
    /// before it: an arm that could not follow the path, else fingers that held the object
    /// in the squeeze and lost it, else friction
    /// capacity below the weight, else the finger whose pad the object slid over furthest.
    pub fn failure_reason(&self, squeeze: &HoldLoads) -> String {
        if self.cut_short == 1 {
            return format!(
                "the arm could not follow the path (the palm {:.1} mm off it where it stopped)",
                self.tracking * 1e3
            );
        }
        let names = ["thumb", "finger 1", "finger 3"];
        let lost: Vec<&str> = self
            .fingers
            .iter()
            .zip(&squeeze.fingers)
            .zip(names)
            .filter(|((now, before), _)| before.contact_time >= 0.5 && now.contact_time < 0.5)
            .map(|(_, n)| n)
            .collect();
        if !lost.is_empty() {
            return format!("lost contact: {}", lost.join(", "));
        }
        if self.capacity_ratio() < 1.0 {
            return format!(
                "friction capacity {:.1} N below the weight {:.1} N",
                self.friction_capacity, self.weight
            );
        }
        let (slip, name) = self
            .fingers
            .iter()
            .zip(names)
            .map(|(f, n)| (f.slip_distance, n))
            .fold((0.0, "no finger"), |a, b| if b.0 > a.0 { b } else { a });
        format!("slid over the pads ({name} by {:.1} mm)", slip * 1e3)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn touching(slid_m: f64) -> FingerLoad {
        FingerLoad {
            contact_time: 1.0,
            normal_force: 15.0,
            slip_distance: slid_m,
            ..FingerLoad::default()
        }
    }

    #[test]
    fn a_hold_that_kept_its_contacts_and_capacity_is_blamed_on_the_furthest_slide() {
        let loads = HoldLoads {
            fingers: [touching(0.002), touching(0.035), touching(0.001)],
            friction_capacity: 45.0,
            weight: 10.0,
            friction: 1.0,
            ..HoldLoads::default()
        };
        assert_eq!(
            loads.failure_reason(&loads),
            "slid over the pads (finger 1 by 35.0 mm)"
        );
    }

    #[test]
    fn results_written_before_the_slip_distance_and_joint_torques_read_them_as_unknown() {
        let old = r#"{"contact_time":1.0,"normal_force":15.0,"tangential_force":2.0,
            "slip_speed":0.19,"penetration":0.001,"point":[0,0,0],"normal":[1,0,0]}"#;
        let load: FingerLoad = serde_json::from_str(old).unwrap();
        assert_eq!(load.slip_distance, 0.0);
        assert_eq!(load.peak_normal_force, 0.0);
        assert_eq!(load.joint_torques, [0.0, 0.0]);
        assert_eq!(load.normal_force, 15.0);
    }
}
