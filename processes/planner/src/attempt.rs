//! Scoring one grasp attempt from what the hand reported: the final contacts give PFC (with
//! the centre of mass and its uncertainty from the latest shape model) and the target y. An
//! attempt with a finger that found no contact scores PFC = 0, its fingertip taken from
//! forward kinematics, as in the paper.

use rand::Rng;
use shared_types::{FINGERS, FingerContact, GpisModel, HoldLoads};

use crate::config::PlannerConfig;
use crate::pfc::{ComEstimate, PfcConfig, probability_of_force_closure};
use crate::prior::Evaluation;
use crate::quality::ferrari_canny;
use crate::surface::Surface;
use crate::target::target;
use crate::wrench::{Contact, grasp_wrenches};

/// The contacts of a grasp, when every finger touched.
pub fn full_contacts(fingers: &[FingerContact; FINGERS]) -> Option<Vec<Contact>> {
    fingers
        .iter()
        .map(|f| {
            (f.valid == 1).then_some(Contact {
                point: f.point,
                normal: f.normal,
            })
        })
        .collect()
}

/// Where each finger ended: its contact point, or its fingertip when it touched nothing.
pub fn finger_points(fingers: &[FingerContact; FINGERS]) -> [[f64; 3]; FINGERS] {
    fingers.map(|f| if f.valid == 1 { f.point } else { f.fingertip })
}

/// The centre-of-mass estimate carried by a model snapshot.
pub fn com_of(model: &GpisModel) -> ComEstimate {
    ComEstimate {
        mean: model.com_mean,
        covariance: model.com_cov,
    }
}

/// Torque scale of the grasp wrenches: the largest distance from the COM to a contact.
fn torque_length(contacts: &[Contact], com: &[f64; 3]) -> f64 {
    contacts
        .iter()
        .map(|c| {
            let d = [0, 1, 2].map(|i| c.point[i] - com[i]);
            (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt()
        })
        .fold(1e-3, f64::max)
}

/// The Ferrari-Canny epsilon of the contacts a hold step made (the driver's measured points
/// and normals, its friction coefficient, torques about `com`): 0 with fewer than two.
pub fn held_epsilon(loads: &HoldLoads, com: &[f64; 3], config: &PfcConfig) -> f64 {
    let contacts = held_contacts(loads);
    if contacts.len() < 2 {
        return 0.0;
    }
    let friction = vec![held_friction(loads, config); contacts.len()];
    let length = torque_length(&contacts, com);
    ferrari_canny(&grasp_wrenches(
        &contacts,
        &friction,
        com,
        length,
        &config.cone(),
    ))
}

/// The contacts a hold step made: the driver's mean point and normal of every finger that
/// touched.
pub(crate) fn held_contacts(loads: &HoldLoads) -> Vec<Contact> {
    loads
        .fingers
        .iter()
        .filter(|f| f.contact_time > 0.0 && f.normal != [0.0; 3])
        .map(|f| Contact {
            point: f.point,
            normal: f.normal,
        })
        .collect()
}

/// The friction coefficient the driver applied in a hold step, else the model's mean.
pub(crate) fn held_friction(loads: &HoldLoads, config: &PfcConfig) -> f64 {
    if loads.friction > 0.0 {
        loads.friction
    } else {
        config.friction_mean
    }
}

/// The PFC of `contacts` on `model` under `pfc`.
pub(crate) fn pfc_on(
    contacts: &[Contact],
    model: &GpisModel,
    pfc: &PfcConfig,
    rng: &mut impl Rng,
) -> f64 {
    let com = com_of(model);
    let length = torque_length(contacts, &com.mean);
    let surface: &dyn Surface = model;
    probability_of_force_closure(contacts, &com, length, Some(surface), pfc, rng)
}

/// PFC and y of an attempt whose hand ended with `fingers`.
pub fn score(
    fingers: &[FingerContact; FINGERS],
    model: &GpisModel,
    config: &PlannerConfig,
    rng: &mut impl Rng,
) -> Evaluation {
    let pfc = full_contacts(fingers).map_or(0.0, |c| pfc_on(&c, model, &config.pfc, rng));
    Evaluation {
        pfc,
        y: target(pfc, config.lambda, model, &finger_points(fingers)),
    }
}

/// The attempt's PFC re-estimated with `holds.confirm_samples` on the same model: what picks
/// and labels the grasps tested, since the search's few-sample PFC is noisy and its best
/// values are the lucky ones. `None` when a finger missed, with 0 samples, and when no hold
/// test can ask for it (`evaluation` not stable and none drawn for calibration): it costs
/// 10x the search's PFC.
pub fn confirmed_pfc(
    fingers: &[FingerContact; FINGERS],
    evaluation: &Evaluation,
    model: &GpisModel,
    config: &PlannerConfig,
    rng: &mut impl Rng,
) -> Option<f64> {
    let holds = config.holds;
    let wanted = evaluation.pfc > shared_types::STABLE_PFC || holds.sampled > 0;
    let pfc = PfcConfig {
        samples: holds.confirm_samples,
        ..config.pfc
    };
    full_contacts(fingers)
        .filter(|_| wanted && holds.confirm_samples > 0)
        .map(|c| pfc_on(&c, model, &pfc, rng))
}

/// The score of a command the hand refused: no contact, fingertips where IK put them, and y
/// lowered by a whole grasp's worth (lambda). Those fingertips sit on the targets, near the
/// modelled surface, so unpenalised a refusal scored better than any real miss and BO kept
/// asking for the same infeasible pose (288 refusals in one 330-attempt chips-can run).
pub fn score_refused(
    fingertips: &[[f64; 3]; FINGERS],
    model: &GpisModel,
    config: &PlannerConfig,
) -> Evaluation {
    Evaluation {
        pfc: 0.0,
        y: target(0.0, config.lambda, model, fingertips) - config.lambda,
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// The shape model of a 5 cm ball resting on the table at the origin, seen all round.
    pub(crate) fn ball_model() -> Box<GpisModel> {
        let cloud: Vec<[f64; 3]> = (0..300)
            .map(|i| {
                let (a, z) = (i as f64 * 2.4, 1.0 - 2.0 * (i as f64 + 0.5) / 300.0);
                let r = (1.0 - z * z).sqrt();
                [0.05 * r * a.cos(), 0.05 * r * a.sin(), 0.05 + 0.05 * z]
            })
            .collect();
        let gpis = glance_gpis::Gpis::from_camera(&cloud, Default::default()).unwrap();
        let mut model: Box<GpisModel> = bytemuck::allocation::zeroed_box();
        glance_gpis::snapshot::write_payload(&gpis, None, &mut model);
        model
    }

    #[test]
    fn a_refusal_scores_below_a_miss_with_the_same_fingertips() {
        let model = ball_model();
        let tips = [[0.05, 0.0, 0.05], [-0.05, 0.0, 0.05], [0.0, 0.05, 0.05]];
        let mut fingers = [FingerContact::default(); FINGERS];
        for (f, t) in fingers.iter_mut().zip(tips) {
            f.fingertip = t;
        }
        let config = PlannerConfig::default();
        let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
        let miss = score(&fingers, &model, &config, &mut rng);
        let refused = score_refused(&tips, &model, &config);
        assert_eq!((miss.pfc, refused.pfc), (0.0, 0.0));
        assert!(
            (miss.y - refused.y - config.lambda).abs() < 1e-12,
            "{miss:?} {refused:?}"
        );
    }
}
