//! Keeping the search to wrist poses the arm reaches (`[reach] restrict = "arm"`): a query is
//! admitted when the arm the hand is mounted on has a configuration for its wrist pose and for
//! the approach's start behind it, each solved from the arm's ready configuration as the
//! driver solves them, and can then carry the grasp through the hold test's lift and shake
//! (a grasp the arm cannot lift is no grasp on the arm). Whether the arm's links or the hand
//! would meet the table or the object is left to the driver, which refuses such a pose with
//! its reason and the search learns to leave it.

use glance_kinematics::arm::READY_DEG;
use glance_kinematics::query::DIM;
use glance_kinematics::{ArmAngles, ArmModel, HandModel, IkSettings};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use serde::Deserialize;

/// Which wrist poses the search may ask for.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Restrict {
    /// Every pose the query box holds (a floating hand; or the driver refuses what its arm
    /// cannot reach).
    #[default]
    Any,
    /// Only poses the arm of `GLANCE_ARM_URDF` (default `configs/iiwa7.urdf`) reaches.
    Arm,
}

/// The `[reach]` table.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReachConfig {
    /// See [`Restrict`].
    pub restrict: Restrict,
    /// The configuration the arm solves every pose from, degrees: the driver's (the
    /// simulator's `[arm] ready_deg`).
    pub ready_deg: [f64; 7],
    /// How far behind the wrist pose the approach starts, along the palm's normal, metres:
    /// the driver's (the simulator's `[arm] approach_distance`).
    pub approach_distance: f64,
    /// How far the hold test lifts the wrist, metres: the driver's (the simulator's
    /// `[hold] lift_height`).
    pub lift_height: f64,
    /// The largest turn of the hold test's shake about the palm's x axis, radians: the
    /// driver's (the simulator's `2 shake_peak / (2 pi shake_frequency)`).
    pub shake_turn_rad: f64,
}

impl Default for ReachConfig {
    fn default() -> Self {
        Self {
            restrict: Restrict::Any,
            ready_deg: READY_DEG,
            approach_distance: 0.05,
            lift_height: 0.2,
            shake_turn_rad: 0.47,
        }
    }
}

/// The test a query passes to be asked for.
#[derive(Debug, Clone)]
pub struct Reach {
    arm: ArmModel,
    hand: HandModel,
    ready: ArmAngles,
    approach: f64,
    lift: f64,
    shake: f64,
}

/// Waypoints of the lift and of the shake the arm is solved at, each from the last: the
/// driver tracks the path from one configuration, so a branch that runs into a joint limit
/// half way fails here as it would there.
const HOLD_WAYPOINTS: usize = 4;

impl Reach {
    /// The test of `config` for `hand` on `arm`.
    pub fn new(config: &ReachConfig, arm: ArmModel, hand: HandModel) -> Self {
        Self {
            arm,
            hand,
            ready: config.ready_deg.map(f64::to_radians),
            approach: config.approach_distance,
            lift: config.lift_height,
            shake: config.shake_turn_rad,
        }
    }

    /// Whether the arm reaches the wrist pose of query `x` and the approach's start behind
    /// it, and carries the wrist from there through the lift and the shake.
    pub fn admits(&self, x: &[f64]) -> bool {
        let Ok(query) = <[f64; DIM]>::try_from(x) else {
            return false;
        };
        let wrist = self.hand.target_for(&query).wrist;
        let standoff = wrist * Translation3::new(0.0, 0.0, -self.approach);
        let settings = IkSettings::default();
        let Ok(grasp) = self.arm.solve(&wrist, &self.ready, &settings) else {
            return false;
        };
        if self.arm.solve(&standoff, &self.ready, &settings).is_err() {
            return false;
        }
        let mut at = grasp.joints;
        self.hold_path(&wrist).iter().all(|pose| {
            match self.arm.solve_from(pose, &at, &grasp.joints, &settings) {
                Ok(next) => {
                    at = next.joints;
                    true
                }
                Err(_) => false,
            }
        })
    }

    /// Waypoints of the hold test from the grasp's wrist pose: straight up by the lift's
    /// height, then turned about the palm's own x axis (about the palm's origin) by the
    /// shake's largest turn, as the driver moves it.
    fn hold_path(&self, wrist: &Isometry3<f64>) -> Vec<Isometry3<f64>> {
        let fraction = |k: usize| (k + 1) as f64 / HOLD_WAYPOINTS as f64;
        let lifted = |f: f64| Translation3::new(0.0, 0.0, self.lift * f) * wrist;
        let top = lifted(1.0);
        let axis = top.rotation * Vector3::x();
        let turned = |f: f64| {
            let turn = UnitQuaternion::from_scaled_axis(axis * (self.shake * f));
            Isometry3::from_parts(top.translation, turn * top.rotation)
        };
        (0..HOLD_WAYPOINTS)
            .map(|k| lifted(fraction(k)))
            .chain((0..HOLD_WAYPOINTS).map(|k| turned(fraction(k))))
            .collect()
    }
}
