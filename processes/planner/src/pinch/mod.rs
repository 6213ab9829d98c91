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
use nalgebra::Vector3;
use rand::RngExt;
use rand_distr::StandardNormal;

use crate::cloud::{CloudSurface, NoCameraPoints};
use crate::domain::Domain;
use crate::query::{DIM, FINGER1, FINGER3_PLANE, WRIST_EULER};
use crate::search::{GaussianSearch, Optimizer};

mod approach;
mod facing;
mod tripod;

pub use approach::{
    SIDE_GRASP_MIN_HEIGHT_M, TIP_CLEARANCE_M, TOP_DOWN_REACH_M, pads_above_support,
};
pub use tripod::INSET_M;
use tripod::{Pinch, inset};

/// An aim this near a camera point counts as seen, metres: the thumb goes there.
const SEEN_M: f64 = 0.01;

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
        self.draw_on(aim)
    }

    /// Another pinch from the ask's draws so far (a redraw of a pinch that was not admitted).
    fn draw_on(&mut self, aim: Option<[f64; 3]>) -> Vec<f64> {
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
        let mut x = self.search.sample_around(&nominal.x);
        if nominal.level {
            // Neither rolled nor swung: both would take a finger deeper than it reaches.
            x[WRIST_EULER.start] = 0.0;
            x[WRIST_EULER.start + 1] = 0.0;
        }
        // Finger 1's spread moves the far point; the rest of the query's spread stays.
        let moved_by = Vector3::from_column_slice(&x[FINGER1])
            - Vector3::from_column_slice(&nominal.x[FINGER1]);
        let mut pinch = Pinch {
            x: x.try_into().expect("12-D domain"),
            far: nominal.far + moved_by,
            ..nominal
        };
        pinch.keep_above_lowest();
        inset(&mut pinch);
        self.face(&mut pinch, &self.surface.normal_near(&thumb));
        self.domain.clamp(&pinch.x)
    }
}

impl Optimizer for PinchSampler {
    fn ask(&mut self) -> Vec<f64> {
        self.draw(None)
    }

    /// Pinches drawn on from the ask's stream until one is admitted.
    fn ask_within(&mut self, admissible: &dyn Fn(&[f64]) -> bool) -> Vec<f64> {
        let first = self.draw(None);
        if admissible(&first) {
            return first;
        }
        (1..crate::search::ADMISSIBLE_TRIES)
            .map(|_| self.draw_on(None))
            .find(|x| admissible(x))
            .unwrap_or(first)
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
    use crate::query::THUMB;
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

    pub(super) fn sampler(spread: Spread) -> PinchSampler {
        let camera = tall_cloud();
        let hand = HandModel::sdh2().unwrap();
        let domain = grasp_domain(&camera, &hand).unwrap();
        PinchSampler::new(domain, camera, [0.0, 0.0, 0.12], hand, spread, 5).unwrap()
    }

    #[test]
    fn a_pinch_not_admitted_is_drawn_again_from_the_same_ask() {
        let mut sampler = sampler(Spread::PAPER);
        let first = sampler.clone().ask();
        assert_eq!(sampler.clone().ask_within(&|_| true), first);
        let thumb_low = first[THUMB][2] < 0.12;
        let admitted = |x: &[f64]| (x[THUMB][2] < 0.12) != thumb_low;
        let drawn = sampler.clone().ask_within(&admitted);
        assert!(admitted(&drawn), "{drawn:?}");
        assert_eq!(sampler.clone().ask_within(&admitted), drawn);
        assert_eq!(sampler.ask_within(&|_| false), first);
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
}
