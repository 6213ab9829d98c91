//! The tripod a pinch closes in: fingers 1 and 3 either side of the far point, the wrist's yaw
//! turned so that the thumb opposes their middle, and the targets inset into the surface.

use nalgebra::Vector3;

use super::PinchSampler;
use crate::query::{DIM, FINGER1, FINGER3_PLANE, THUMB, WRIST_EULER};

/// How far inside the surface the thumb's and finger 1's targets sit, metres, at most half
/// the pinch's width each (a narrow pinch then closes on its middle).
pub const INSET_M: f64 = 0.02;

/// Rounds of turning the palm to finger 1's target and moving the target by the palm's turn.
const STRADDLE_ROUNDS: usize = 3;

/// Newton rounds on the wrist's yaw that bring the thumb's flexion plane through the far point.
const YAW_ROUNDS: usize = 4;

/// The yaw step of the Newton rounds' slope, radians.
const YAW_STEP_RAD: f64 = 1e-3;

/// The far point counts as in the thumb's flexion plane this near it, metres.
const STRADDLE_TOLERANCE_M: f64 = 0.002;

/// A pinch being drawn: the query and the far point finger 1's target follows.
#[derive(Debug, Clone, Copy)]
pub(super) struct Pinch {
    pub(super) x: [f64; DIM],
    /// Where the fingers opposite the thumb close: the point across the centre or an aim.
    pub(super) far: Vector3<f64>,
    /// Whether fingers 1 and 3 close either side of `far` (else finger 1 on it).
    pub(super) straddle: bool,
    /// How far either side of `far` they close, metres.
    pub(super) spacing: f64,
    /// How far the thumb's target and the far point were raised above the surface points
    /// they came from, metres (to keep the palm or the fingertips off the support): the pads
    /// then meet the surface below their centres, where its normals are taken.
    pub(super) raised: [f64; 2],
    /// The lowest the thumb's target and the far point may sit, metres.
    pub(super) lowest: f64,
    /// Whether the palm stays level: a top-down pinch held above the support, whose fingers
    /// reach down about as far as they go, so that a palm rolled or swung about the grasp
    /// line would take one of them into the support or out of reach.
    pub(super) level: bool,
}

impl PinchSampler {
    /// The pinch from `thumb` with the palm swung by `swing` about the grasp line, towards
    /// `far` or, without it, the [`opposite`](crate::cloud::CloudSurface::opposite) point (on an object lower than
    /// `lowest`, [`opposite_on_flat`](crate::cloud::CloudSurface::opposite_on_flat)), both targets raised to `lowest` when
    /// they sit below it.
    pub(super) fn pinch(
        &self,
        thumb: [f64; 3],
        far: Option<[f64; 3]>,
        swing: f64,
        lowest: f64,
    ) -> Pinch {
        let mut x = [0.0; DIM];
        x[THUMB].copy_from_slice(&thumb);
        x[WRIST_EULER.start + 1] = swing;
        let mut pinch = Pinch {
            x,
            far: Vector3::from(far.unwrap_or_else(|| {
                // Lower than the pads sit, the object lies flat and its top is seen whole.
                if self.surface.top < lowest {
                    self.surface.opposite_on_flat(&thumb)
                } else {
                    self.surface.opposite(&thumb)
                }
            })),
            straddle: far.is_none(),
            spacing: self.hand.finger1_offset(),
            raised: [0.0; 2],
            lowest,
            level: false,
        };
        pinch.keep_above_lowest();
        pinch.level = swing == 0.0 && pinch.raised[1] > 0.0;
        self.place_finger1(&mut pinch);
        pinch
    }

    /// Sets finger 1's target from the pinch's far point: there, or beside it by the pinch's
    /// half spacing along the palm's x axis, with the wrist's yaw turned so that the thumb's
    /// flexion plane passes through the far point. Fingers 1 and 3 then close either side of
    /// it and the thumb opposes the middle of the two, as in a tripod grasp, instead of finger
    /// 1 alone with finger 3 a finger spacing off to the side; a spacing below the fingers'
    /// own turns the knuckle so the two close in (on a round object their pads then face its
    /// surface). When no yaw in the domain does it, the fingers keep their own spacing.
    pub(super) fn place_finger1(&self, pinch: &mut Pinch) {
        pinch.x[FINGER1].copy_from_slice(pinch.far.as_slice());
        if !pinch.straddle {
            return;
        }
        let yaw = WRIST_EULER.start + 2;
        let (yaw_lo, yaw_hi) = (self.domain.lower[yaw], self.domain.upper[yaw]);
        let sampled = *pinch;
        for _ in 0..YAW_ROUNDS {
            let miss = self.settle_finger1(pinch);
            if miss.abs() < STRADDLE_TOLERANCE_M {
                return;
            }
            let mut nudged = *pinch;
            nudged.x[yaw] += YAW_STEP_RAD;
            let slope = (self.settle_finger1(&mut nudged) - miss) / YAW_STEP_RAD;
            if slope.abs() < 1e-6 {
                break;
            }
            pinch.x[yaw] = (pinch.x[yaw] - miss / slope).clamp(yaw_lo, yaw_hi);
        }
        if self.settle_finger1(pinch).abs() >= STRADDLE_TOLERANCE_M {
            *pinch = Pinch {
                spacing: self.hand.finger1_offset(),
                ..sampled
            };
            self.settle_finger1(pinch);
        }
    }

    /// Moves finger 1's target to the far point plus the half spacing along the palm's x axis
    /// (which turns with the target, so a few rounds), and says how far the far point then
    /// lies off the thumb's flexion plane, metres.
    fn settle_finger1(&self, pinch: &mut Pinch) -> f64 {
        let mut palm_x = Vector3::x();
        for _ in 0..STRADDLE_ROUNDS {
            palm_x = self.hand.target_for(&pinch.x).wrist.rotation * Vector3::x();
            pinch.x[FINGER1].copy_from_slice((pinch.far + palm_x * pinch.spacing).as_slice());
        }
        let thumb = Vector3::from_column_slice(&pinch.x[THUMB]);
        (pinch.far - thumb).dot(&palm_x)
    }
}

impl Pinch {
    /// Raises the thumb's target and the far point to the pinch's lowest height where they
    /// sit below it, and keeps finger 3 from reaching deeper than finger 1 there.
    pub(super) fn keep_above_lowest(&mut self) {
        let up = [self.x[THUMB.start + 2], self.far.z].map(|z| (self.lowest - z).max(0.0));
        self.x[THUMB.start + 2] += up[0];
        self.far.z += up[1];
        self.raised = [self.raised[0] + up[0], self.raised[1] + up[1]];
        if self.raised[1] > 0.0 {
            // The offset runs along finger 3's rest direction: positive is deeper.
            let depth = FINGER3_PLANE.start + 1;
            self.x[depth] = self.x[depth].min(0.0);
        }
    }
}

/// Moves the thumb's target and the far point towards each other by [`INSET_M`] each, at
/// most half their distance.
pub(super) fn inset(pinch: &mut Pinch) {
    let thumb = Vector3::from_column_slice(&pinch.x[THUMB]);
    let line = pinch.far - thumb;
    let shift = line * (INSET_M.min(0.5 * line.norm()) / line.norm().max(1e-9));
    pinch.x[THUMB].copy_from_slice((thumb + shift).as_slice());
    pinch.far -= shift;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Spread;
    use crate::pinch::tests::sampler;
    use glance_kinematics::HandModel;

    #[test]
    fn fingers_1_and_3_close_either_side_of_the_point_across_from_the_thumb() {
        let sampler = sampler(Spread::ANTIPODAL);
        let hand = HandModel::sdh2().unwrap();
        for (thumb, swing) in [([0.0375, 0.0, 0.2], 0.0), ([0.0, 0.0375, 0.12], 1.0)] {
            let x = sampler.pinch(thumb, None, swing, 0.0).x;
            let target = hand.target_for(&x);
            let reached = |f: usize| target.wrist * target.solution.fingers[f].reached;
            assert!(
                target.solution.max_distance() < 0.003,
                "{:?}",
                target.solution
            );
            let middle = nalgebra::center(&reached(1), &reached(2));
            let across = Vector3::from(sampler.surface.opposite(&thumb));
            assert!(
                (middle.coords - across).norm() < 0.005,
                "fingers 1 and 3 meet about {middle:?}, not {across:?}"
            );
            let spacing = (reached(1) - reached(2)).norm();
            assert!(
                (spacing - 2.0 * hand.finger1_offset()).abs() < 0.005,
                "{spacing}"
            );
        }
    }
}
