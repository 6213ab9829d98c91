//! Scoring one grasp attempt from what the hand reported: the final contacts give PFC (with
//! the centre of mass and its uncertainty from the latest shape model) and the target y. An
//! attempt with a finger that found no contact scores PFC = 0, its fingertip taken from
//! forward kinematics, as in the paper.

use rand::Rng;
use shared_types::{FINGERS, FingerContact, GpisModel};

use crate::config::PlannerConfig;
use crate::pfc::{ComEstimate, probability_of_force_closure};
use crate::prior::Evaluation;
use crate::surface::Surface;
use crate::target::target;
use crate::wrench::Contact;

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

/// PFC and y of an attempt whose hand ended with `fingers`.
pub fn score(
    fingers: &[FingerContact; FINGERS],
    model: &GpisModel,
    config: &PlannerConfig,
    rng: &mut impl Rng,
) -> Evaluation {
    let com = com_of(model);
    let pfc = match full_contacts(fingers) {
        Some(contacts) => {
            let length = torque_length(&contacts, &com.mean);
            let surface: &dyn Surface = model;
            probability_of_force_closure(&contacts, &com, length, Some(surface), &config.pfc, rng)
        }
        None => 0.0,
    };
    Evaluation {
        pfc,
        y: target(pfc, config.lambda, model, &finger_points(fingers)),
    }
}

/// The score of a command the hand refused: no contact, fingertips where IK put them.
pub fn score_refused(
    fingertips: &[[f64; 3]; FINGERS],
    model: &GpisModel,
    config: &PlannerConfig,
) -> Evaluation {
    Evaluation {
        pfc: 0.0,
        y: target(0.0, config.lambda, model, fingertips),
    }
}
