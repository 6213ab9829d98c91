//! The grasp-domain pieces: the target against a GPIS model and its payload snapshot, the
//! baseline's thumb near the camera cloud, and pre-exploration priors seeding BO.

use bytemuck::Zeroable;
use glance_gpis::{Gpis, GpisConfig, snapshot};
use glance_planner::query::{DIM, THUMB};
use glance_planner::{
    BayesOpt, BoConfig, Domain, Evaluation, GaussianSearch, GraspBaseline, Optimizer, PriorConfig,
    pre_explore, target,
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

fn grasp_domain() -> Domain {
    let mut lower = vec![-0.15; DIM];
    let mut upper = vec![0.15; DIM];
    for d in 8..11 {
        lower[d] = -std::f64::consts::PI;
        upper[d] = std::f64::consts::PI;
    }
    lower[11] = 0.0;
    upper[11] = 0.05;
    Domain::new(lower, upper).unwrap()
}

#[test]
fn the_baseline_keeps_the_thumb_near_camera_points() {
    let camera = sphere_cloud();
    let mut baseline = GraspBaseline::new(grasp_domain(), camera.clone(), 7).unwrap();
    let mut distances: Vec<f64> = (0..400)
        .map(|_| {
            let x = baseline.ask();
            baseline.tell(&x, 0.0);
            assert_eq!(x.len(), DIM);
            let thumb = &x[THUMB];
            camera
                .iter()
                .map(|c| {
                    ((thumb[0] - c[0]).powi(2)
                        + (thumb[1] - c[1]).powi(2)
                        + (thumb[2] - c[2]).powi(2))
                    .sqrt()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    distances.sort_by(f64::total_cmp);
    let median = distances[200];
    // The distance to the nearest point of a 3-D Gaussian offset of sd 5 cm is below its norm
    // (median norm 7.7 cm), well below what the box-wide sampling of the other dims gives.
    assert!(median < 0.08, "median thumb distance to the cloud {median}");
    assert!(GraspBaseline::new(grasp_domain(), vec![], 1).is_err());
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
