//! The `gpis/model` payload: what the planner needs to evaluate the mean on its own.

use shared_types::GpisModel;

use crate::com::CentreOfMass;
use crate::model::Gpis;
use crate::support::Plane;

/// Writes the model into a (zeroed, shared-memory) payload. The caller guarantees the model
/// fits: [`crate::GpisConfig::capacity`] is at most the payload capacity.
pub fn write_payload(model: &Gpis, com: Option<&CentreOfMass>, out: &mut GpisModel) {
    let n = model.len().min(out.points.len());
    out.count = n as u32;
    out.kernel_radius = model.kernel().radius();
    for (dst, o) in out.points.iter_mut().zip(model.observations()) {
        *dst = o.point;
    }
    out.weights[..n].copy_from_slice(&model.weights()[..n]);
    out.bounds_min = model.scene().min;
    out.bounds_max = model.scene().max;
    if let Some(plane) = model.support() {
        out.support = plane.to_array();
        out.support_inlier_m = model.config().support.inlier_m;
        out.support_contact_m = model.config().support.contact_m;
        out.support_known = 1;
    }
    match com {
        Some(c) => {
            out.com_mean = c.mean;
            out.com_cov = c.covariance;
        }
        None => {
            out.com_mean = model
                .observations()
                .iter()
                .find(|o| o.kind == crate::Kind::Centroid)
                .map_or([0.0; 3], |o| o.point);
            out.com_cov = [[0.0; 3]; 3];
        }
    }
}

/// Writes where the surface is least known ([`crate::CentreOfMassGrid::uncertain_surface`])
/// into the payload, at most its capacity.
pub fn write_uncertain(uncertain: &[([f64; 3], f64)], out: &mut GpisModel) {
    let n = uncertain.len().min(out.uncertain.len());
    out.uncertain_count = n as u32;
    for (dst, (p, sd)) in out.uncertain.iter_mut().zip(uncertain) {
        *dst = [p[0], p[1], p[2], *sd];
    }
}

/// The support a payload's model stands on, with the heights within which a camera point and
/// a contact are the support's (metres); none when unknown.
pub fn payload_support(model: &GpisModel) -> Option<(Plane, f64, f64)> {
    if model.support_known != 1 {
        return None;
    }
    let plane = Plane::new(model.support)?;
    Some((plane, model.support_inlier_m, model.support_contact_m))
}

/// The mean of a payload's model at `p` (what a consumer evaluates).
pub fn payload_mean(model: &GpisModel, p: &[f64; 3]) -> f64 {
    let kernel = crate::kernel::ThinPlate::new(model.kernel_radius);
    let n = (model.count as usize).min(model.points.len());
    kernel.weighted_sum(p, model.points[..n].iter(), &model.weights[..n])
}
