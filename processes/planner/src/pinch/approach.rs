//! Which way the hand comes to a pinch: from above or from the side, by the cloud's shape at
//! the thumb's point (how deep it sits below the top, how high above the support, and which
//! way the object has room for fingers 1 and 3 side by side).

use nalgebra::Vector3;

use super::{Pinch, PinchSampler};

/// Deepest target below the object's top that a top-down grasp reaches with the palm still
/// above the top, metres: the grasp point's distance below the palm less a palm clearance.
pub const TOP_DOWN_REACH_M: f64 = glance_kinematics::query::GRASP_POINT[2] - 0.02;

/// Lowest target above the support for a side grasp, metres: half the upright palm's height
/// (fingers 1 and 3 sit 33 mm either side of its middle, 14 mm thick) and a clearance.
pub const SIDE_GRASP_MIN_HEIGHT_M: f64 = 0.07;

/// How far above the support the fingertips of a top-down pinch stay, metres.
pub const TIP_CLEARANCE_M: f64 = 0.004;

/// How high above the support `hand`'s top-down pinch holds its distal pad centres, metres:
/// with the distal links upright, the fingertips [`TIP_CLEARANCE_M`] above it.
pub fn pads_above_support(hand: &glance_kinematics::HandModel) -> f64 {
    TIP_CLEARANCE_M + hand.pad_above_tip()
}

impl PinchSampler {
    /// The nominal pinch from `thumb` (a seen point on surface facing sideways) through the
    /// centre, from above or from the side (a quarter turn either way, by `side`), by the
    /// cloud's shape there: from the side when the point sits deeper below the top than a
    /// top-down grasp reaches, from above when it sits too low for the upright palm, and
    /// otherwise the way the object has room for fingers 1 and 3 side by side (`prefer_side`
    /// when it has room both ways). `far` puts finger 1's target there instead of beside the
    /// point across the centre.
    pub(super) fn nominal(
        &self,
        thumb: [f64; 3],
        far: Option<[f64; 3]>,
        side: f64,
        prefer_side: bool,
    ) -> Pinch {
        let depth = self.surface.top - thumb[2];
        let lowest = self.surface.floor + SIDE_GRASP_MIN_HEIGHT_M;
        let from_above = || self.pinch(thumb, far, 0.0, self.lowest_from_above());
        // From the side the palm stands upright: keep its lower edge off the support.
        let from_side = || self.pinch(thumb, far, side * std::f64::consts::FRAC_PI_2, lowest);
        if depth > TOP_DOWN_REACH_M {
            return from_side();
        }
        if thumb[2] < lowest {
            return from_above();
        }
        let (above, beside) = (from_above(), from_side());
        let half = self.hand.finger1_offset().abs();
        let room = |p: &Pinch| {
            let palm_x = self.hand.target_for(&p.x).wrist.rotation * Vector3::x();
            self.surface.reach_along(&thumb, &palm_x)
        };
        let (room_above, room_beside) = (room(&above), room(&beside));
        let side_wins = if room_above >= half && room_beside >= half {
            prefer_side
        } else {
            room_beside > room_above
        };
        if side_wins { beside } else { above }
    }

    /// The lowest distal pad centre of a top-down pinch, metres: with the distal links
    /// upright, the fingertips [`TIP_CLEARANCE_M`] above the support. On an object lower than
    /// that (lying flat) the pads meet it below their centres, and a target lower still would
    /// put the fingertips into the support or, reached for from further away, out of reach.
    fn lowest_from_above(&self) -> f64 {
        self.surface.floor + pads_above_support(&self.hand)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Spread;
    use crate::query::{THUMB, WRIST_EULER};
    use crate::search::Optimizer;
    use crate::trial::grasp_domain;
    use glance_kinematics::HandModel;

    /// The face of a box 94 mm deep, 49 mm wide and 176 mm tall that a camera on +x sees.
    fn narrow_face() -> Vec<[f64; 3]> {
        (0..20)
            .flat_map(|i| {
                (0..60).map(move |j| {
                    [
                        0.047,
                        -0.0245 + 0.049 * i as f64 / 19.0,
                        0.176 * j as f64 / 59.0,
                    ]
                })
            })
            .collect()
    }

    #[test]
    fn a_face_narrower_than_the_finger_spacing_is_pinched_from_the_side() {
        let camera = narrow_face();
        let hand = HandModel::sdh2().unwrap();
        let domain = grasp_domain(&camera, &hand).unwrap();
        let sampler = PinchSampler::new(
            domain,
            camera,
            [0.0, 0.0, 0.088],
            hand,
            Spread::ANTIPODAL,
            1,
        )
        .unwrap();
        for prefer_side in [false, true] {
            let x = sampler
                .nominal([0.047, 0.0, 0.12], None, 1.0, prefer_side)
                .x;
            assert!(
                (x[WRIST_EULER.start + 1].abs() - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
                "swing {}",
                x[WRIST_EULER.start + 1]
            );
        }
        // Across the 94 mm face the fingers fit side by side from above, which the sampler
        // then takes when asked to prefer it.
        let wide: Vec<[f64; 3]> = narrow_face()
            .iter()
            .map(|p| [p[1] * 94.0 / 49.0, -p[0], p[2]])
            .collect();
        let hand = HandModel::sdh2().unwrap();
        let domain = grasp_domain(&wide, &hand).unwrap();
        let sampler =
            PinchSampler::new(domain, wide, [0.0, 0.0, 0.088], hand, Spread::ANTIPODAL, 1).unwrap();
        let x = sampler.nominal([0.0, -0.047, 0.12], None, 1.0, false).x;
        assert_eq!(x[WRIST_EULER.start + 1], 0.0);
    }

    #[test]
    fn a_bar_lying_flat_is_pinched_level_from_above_with_the_fingertips_off_the_support() {
        let (camera, centre) = crate::cloud::tests::flat_bar();
        let floor = camera.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
        let hand = HandModel::sdh2().unwrap();
        for spread in [Spread::ANTIPODAL, Spread::PAPER] {
            let domain = grasp_domain(&camera, &hand).unwrap();
            let mut sampler =
                PinchSampler::new(domain, camera.clone(), centre, hand.clone(), spread, 3).unwrap();
            let mut good = 0;
            for _ in 0..100 {
                let x = sampler.ask();
                sampler.tell(&x, 0.0);
                assert_eq!(x[WRIST_EULER.start], 0.0, "rolled: {x:?}");
                let pads = floor + pads_above_support(&hand);
                assert!(
                    x[THUMB.start + 2] >= pads - 1e-9,
                    "the thumb's pad low: {x:?}"
                );
                assert!(x[WRIST_EULER.start + 1].abs() <= 0.1 + 1e-9, "swung: {x:?}");
                let target = hand.target_for(&x.clone().try_into().unwrap());
                let lowest_tip = hand
                    .fingertips(&target.solution.joints)
                    .iter()
                    .map(|t| (target.wrist * t).z)
                    .fold(f64::INFINITY, f64::min);
                // Half the inset short still meets the surface.
                let reaches = target.solution.max_distance() < 0.5 * crate::pinch::INSET_M;
                good += usize::from(reaches && lowest_tip > floor);
            }
            // Out of reach, or a fingertip in the support, was every pinch's fate before.
            assert!(
                good >= 90,
                "{spread:?}: {good} of 100 reach with the tips clear"
            );
        }
    }
}
