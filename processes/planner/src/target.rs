//! The BO target y = lambda * PFC - sum_i f_IS(x_Fi)^2: quality, with a penalty for fingertips
//! off the modelled surface.

use glance_gpis::Gpis;
use shared_types::GpisModel;

/// Something that gives the implicit-surface mean at a point.
pub trait ImplicitMean {
    /// The implicit surface's mean at `p` (0 on the surface).
    fn mean_at(&self, p: &[f64; 3]) -> f64;
}

impl ImplicitMean for Gpis {
    fn mean_at(&self, p: &[f64; 3]) -> f64 {
        self.mean(p)
    }
}

/// A `gpis/model` snapshot, as the planner process receives it.
impl ImplicitMean for GpisModel {
    fn mean_at(&self, p: &[f64; 3]) -> f64 {
        glance_gpis::snapshot::payload_mean(self, p)
    }
}

/// y for an attempt: `lambda` weighs PFC against the squared surface means at the fingertips.
pub fn target(pfc: f64, lambda: f64, surface: &impl ImplicitMean, fingertips: &[[f64; 3]]) -> f64 {
    lambda * pfc
        - fingertips
            .iter()
            .map(|p| surface.mean_at(p).powi(2))
            .sum::<f64>()
}
