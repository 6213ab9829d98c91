//! The pinch samplers close on the object: the paper's baseline and BO's pre-exploration
//! (the `antipodal` method) draw their queries from the camera cloud alone, and the simulated
//! hand's guarded close (the same code the `glance-sim` process runs) must then touch the
//! object, with all three fingers often enough that a trial finds grasps. A baseline whose
//! fingers close beside the object is no comparison for BO.

use glance_kinematics::HandModel;
use glance_planner::{Optimizer, PinchSampler, Spread};
use glance_sim::{ObjectModel, ReflexAnswer, SimConfig, SimWorld};
use glance_tactile::{Extractor, TactileConfig};
use shared_types::TactileFrame;

/// Per attempt: how many fingers the close ended touching with, or `None` when the hand
/// refused the pose (a link would start inside the object or the table).
fn close_queries(object: &str, spread: Spread, attempts: usize) -> Vec<Option<usize>> {
    let hand = HandModel::sdh2().unwrap();
    let mut world = SimWorld::new(
        SimConfig::default(),
        hand.clone(),
        ObjectModel::builtin(object).unwrap(),
        1,
    )
    .unwrap();
    let (cloud, _) = world.capture();
    let camera: Vec<[f64; 3]> = cloud.iter().map(|p| p.map(f64::from)).collect();
    // The centre the shape model estimates lies near the middle of the object's box.
    let (lo, hi) = world.object.mesh.bounds();
    let middle = world.object_pose()
        * nalgebra::Point3::new(
            f64::from(lo.x + hi.x) / 2.0,
            f64::from(lo.y + hi.y) / 2.0,
            f64::from(lo.z + hi.z) / 2.0,
        );
    let domain = glance_planner::trial::grasp_domain(&camera).unwrap();
    let mut sampler =
        PinchSampler::new(domain, camera, middle.coords.into(), hand, spread, 3).unwrap();
    let extractor = Extractor::new(TactileConfig::default(), &HandModel::sdh2().unwrap());
    let mut frame: Box<TactileFrame> = bytemuck::zeroed_box();
    (0..attempts)
        .map(|_| {
            let x = sampler.ask();
            let query: [f64; 12] = x.clone().try_into().unwrap();
            let target = world.hand.model.target_for(&query);
            let mut seq = 0;
            let mut reflex = |f: &TactileFrame| {
                seq += 1;
                Some(ReflexAnswer {
                    seq,
                    contacts: extractor.extract(f),
                    missed: 0,
                })
            };
            let outcome = world
                .close_guarded(
                    &target.wrist,
                    &target.solution.joints,
                    &mut frame,
                    &mut reflex,
                )
                .ok()
                .map(|out| out.first_contact.iter().flatten().count());
            world.park();
            sampler.tell(&x, 0.0);
            outcome
        })
        .collect()
}

fn check(object: &str, spread: Spread, name: &str, min_three: usize, min_touching: usize) {
    let fingers = close_queries(object, spread, 40);
    let three = fingers.iter().filter(|f| **f == Some(3)).count();
    let touching = fingers.iter().filter(|f| f.is_some_and(|n| n > 0)).count();
    println!("{object} {name}: fingers per attempt {fingers:?}");
    assert!(
        three >= min_three && touching >= min_touching,
        "{object}, {name}: {three} of 40 attempts touched with three fingers (want {min_three}), \
         {touching} with any (want {min_touching}); fingers per attempt {fingers:?}"
    );
}

#[test]
fn the_papers_baseline_touches_the_softball_in_half_its_attempts_or_more() {
    // Before the pinch parameterisation (a Gaussian over the query box): 0 of 20 with three
    // fingers, 3 touching at all, 11 refused by the hand.
    check("softball", Spread::PAPER, "baseline", 4, 20);
}

#[test]
fn the_antipodal_sampler_closes_three_fingers_on_round_and_square_objects() {
    // Before: 1 of 40 with three fingers on the softball, 2 on the block.
    check("softball", Spread::ANTIPODAL, "antipodal", 8, 28);
    check("wood_block", Spread::ANTIPODAL, "antipodal", 4, 20);
}
