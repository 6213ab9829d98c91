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
    for ((point, direction), o) in out
        .points
        .iter_mut()
        .zip(out.directions.iter_mut())
        .zip(model.observations())
    {
        *point = o.point;
        *direction = o.along.unwrap_or([0.0; 3]);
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
    model.points[..n]
        .iter()
        .zip(&model.directions[..n])
        .zip(&model.weights[..n])
        .map(|((x, u), w)| w * kernel.basis(p, x, (*u != [0.0; 3]).then_some(u)))
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::GpisConfig;
    use shared_types::Payload;

    #[test]
    fn the_payload_evaluates_the_models_mean_slopes_included() {
        let cloud: Vec<[f64; 3]> = (0..300)
            .map(|i| {
                let (a, z) = (i as f64 * 2.4, (i as f64 + 0.5) / 300.0);
                let r = (1.0 - z * z).sqrt();
                [0.05 * r * a.cos(), 0.05 * r * a.sin(), 0.05 * z]
            })
            .collect();
        let mut config = GpisConfig::default();
        config.normals.tactile = true;
        config.normals.along_normal = true;
        let mut model = Gpis::from_camera(&cloud, config).unwrap();
        model
            .add_touch([0.0, 0.0, -0.005], Some([0.0, 0.0, -1.0]))
            .unwrap();
        let mut out: Box<GpisModel> = bytemuck::allocation::zeroed_box();
        write_payload(&model, None, &mut out);
        assert_eq!(out.directions[model.len() - 1], [0.0, 0.0, -1.0]);
        out.validate().unwrap();
        for p in [[0.0, 0.0, -0.005], [0.02, -0.01, 0.04], [0.0, 0.06, 0.0]] {
            let (a, b) = (payload_mean(&out, &p), model.mean(&p));
            assert!((a - b).abs() < 1e-9 * b.abs().max(1.0), "{a} vs {b}");
        }
        out.directions[3] = [0.0, 0.5, 0.0];
        let e = out.validate().unwrap_err().to_string();
        assert!(e.contains("directions[3]"), "{e}");
    }
}
