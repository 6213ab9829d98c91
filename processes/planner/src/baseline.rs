//! The paper's baseline in the grasp domain: every query a Gaussian sample over the box, with
//! the thumb held near a randomly chosen camera point (sigma_th = 0.05 m).

use rand::RngExt;
use rand_distr::StandardNormal;

use crate::domain::Domain;
use crate::query::{DIM, FINGER1, THUMB};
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
/// through the centre estimate, at the same height, from the top-down grasp frame.
#[derive(Debug, Clone)]
pub struct AntipodalSampler {
    search: GaussianSearch,
    camera: Vec<[f64; 3]>,
    centre: [f64; 3],
}

/// Spread of the pre-exploration samples: metres for targets and offsets, radians for angles.
const ANTIPODAL_SD: [f64; DIM] = [
    0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.01, 0.2, 0.3, 0.2, 0.01,
];

impl AntipodalSampler {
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
        Ok(Self {
            search,
            camera,
            centre,
        })
    }
}

impl Optimizer for AntipodalSampler {
    fn ask(&mut self) -> Vec<f64> {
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
        self.search.sample_around(&centre)
    }

    fn tell(&mut self, x: &[f64], y: f64) {
        self.search.tell(x, y);
    }

    fn best(&self) -> Option<(&[f64], f64)> {
        self.search.best()
    }
}
