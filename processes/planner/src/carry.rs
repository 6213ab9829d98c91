//! Whether a tested grasp carries the object: once the driver has weighed it (a hold step's
//! `weight`), the contacts the test's squeeze made are rated with the load-aware PFC against
//! that mass, and their unperturbed load margin says how much more force the hand would need.
//! The search cannot know the mass before the first lift; this rating, made where the mass is
//! known, is what the hold tests' calibration measures.

use rand::Rng;
use shared_types::{CarryRating, GpisModel, HoldLoads, HoldSteps, STANDARD_GRAVITY};

use crate::attempt::{held_contacts, held_friction, pfc_on};
use crate::config::PlannerConfig;
use crate::load::LoadConfig;
use crate::pfc::PfcConfig;

/// The object's mass from the first weight the driver reported in `steps` (the trial's hold
/// steps in order), else the planner's configured estimate; `None` when neither is known.
pub fn rated_mass<'a>(
    steps: impl IntoIterator<Item = &'a HoldSteps>,
    config: &LoadConfig,
) -> Option<f64> {
    steps
        .into_iter()
        .flat_map(|s| [s.squeeze.weight, s.lift.weight, s.shake.weight])
        .find(|&w| w > 0.0)
        .map(|w| w / STANDARD_GRAVITY)
        .or((config.mass_kg > 0.0).then_some(config.mass_kg))
}

/// The [`CarryRating`] of the contacts of `squeeze` on `model` for an object of `mass_kg`:
/// PFC with `holds.confirm_samples` samples, each counting only when it carries the load;
/// zeros with fewer than two contacts.
pub fn rate(
    squeeze: &HoldLoads,
    model: &GpisModel,
    config: &PlannerConfig,
    mass_kg: f64,
    rng: &mut impl Rng,
) -> CarryRating {
    let contacts = held_contacts(squeeze);
    if contacts.len() < 2 {
        return CarryRating {
            mass_kg,
            ..CarryRating::default()
        };
    }
    let pfc = PfcConfig {
        samples: match config.holds.confirm_samples {
            0 => config.pfc.samples,
            n => n,
        },
        load: LoadConfig {
            mass_kg,
            ..config.pfc.load
        },
        ..config.pfc
    };
    let friction = vec![held_friction(squeeze, &pfc); contacts.len()];
    let margin = pfc.load.least_margin(
        &pfc.load.tasks(),
        &contacts,
        &friction,
        pfc.torsion_m,
        &model.com_mean,
        0.0,
    );
    CarryRating {
        mass_kg,
        pfc: pfc_on(&contacts, model, &pfc, rng),
        margin,
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use shared_types::FingerLoad;

    use super::*;
    use crate::attempt::tests::ball_model;

    /// A squeeze of the ball by three fingers at its equator, 120 degrees apart.
    fn squeeze() -> HoldLoads {
        let mut loads = HoldLoads {
            friction: 1.0,
            ..HoldLoads::default()
        };
        for (k, f) in loads.fingers.iter_mut().enumerate() {
            let a = k as f64 * std::f64::consts::TAU / 3.0;
            let (c, s) = (a.cos(), a.sin());
            *f = FingerLoad {
                contact_time: 1.0,
                point: [0.05 * c, 0.05 * s, 0.05],
                normal: [c, s, 0.0],
                ..FingerLoad::default()
            };
        }
        loads
    }

    fn rated(mass_kg: f64) -> CarryRating {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        rate(
            &squeeze(),
            &ball_model(),
            &PlannerConfig::default(),
            mass_kg,
            &mut rng,
        )
    }

    #[test]
    fn a_grasp_carries_a_light_ball_and_not_one_beyond_the_hands_force() {
        let light = rated(0.2);
        assert!(light.pfc >= 0.8 && light.margin >= 1.0, "{light:?}");
        let heavy = rated(20.0);
        assert!(heavy.pfc == 0.0 && heavy.margin < 1.0, "{heavy:?}");
        // The margin is the multiple of the load the contacts carry: twice the mass, half.
        let (two, four) = (rated(2.0).margin, rated(4.0).margin);
        assert!((two / four - 2.0).abs() < 0.01, "{two} {four}");
        // One contact left: nothing is rated as carrying.
        let mut one = squeeze();
        one.fingers[1].contact_time = 0.0;
        one.fingers[2].contact_time = 0.0;
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let c = rate(
            &one,
            &ball_model(),
            &PlannerConfig::default(),
            0.2,
            &mut rng,
        );
        assert_eq!((c.pfc, c.margin, c.mass_kg), (0.0, 0.0, 0.2));
    }

    #[test]
    fn the_mass_is_the_first_weight_the_driver_reported_else_the_configured_one() {
        let mut first = HoldSteps::default();
        first.lift.weight = 2.0 * STANDARD_GRAVITY;
        let mut second = HoldSteps::default();
        second.squeeze.weight = 5.0 * STANDARD_GRAVITY;
        let unweighed = HoldSteps::default();
        let off = LoadConfig::off();
        let mass =
            |steps: &[&HoldSteps], config: &LoadConfig| rated_mass(steps.iter().copied(), config);
        assert_eq!(mass(&[&unweighed, &first, &second], &off), Some(2.0));
        assert_eq!(mass(&[&unweighed], &off), None);
        let guess = LoadConfig {
            mass_kg: 1.2,
            ..off
        };
        assert_eq!(mass(&[&unweighed], &guess), Some(1.2));
    }
}
