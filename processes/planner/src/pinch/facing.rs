//! Turning a pinch's pads to face the surface: the palm's distance, the swing about the grasp
//! line and the spacing of fingers 1 and 3 chosen on a grid so that each distal pad faces the
//! surface at its target (on a convex object a pad at an angle touches first with the
//! fingertip beyond its taxels, and the finger stops without sensing anything).

use glance_kinematics::pad::LINK_RADIUS;
use nalgebra::Vector3;

use super::{Pinch, PinchSampler};
use crate::cloud::mirrored_normal;
use crate::query::{APPROACH, DIM, FINGER1, WRIST_EULER};

/// Half spacings of fingers 1 and 3 the pad facing tries, as fractions of the fingers' own (a
/// knuckle turned in closes them to the smaller ones).
const SPACINGS: [f64; 4] = [1.0, 0.8, 0.6, 0.4];

/// Swings about the grasp line the pad facing tries around the sampled one, radians.
const FACING_SWINGS: [f64; 7] = [-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3];

/// The largest swing the pad facing gives a level pinch, radians: finger 1 or 3 then sits
/// 3 mm lower than the other.
const LEVEL_SWING_RAD: f64 = 0.1;

/// Steps of the palm distance the pad facing tries across the domain's approach range.
const FACING_APPROACH_STEPS: usize = 25;

/// A reach miss of 1 cm weighs as much as a pad turned 0.1 of the way from facing the
/// surface to edge-on (1 - cos).
const MISS_WEIGHT_PER_M: f64 = 10.0;

/// A fingertip 1 cm into the support weighs as much as three pads edge-on: the hand refuses
/// a pose that starts a link inside the table.
const FLOOR_WEIGHT_PER_M: f64 = 300.0;

impl PinchSampler {
    /// The seen surface's normal on the far side at `target`: the normal at the seen point
    /// across the centre from it, mirrored.
    fn far_normal(&self, target: &Vector3<f64>) -> Vector3<f64> {
        mirrored_normal(
            &self
                .surface
                .normal_near(&self.surface.across(&[target.x, target.y, target.z])),
        )
    }

    /// The palm distance, swing (about the sampled one) and spacing of fingers 1 and 3 that
    /// best turn the three distal pads to face the surface at their targets (`thumb_normal`
    /// at the thumb's, the far side's from the cloud's mirror), reach misses counted and no
    /// fingertip below the support.
    pub(super) fn face(&self, pinch: &mut Pinch, thumb_normal: &Vector3<f64>) {
        let (lo, hi) = (self.domain.lower[APPROACH], self.domain.upper[APPROACH]);
        let swing = WRIST_EULER.start + 1;
        let (swing_lo, swing_hi) = (self.domain.lower[swing], self.domain.upper[swing]);
        let sampled = pinch.x[swing];
        let spacings: &[f64] = if pinch.straddle { &SPACINGS } else { &[1.0] };
        let mut best = (f64::INFINITY, pinch.x);
        let turns = FACING_SWINGS
            .into_iter()
            .filter(|t| !pinch.level || t.abs() <= LEVEL_SWING_RAD);
        for turn in turns {
            for &spacing in spacings {
                // The swing turns the palm about the thumb-finger 1 line: finger 1 moves again.
                let mut placed = Pinch {
                    spacing: spacing * self.hand.finger1_offset(),
                    ..*pinch
                };
                placed.x[swing] = (sampled + turn).clamp(swing_lo, swing_hi);
                self.place_finger1(&mut placed);
                // The normals where the pads meet the surface, below targets that were raised.
                let lowered = Vector3::z() * placed.raised[1];
                let finger1 = Vector3::from_column_slice(&placed.x[FINGER1]) - lowered;
                let finger3 = (placed.far - lowered) * 2.0 - finger1;
                let normals = [
                    *thumb_normal,
                    self.far_normal(&finger1),
                    self.far_normal(&finger3),
                ];
                for step in 0..FACING_APPROACH_STEPS {
                    let mut c = placed.x;
                    c[APPROACH] = lo + (hi - lo) * step as f64 / (FACING_APPROACH_STEPS - 1) as f64;
                    let cost = self.facing_cost(&c, &normals);
                    if cost < best.0 {
                        best = (cost, c);
                    }
                }
            }
        }
        pinch.x = best.1;
    }

    /// How badly query `x` meets the surface of normals `normals` at its three targets: per
    /// finger, 0 for a distal pad facing the surface square on to 2 for facing away, plus its
    /// reach miss and how far the rim of its fingertip dips below the support, weighted (the
    /// targets of a top-down pinch leave it [`TIP_CLEARANCE_M`](super::TIP_CLEARANCE_M) of room).
    fn facing_cost(&self, x: &[f64; DIM], normals: &[Vector3<f64>; 3]) -> f64 {
        let target = self.hand.target_for(x);
        let pads = self.hand.pad_poses(&target.solution.joints);
        let tips = self.hand.fingertips(&target.solution.joints);
        let clear = self.surface.floor;
        (0..3)
            .map(|f| {
                let pad = (target.wrist * pads[2 * f + 1]).rotation;
                let facing = pad * Vector3::z();
                // The link's end is a disc across its axis: tilted, its rim dips below the tip.
                let along = pad * Vector3::y();
                let rim = LINK_RADIUS * (1.0 - along.z * along.z).max(0.0).sqrt();
                let below = (clear + rim - (target.wrist * tips[f]).z).max(0.0);
                1.0 + facing.dot(&normals[f])
                    + MISS_WEIGHT_PER_M * target.solution.fingers[f].distance
                    + FLOOR_WEIGHT_PER_M * below
            })
            .sum()
    }
}
