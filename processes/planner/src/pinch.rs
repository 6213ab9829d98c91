//! Random pinches through the object's estimated centre, from the camera cloud alone: the
//! thumb's pad on sideways-facing seen surface near a random camera point, fingers 1 and 3
//! either side of the point opposite it (through the centre along the surface normal), at
//! the same height, the hand from above or from the side by the cloud's shape there (how deep
//! the point sits below the top, how high above the support, and which way the object has
//! room for two fingers side by side). Two things make a random pinch close on the object rather than beside
//! it: the targets sit a little inside the surface, so the guarded close meets the surface
//! before it runs out of travel, and the palm's distance and swing are chosen so the distal
//! pads face the surface there (on a convex object a pad at an angle touches first with the
//! fingertip beyond its taxels, and the finger stops without sensing anything).
//!
//! The paper's baseline and BO's pre-exploration (also the `antipodal` method) are this
//! sampler with different spreads ([`Spread::PAPER`], [`Spread::ANTIPODAL`]).

use glance_kinematics::HandModel;
use glance_kinematics::pad::LINK_RADIUS;
use nalgebra::Vector3;
use rand::RngExt;
use rand_distr::StandardNormal;

use crate::cloud::{CloudSurface, NoCameraPoints, mirrored_normal};
use crate::domain::Domain;
use crate::query::{APPROACH, DIM, FINGER1, FINGER3_PLANE, THUMB, WRIST_EULER};
use crate::search::{GaussianSearch, Optimizer};

/// Deepest target below the object's top that a top-down grasp reaches with the palm still
/// above the top, metres: the grasp point's distance below the palm less a palm clearance.
pub const TOP_DOWN_REACH_M: f64 = glance_kinematics::query::GRASP_POINT[2] - 0.02;

/// Lowest target above the support for a side grasp, metres: half the upright palm's height
/// (fingers 1 and 3 sit 33 mm either side of its middle, 14 mm thick) and a clearance.
pub const SIDE_GRASP_MIN_HEIGHT_M: f64 = 0.07;

/// How far inside the surface the thumb's and finger 1's targets sit, metres, at most half
/// the pinch's width each (a narrow pinch then closes on its middle).
pub const INSET_M: f64 = 0.02;

/// An aim this near a camera point counts as seen, metres: the thumb goes there.
const SEEN_M: f64 = 0.01;

/// Rounds of turning the palm to finger 1's target and moving the target by the palm's turn.
const STRADDLE_ROUNDS: usize = 3;

/// Newton rounds on the wrist's yaw that bring the thumb's flexion plane through the far point.
const YAW_ROUNDS: usize = 4;

/// The yaw step of the Newton rounds' slope, radians.
const YAW_STEP_RAD: f64 = 1e-3;

/// The far point counts as in the thumb's flexion plane this near it, metres.
const STRADDLE_TOLERANCE_M: f64 = 0.002;

/// Half spacings of fingers 1 and 3 the pad facing tries, as fractions of the fingers' own (a
/// knuckle turned in closes them to the smaller ones).
const SPACINGS: [f64; 4] = [1.0, 0.8, 0.6, 0.4];

/// Swings about the grasp line the pad facing tries around the sampled one, radians.
const FACING_SWINGS: [f64; 7] = [-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3];

/// Steps of the palm distance the pad facing tries across the domain's approach range.
const FACING_APPROACH_STEPS: usize = 13;

/// A reach miss of 1 cm weighs as much as a pad turned 0.1 of the way from facing the
/// surface to edge-on (1 - cos).
const MISS_WEIGHT_PER_M: f64 = 10.0;

/// A fingertip 1 cm into the support weighs as much as three pads edge-on: the hand refuses
/// a pose that starts a link inside the table.
const FLOOR_WEIGHT_PER_M: f64 = 300.0;

/// Spread of a pinch sampler's Gaussian draws about the nominal pinch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spread {
    /// The thumb's point about the random camera point, metres per axis, before it is moved
    /// to the nearest camera point (onto the seen surface).
    pub thumb_m: f64,
    /// Finger 1's target about the thumb's mirror, metres per axis.
    pub finger1_m: f64,
    /// Finger 3's in-plane offsets, metres.
    pub finger3_m: f64,
    /// Wrist roll, pitch and yaw, radians.
    pub wrist_rad: [f64; 3],
}

impl Spread {
    /// The paper's baseline: the thumb about a random camera point with sigma_th = 5 cm, the
    /// swing about the grasp line spread widely (top, oblique and side grasps).
    pub const PAPER: Spread = Spread {
        thumb_m: 0.05,
        finger1_m: 0.01,
        finger3_m: 0.01,
        wrist_rad: [0.2, 0.5, 0.2],
    };

    /// BO's pre-exploration (and the `antipodal` method): tight about the antipodal pinch.
    pub const ANTIPODAL: Spread = Spread {
        thumb_m: 0.01,
        finger1_m: 0.01,
        finger3_m: 0.01,
        wrist_rad: [0.2, 0.3, 0.2],
    };
}

/// A pinch being drawn: the query and the far point finger 1's target follows.
#[derive(Debug, Clone, Copy)]
struct Pinch {
    x: [f64; DIM],
    /// Where the fingers opposite the thumb close: the point across the centre or an aim.
    far: Vector3<f64>,
    /// Whether fingers 1 and 3 close either side of `far` (else finger 1 on it).
    straddle: bool,
    /// How far either side of `far` they close, metres.
    spacing: f64,
}

/// Random pinches through the centre with the pads facing the surface.
#[derive(Debug, Clone)]
pub struct PinchSampler {
    search: GaussianSearch,
    domain: Domain,
    surface: CloudSurface,
    hand: HandModel,
    spread: Spread,
}

impl PinchSampler {
    /// Pinches over `domain` for `hand` on the object seen as `camera` around `centre`, with
    /// `spread`; refuses an empty cloud.
    pub fn new(
        domain: Domain,
        camera: Vec<[f64; 3]>,
        centre: [f64; 3],
        hand: HandModel,
        spread: Spread,
        seed: u64,
    ) -> Result<Self, NoCameraPoints> {
        let surface = CloudSurface::new(camera, centre)?;
        let mut sd = vec![0.0; DIM];
        for d in FINGER1 {
            sd[d] = spread.finger1_m;
        }
        for d in FINGER3_PLANE {
            sd[d] = spread.finger3_m;
        }
        for (k, d) in WRIST_EULER.enumerate() {
            sd[d] = spread.wrist_rad[k];
        }
        Ok(Self {
            search: GaussianSearch::new(domain.clone(), vec![0.0; DIM], sd, seed),
            domain,
            surface,
            hand,
            spread,
        })
    }

    /// The nominal pinch from `thumb` (a seen point on surface facing sideways) through the
    /// centre, from above or from the side (a quarter turn either way, by `side`), by the
    /// cloud's shape there: from the side when the point sits deeper below the top than a
    /// top-down grasp reaches, from above when it sits too low for the upright palm, and
    /// otherwise the way the object has room for fingers 1 and 3 side by side (`prefer_side`
    /// when it has room both ways). `far` puts finger 1's target there instead of beside the
    /// point across the centre.
    fn nominal(
        &self,
        thumb: [f64; 3],
        far: Option<[f64; 3]>,
        side: f64,
        prefer_side: bool,
    ) -> Pinch {
        let depth = self.surface.top - thumb[2];
        let lowest = self.surface.floor + SIDE_GRASP_MIN_HEIGHT_M;
        let from_above = || self.pinch(thumb, far, 0.0);
        let from_side = || {
            // From the side the palm stands upright: keep its lower edge off the support.
            let raised = [thumb[0], thumb[1], thumb[2].max(lowest)];
            let far = far.map(|f| [f[0], f[1], f[2].max(lowest)]);
            self.pinch(raised, far, side * std::f64::consts::FRAC_PI_2)
        };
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

    /// The pinch from `thumb` with the palm swung by `swing` about the grasp line, towards
    /// `far` or, without it, the [`CloudSurface::opposite`] point.
    fn pinch(&self, thumb: [f64; 3], far: Option<[f64; 3]>, swing: f64) -> Pinch {
        let mut x = [0.0; DIM];
        x[THUMB].copy_from_slice(&thumb);
        x[WRIST_EULER.start + 1] = swing;
        let mut pinch = Pinch {
            x,
            far: Vector3::from(far.unwrap_or_else(|| self.surface.opposite(&thumb))),
            straddle: far.is_none(),
            spacing: self.hand.finger1_offset(),
        };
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
    fn place_finger1(&self, pinch: &mut Pinch) {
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
    fn face(&self, pinch: &mut Pinch, thumb_normal: &Vector3<f64>) {
        let (lo, hi) = (self.domain.lower[APPROACH], self.domain.upper[APPROACH]);
        let swing = WRIST_EULER.start + 1;
        let (swing_lo, swing_hi) = (self.domain.lower[swing], self.domain.upper[swing]);
        let sampled = pinch.x[swing];
        let spacings: &[f64] = if pinch.straddle { &SPACINGS } else { &[1.0] };
        let mut best = (f64::INFINITY, pinch.x);
        for turn in FACING_SWINGS {
            for &spacing in spacings {
                // The swing turns the palm about the thumb-finger 1 line: finger 1 moves again.
                let mut placed = Pinch {
                    spacing: spacing * self.hand.finger1_offset(),
                    ..*pinch
                };
                placed.x[swing] = (sampled + turn).clamp(swing_lo, swing_hi);
                self.place_finger1(&mut placed);
                let finger1 = Vector3::from_column_slice(&placed.x[FINGER1]);
                let finger3 = placed.far * 2.0 - finger1;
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
    /// reach miss and how far its tip starts below the support, weighted.
    fn facing_cost(&self, x: &[f64; DIM], normals: &[Vector3<f64>; 3]) -> f64 {
        let target = self.hand.target_for(x);
        let pads = self.hand.pad_poses(&target.solution.joints);
        let tips = self.hand.fingertips(&target.solution.joints);
        let clear = self.surface.floor + LINK_RADIUS;
        (0..3)
            .map(|f| {
                let facing = (target.wrist * pads[2 * f + 1]).rotation * Vector3::z();
                let below = (clear - (target.wrist * tips[f]).z).max(0.0);
                1.0 + facing.dot(&normals[f])
                    + MISS_WEIGHT_PER_M * target.solution.fingers[f].distance
                    + FLOOR_WEIGHT_PER_M * below
            })
            .sum()
    }
}

/// Moves the thumb's target and the far point towards each other by [`INSET_M`] each, at
/// most half their distance.
fn inset(pinch: &mut Pinch) {
    let thumb = Vector3::from_column_slice(&pinch.x[THUMB]);
    let line = pinch.far - thumb;
    let shift = line * (INSET_M.min(0.5 * line.norm()) / line.norm().max(1e-9));
    pinch.x[THUMB].copy_from_slice((thumb + shift).as_slice());
    pinch.far -= shift;
}

impl PinchSampler {
    /// A pinch that touches `aim` (a point the shape model may have on its surface): the
    /// thumb there when the camera saw it, else finger 1 there with the thumb on the seen
    /// point across the centre from it; spread, inset and faced as every pinch is.
    pub fn ask_towards(&mut self, aim: [f64; 3]) -> Vec<f64> {
        self.draw(Some(aim))
    }

    /// The pinch through `aim` ([`PinchSampler::ask_towards`]), or from a random camera point.
    fn draw(&mut self, aim: Option<[f64; 3]>) -> Vec<f64> {
        self.search.begin_ask();
        let rng = self.search.rng();
        let anchors = self.surface.anchors();
        let anchor = anchors[rng.random_range(0..anchors.len())];
        let moved: [f64; 3] = std::array::from_fn(|k| {
            anchor[k] + self.spread.thumb_m * rng.sample::<f64, _>(StandardNormal)
        });
        let side = if rng.random::<bool>() { 1.0 } else { -1.0 };
        let prefer_side = rng.random::<bool>();
        let (thumb, far) = match aim {
            Some(aim) => {
                let seen = self.surface.nearest(&aim);
                if (Vector3::from(seen) - Vector3::from(aim)).norm() < SEEN_M {
                    (seen, None)
                } else {
                    (self.surface.nearest(&self.surface.across(&aim)), Some(aim))
                }
            }
            None => (self.surface.nearest_anchor(&moved), None),
        };
        let nominal = self.nominal(thumb, far, side, prefer_side);
        let x = self.search.sample_around(&nominal.x);
        // Finger 1's spread moves the far point; the rest of the query's spread stays.
        let moved_by = Vector3::from_column_slice(&x[FINGER1])
            - Vector3::from_column_slice(&nominal.x[FINGER1]);
        let mut pinch = Pinch {
            x: x.try_into().expect("12-D domain"),
            far: nominal.far + moved_by,
            ..nominal
        };
        inset(&mut pinch);
        self.face(&mut pinch, &self.surface.normal_near(&thumb));
        self.domain.clamp(&pinch.x)
    }
}

impl Optimizer for PinchSampler {
    fn ask(&mut self) -> Vec<f64> {
        self.draw(None)
    }

    fn tell(&mut self, x: &[f64], y: f64) {
        self.search.tell(x, y);
    }

    fn best(&self) -> Option<(&[f64], f64)> {
        self.search.best()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::trial::grasp_domain;

    /// The near half of a can 75 mm across and 242 mm tall, seen from +x.
    fn tall_cloud() -> Vec<[f64; 3]> {
        (0..400)
            .map(|i| {
                let a = (i % 20) as f64 / 19.0 * std::f64::consts::PI - std::f64::consts::FRAC_PI_2;
                let z = 0.005 + 0.235 * (i / 20) as f64 / 19.0;
                [0.0375 * a.cos(), 0.0375 * a.sin(), z]
            })
            .collect()
    }

    fn sampler(spread: Spread) -> PinchSampler {
        let camera = tall_cloud();
        let domain = grasp_domain(&camera).unwrap();
        let hand = HandModel::sdh2().unwrap();
        PinchSampler::new(domain, camera, [0.0, 0.0, 0.12], hand, spread, 5).unwrap()
    }

    #[test]
    fn deep_pinches_come_from_the_side_and_stay_off_the_support() {
        let mut sampler = sampler(Spread::ANTIPODAL);
        let (mut side, mut above) = (0, 0);
        for _ in 0..200 {
            let x = sampler.ask();
            // Each ask's draws follow from the grasps told so far, as in a trial.
            sampler.tell(&x, 0.0);
            let swing = x[WRIST_EULER.start + 1].abs();
            let height = x[THUMB.start + 2];
            if 0.24 - height > TOP_DOWN_REACH_M + 0.03 {
                assert!(
                    swing > 0.5,
                    "a pinch {height} m high swings only {swing} rad"
                );
                assert!(height > 0.005 + SIDE_GRASP_MIN_HEIGHT_M - 0.04, "{height}");
                side += 1;
            } else if 0.24 - height < TOP_DOWN_REACH_M - 0.03 && swing < 1.1 {
                // Near the top the can has room for the fingers either way.
                above += 1;
            }
        }
        assert!(side > 60 && above > 15, "side {side}, above {above}");
    }

    #[test]
    fn the_paper_spread_keeps_the_thumb_on_the_seen_surface_and_finger_1_across() {
        let mut sampler = sampler(Spread::PAPER);
        let camera = tall_cloud();
        let mut across = 0;
        for _ in 0..200 {
            let x = sampler.ask();
            sampler.tell(&x, 0.0);
            let thumb = Vector3::from_column_slice(&x[THUMB]);
            let finger1 = Vector3::from_column_slice(&x[FINGER1]);
            // Inset from a camera point by at most INSET_M along the grasp line.
            let to_cloud = camera
                .iter()
                .map(|c| (Vector3::new(c[0], c[1], c[2]) - thumb).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                to_cloud < INSET_M + 0.005,
                "thumb {to_cloud} m from the cloud"
            );
            // Seen from above, finger 1 lies from the thumb towards the centre and beyond
            // (the inset brings both 2 cm into a can 3.75 cm in radius, so finger 1's 2 cm
            // spread may take it back past the centre).
            let outward = Vector3::new(thumb.x, thumb.y, 0.0);
            across += usize::from((finger1 - thumb).dot(&outward) < 0.0);
        }
        assert!(
            across > 150,
            "finger 1 across the centre in {across} of 200"
        );
    }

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
    fn fingers_1_and_3_close_either_side_of_the_point_across_from_the_thumb() {
        let sampler = sampler(Spread::ANTIPODAL);
        let hand = HandModel::sdh2().unwrap();
        for (thumb, swing) in [([0.0375, 0.0, 0.2], 0.0), ([0.0, 0.0375, 0.12], 1.0)] {
            let x = sampler.pinch(thumb, None, swing).x;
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

    #[test]
    fn a_face_narrower_than_the_finger_spacing_is_pinched_from_the_side() {
        let camera = narrow_face();
        let domain = grasp_domain(&camera).unwrap();
        let hand = HandModel::sdh2().unwrap();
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
        let domain = grasp_domain(&wide).unwrap();
        let hand = HandModel::sdh2().unwrap();
        let sampler =
            PinchSampler::new(domain, wide, [0.0, 0.0, 0.088], hand, Spread::ANTIPODAL, 1).unwrap();
        let x = sampler.nominal([0.0, -0.047, 0.12], None, 1.0, false).x;
        assert_eq!(x[WRIST_EULER.start + 1], 0.0);
    }
}
