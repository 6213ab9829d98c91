//! Keeping the search to wrist poses the arm reaches (`[reach] restrict = "arm"`): a query is
//! admitted when the arm the hand is mounted on has a configuration for its wrist pose and for
//! the approach's start behind it, each solved from the arm's ready configuration as the
//! driver solves them. Whether the arm's links or the hand would meet the table or the object
//! is left to the driver, which refuses such a pose with its reason and the search learns to
//! leave it.

use glance_kinematics::arm::READY_DEG;
use glance_kinematics::query::DIM;
use glance_kinematics::{ArmAngles, ArmModel, HandModel, IkSettings};
use nalgebra::Translation3;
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
}

impl Default for ReachConfig {
    fn default() -> Self {
        Self {
            restrict: Restrict::Any,
            ready_deg: READY_DEG,
            approach_distance: 0.05,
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
}

impl Reach {
    /// The test of `config` for `hand` on `arm`.
    pub fn new(config: &ReachConfig, arm: ArmModel, hand: HandModel) -> Self {
        Self {
            arm,
            hand,
            ready: config.ready_deg.map(f64::to_radians),
            approach: config.approach_distance,
        }
    }

    /// Whether the arm reaches the wrist pose of query `x` and the approach's start behind it.
    pub fn admits(&self, x: &[f64]) -> bool {
        let Ok(query) = <[f64; DIM]>::try_from(x) else {
            return false;
        };
        let wrist = self.hand.target_for(&query).wrist;
        let standoff = wrist * Translation3::new(0.0, 0.0, -self.approach);
        let settings = IkSettings::default();
        [wrist, standoff]
            .iter()
            .all(|pose| self.arm.solve(pose, &self.ready, &settings).is_ok())
    }
}
