//! Random pinches through the object's estimated centre, from the camera cloud alone: the
//! thumb's pad on the seen surface near a random camera point, finger 1's across the centre
//! at the same height, the hand from above or from the side by how deep the pinch sits below
//! the object's top. Two things make a random pinch close on the object rather than beside
//! it: the targets sit a little inside the surface, so the guarded close meets the surface
//! before it runs out of travel, and the palm's distance and swing are chosen so the distal
//! pads face the surface there (on a convex object a pad at an angle touches first with the
//! fingertip beyond its taxels, and the finger stops without sensing anything).
//!
//! The paper's baseline and BO's pre-exploration (also the `antipodal` method) are this
//! sampler with different spreads ([`Spread::PAPER`], [`Spread::ANTIPODAL`]).

use glance_kinematics::HandModel;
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

/// Swings about the grasp line the pad facing tries around the sampled one, radians.
const FACING_SWINGS: [f64; 7] = [-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3];

/// Steps of the palm distance the pad facing tries across the domain's approach range.
const FACING_APPROACH_STEPS: usize = 13;

/// A reach miss of 1 cm weighs as much as a pad turned 0.1 of the way from facing the
/// surface to edge-on (1 - cos).
const MISS_WEIGHT_PER_M: f64 = 10.0;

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
    /// rest of the query spread widely about the nominal pinch.
    pub const PAPER: Spread = Spread {
        thumb_m: 0.05,
        finger1_m: 0.02,
        finger3_m: 0.02,
        wrist_rad: [0.3, 0.5, 0.3],
    };

    /// BO's pre-exploration (and the `antipodal` method): tight about the antipodal pinch.
    pub const ANTIPODAL: Spread = Spread {
        thumb_m: 0.01,
        finger1_m: 0.01,
        finger3_m: 0.01,
        wrist_rad: [0.2, 0.3, 0.2],
    };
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

    /// The nominal pinch from `thumb` (a seen surface point) to `finger1`, from the side (a
    /// quarter turn either way, by `side`) when it sits deeper below the top than a top-down
    /// grasp reaches, then with both targets kept off the support.
    fn nominal(&self, thumb: [f64; 3], finger1: [f64; 3], side: f64) -> Vec<f64> {
        let mut x = vec![0.0; DIM];
        x[THUMB].copy_from_slice(&thumb);
        x[FINGER1].copy_from_slice(&finger1);
        if self.surface.top - thumb[2] > TOP_DOWN_REACH_M {
            x[WRIST_EULER.start + 1] = side * std::f64::consts::FRAC_PI_2;
            // From the side the palm stands upright: keep its lower edge off the support.
            let lowest = self.surface.floor + SIDE_GRASP_MIN_HEIGHT_M;
            x[THUMB.start + 2] = x[THUMB.start + 2].max(lowest);
            x[FINGER1.start + 2] = x[FINGER1.start + 2].max(lowest);
        }
        x
    }

    /// The palm distance and swing (about the sampled one) that best turn the three distal
    /// pads to face the surface normals `normals` at their targets, reach misses counted.
    fn face(&self, x: &mut [f64; DIM], normals: &[Vector3<f64>; 3]) {
        let (lo, hi) = (self.domain.lower[APPROACH], self.domain.upper[APPROACH]);
        let swing = WRIST_EULER.start + 1;
        let (swing_lo, swing_hi) = (self.domain.lower[swing], self.domain.upper[swing]);
        let sampled = x[swing];
        let mut best = (f64::INFINITY, *x);
        for step in 0..FACING_APPROACH_STEPS {
            for turn in FACING_SWINGS {
                let mut c = *x;
                c[APPROACH] = lo + (hi - lo) * step as f64 / (FACING_APPROACH_STEPS - 1) as f64;
                c[swing] = (sampled + turn).clamp(swing_lo, swing_hi);
                let target = self.hand.target_for(&c);
                let pads = self.hand.pad_poses(&target.solution.joints);
                let cost: f64 = (0..3)
                    .map(|f| {
                        let facing = (target.wrist * pads[2 * f + 1]).rotation * Vector3::z();
                        1.0 + facing.dot(&normals[f])
                            + MISS_WEIGHT_PER_M * target.solution.fingers[f].distance
                    })
                    .sum();
                if cost < best.0 {
                    best = (cost, c);
                }
            }
        }
        *x = best.1;
    }
}

/// Moves the thumb's and finger 1's targets towards each other by [`INSET_M`] each, at most
/// half their distance.
fn inset(x: &mut [f64]) {
    let thumb = Vector3::from_column_slice(&x[THUMB]);
    let finger1 = Vector3::from_column_slice(&x[FINGER1]);
    let line = finger1 - thumb;
    let shift = line * (INSET_M.min(0.5 * line.norm()) / line.norm().max(1e-9));
    x[THUMB].copy_from_slice((thumb + shift).as_slice());
    x[FINGER1].copy_from_slice((finger1 - shift).as_slice());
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
        let points = self.surface.points();
        let anchor = points[rng.random_range(0..points.len())];
        let moved: [f64; 3] = std::array::from_fn(|k| {
            anchor[k] + self.spread.thumb_m * rng.sample::<f64, _>(StandardNormal)
        });
        let side = if rng.random::<bool>() { 1.0 } else { -1.0 };
        let (thumb, finger1) = match aim {
            Some(aim) => {
                let seen = self.surface.nearest(&aim);
                if (Vector3::from(seen) - Vector3::from(aim)).norm() < SEEN_M {
                    (seen, self.surface.across(&seen))
                } else {
                    (self.surface.nearest(&self.surface.across(&aim)), aim)
                }
            }
            None => {
                let thumb = self.surface.nearest(&moved);
                (thumb, self.surface.across(&thumb))
            }
        };
        let nominal = self.nominal(thumb, finger1, side);
        let x = self.search.sample_around(&nominal);
        let normal = self.surface.normal_near(&thumb);
        let far = mirrored_normal(&normal);
        let mut query: [f64; DIM] = x.try_into().expect("12-D domain");
        inset(&mut query);
        self.face(&mut query, &[normal, far, far]);
        self.domain.clamp(&query)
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
            } else if 0.24 - height < TOP_DOWN_REACH_M - 0.03 {
                assert!(swing < 1.1, "a pinch {height} m high swings {swing} rad");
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
            // Seen from above, finger 1 is on the other side of the centre (but for pinches
            // near the can's silhouette, which the inset narrows and finger 1's spread moves).
            across += usize::from(thumb.x * finger1.x + thumb.y * finger1.y < 0.0);
        }
        assert!(
            across > 150,
            "finger 1 across the centre in {across} of 200"
        );
    }
}
