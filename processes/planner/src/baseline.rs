//! The paper's baseline in the grasp domain: every query a Gaussian sample over the box, with
//! the thumb held near a randomly chosen camera point (sigma_th = 0.05 m).

use rand::RngExt;
use rand_distr::StandardNormal;

use crate::domain::Domain;
use crate::query::THUMB;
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
