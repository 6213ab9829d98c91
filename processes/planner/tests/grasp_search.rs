//! The grasp-domain pieces: the target against a GPIS model and its payload snapshot, and
//! pre-exploration priors seeding BO (the pinch samplers have their own tests in `pinch`).

use bytemuck::Zeroable;
use glance_gpis::{Gpis, GpisConfig, snapshot};
use glance_planner::{
    BayesOpt, BoConfig, Domain, Evaluation, GaussianSearch, PriorConfig, pre_explore, target,
};
use shared_types::GpisModel;

fn sphere_cloud() -> Vec<[f64; 3]> {
    (0..600)
        .map(|i| {
            let (a, z) = (i as f64 * 2.399, 1.0 - 2.0 * (i as f64 + 0.5) / 600.0);
            let r = (1.0 - z * z).sqrt();
            [0.05 * r * a.cos(), 0.05 * r * a.sin(), 0.05 * z]
        })
        .collect()
}

#[test]
fn target_rewards_quality_and_penalises_fingertips_off_the_surface() {
    let model = Gpis::from_camera(&sphere_cloud(), GpisConfig::default()).unwrap();
    let on = [[0.05, 0.0, 0.0], [-0.05, 0.0, 0.0], [0.0, 0.05, 0.0]];
    let off = [[0.09, 0.0, 0.0], [-0.05, 0.0, 0.0], [0.0, 0.05, 0.0]];
    let y_on = target(0.8, 1.0, &model, &on);
    let y_off = target(0.8, 1.0, &model, &off);
    assert!((y_on - 0.8).abs() < 0.01, "{y_on}");
    assert!(y_off < y_on - 0.01, "{y_off} vs {y_on}");
    let mut payload: Box<GpisModel> = bytemuck::allocation::zeroed_box();
    snapshot::write_payload(&model, None, &mut payload);
    let from_payload = target(0.8, 1.0, payload.as_ref(), &off);
    assert!(
        (from_payload - y_off).abs() < 1e-12,
        "the snapshot gives the same target"
    );
    assert_eq!(GpisModel::zeroed().count, 0);
}

#[test]
fn pre_exploration_stops_at_three_good_grasps_and_seeds_bo() {
    let domain = Domain::new(vec![0.0; 3], vec![1.0; 3]).unwrap();
    let evaluate = |x: &[f64]| {
        let pfc = (1.0 - x.iter().map(|v| (v - 0.5).powi(2)).sum::<f64>() * 4.0).max(0.0);
        Evaluation { pfc, y: pfc }
    };
    let mut sampler = GaussianSearch::centred(domain.clone(), 3);
    let prior = pre_explore(&mut sampler, evaluate, &PriorConfig::default());
    assert!(prior.complete);
    assert_eq!(prior.good, 3);
    assert!(
        prior.grasps.last().unwrap().1.pfc > 0.4,
        "it stops at the third good grasp"
    );
    let mut bo = BayesOpt::new(domain, BoConfig::default(), 1);
    glance_planner::prior::seed(&mut bo, &prior);
    assert_eq!(bo.surrogate().len(), prior.grasps.len());
    let hopeless = pre_explore(
        &mut GaussianSearch::centred(Domain::new(vec![0.0], vec![1.0]).unwrap(), 1),
        |_| Evaluation { pfc: 0.0, y: 0.0 },
        &PriorConfig {
            max_attempts: 5,
            ..PriorConfig::default()
        },
    );
    assert!(!hopeless.complete && hopeless.grasps.len() == 5);
}
