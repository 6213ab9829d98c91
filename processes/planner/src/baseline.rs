//! The paper's baseline in the grasp domain: every query a Gaussian sample over the box, with
//! the thumb held near a randomly chosen camera point (sigma_th = 0.05 m).

use rand::RngExt;
use rand_distr::StandardNormal;

use crate::domain::Domain;
use crate::query::{DIM, FINGER1, THUMB, WRIST_EULER};
use crate::search::{GaussianSearch, Optimizer};

/// Thumb spread around the chosen camera point, metres.
pub const THUMB_SD_M: f64 = 0.05;

/// Gaussian grasp sampling with the thumb near the camera cloud.
#[derive(Debug, Clone)]
pub struct GraspBaseline {
    search: GaussianSearch,
    camera: Vec<[f64; 3]>,
    thumb_sd: f64,
}

/// The camera cloud was empty: the thumb has nothing to be near.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("the grasp baseline needs at least one camera point")]
pub struct NoCameraPoints;

impl GraspBaseline {
    /// The baseline over `domain`, its thumb near a point of `camera`; refuses an empty cloud.
    pub fn new(domain: Domain, camera: Vec<[f64; 3]>, seed: u64) -> Result<Self, NoCameraPoints> {
        if camera.is_empty() {
            return Err(NoCameraPoints);
        }
        Ok(Self {
            search: GaussianSearch::centred(domain, seed),
            camera,
            thumb_sd: THUMB_SD_M,
        })
    }
}

impl Optimizer for GraspBaseline {
    fn ask(&mut self) -> Vec<f64> {
        let mut x = self.search.ask();
        let rng = self.search.rng();
        let anchor = self.camera[rng.random_range(0..self.camera.len())];
        for (i, d) in THUMB.enumerate() {
            x[d] = anchor[i] + self.thumb_sd * rng.sample::<f64, _>(StandardNormal);
        }
        x
    }

    fn tell(&mut self, x: &[f64], y: f64) {
        self.search.tell(x, y);
    }

    fn best(&self) -> Option<(&[f64], f64)> {
        self.search.best()
    }
}

/// Pre-exploration grasps for the BO prior: Gaussian samples around an antipodal pinch, the
/// thumb's target at a random camera point and finger 1's mirrored through the vertical line
/// through the centre estimate, at the same height. The hand comes from above when the
/// fingers reach that deep below the object's top, else from the side (swung a quarter turn
/// about the grasp line, either way), so the palm never starts inside a tall object.
#[derive(Debug, Clone)]
pub struct AntipodalSampler {
    search: GaussianSearch,
    camera: Vec<[f64; 3]>,
    centre: [f64; 3],
    /// The highest and lowest camera points: the object's top as seen, and its support.
    top: f64,
    floor: f64,
}

/// Deepest target below the object's top that a top-down grasp reaches with the palm still
/// above the top, metres: the grasp point's distance below the palm less a palm clearance.
pub const TOP_DOWN_REACH_M: f64 = glance_kinematics::query::GRASP_POINT[2] - 0.02;

/// Lowest target above the support for a side grasp, metres: half the upright palm's height
/// (fingers 1 and 3 sit 33 mm either side of its middle, 14 mm thick) and a clearance.
pub const SIDE_GRASP_MIN_HEIGHT_M: f64 = 0.07;

/// Spread of the pre-exploration samples: metres for targets and offsets, radians for angles.
const ANTIPODAL_SD: [f64; DIM] = [
    0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.2, 0.3, 0.2, 0.01,
];

impl AntipodalSampler {
    /// The antipodal sampler of BO's pre-exploration.
    pub fn new(
        domain: Domain,
        camera: Vec<[f64; 3]>,
        centre: [f64; 3],
        seed: u64,
    ) -> Result<Self, NoCameraPoints> {
        if camera.is_empty() {
            return Err(NoCameraPoints);
        }
        let search = GaussianSearch::new(domain, vec![0.0; DIM], ANTIPODAL_SD.to_vec(), seed);
        let top = camera
            .iter()
            .map(|p| p[2])
            .fold(f64::NEG_INFINITY, f64::max);
        let floor = camera.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min);
        Ok(Self {
            search,
            camera,
            centre,
            top,
            floor,
        })
    }
}

impl Optimizer for AntipodalSampler {
    fn ask(&mut self) -> Vec<f64> {
        self.search.begin_ask();
        let rng = self.search.rng();
        let thumb = self.camera[rng.random_range(0..self.camera.len())];
        let mut centre = vec![0.0; DIM];
        for (k, d) in THUMB.enumerate() {
            centre[d] = thumb[k];
        }
        let mirror = [
            2.0 * self.centre[0] - thumb[0],
            2.0 * self.centre[1] - thumb[1],
            thumb[2],
        ];
        for (k, d) in FINGER1.enumerate() {
            centre[d] = mirror[k];
        }
        if self.top - thumb[2] > TOP_DOWN_REACH_M {
            let side = if rng.random::<bool>() { 1.0 } else { -1.0 };
            centre[WRIST_EULER.start + 1] = side * std::f64::consts::FRAC_PI_2;
            // From the side the palm stands upright: keep its lower edge off the support.
            let lowest = self.floor + SIDE_GRASP_MIN_HEIGHT_M;
            centre[THUMB.start + 2] = centre[THUMB.start + 2].max(lowest);
            centre[FINGER1.start + 2] = centre[FINGER1.start + 2].max(lowest);
        }
        self.search.sample_around(&centre)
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

    #[test]
    fn deep_pinches_come_from_the_side_and_stay_off_the_support() {
        let camera = tall_cloud();
        let domain = grasp_domain(&camera).unwrap();
        let mut sampler = AntipodalSampler::new(domain, camera, [0.01, 0.0, 0.12], 5).unwrap();
        let (mut side, mut above) = (0, 0);
        for _ in 0..300 {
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
        assert!(side > 100 && above > 20, "side {side}, above {above}");
    }
}
