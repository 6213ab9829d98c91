//! The pinch samplers close on the object: the paper's baseline and BO's pre-exploration
//! (the `antipodal` method) draw their queries from the camera cloud alone, and the simulated
//! hand's guarded close (the same code the `glance-sim` process runs) must then touch the
//! object, with all three fingers often enough that a trial finds grasps. A baseline whose
//! fingers close beside the object is no comparison for BO.

use glance_kinematics::{ArmModel, HandModel};
use glance_planner::{Optimizer, PinchSampler, Reach, ReachConfig, Restrict, Spread};
use glance_sim::config::Mount;
use glance_sim::{Mesh, ObjectModel, ReflexAnswer, SimConfig, SimWorld};
use glance_tactile::{Extractor, TactileConfig};
use shared_types::TactileFrame;

/// Per attempt: how many fingers the close ended touching with, or `None` when the hand
/// refused the pose (a link would start inside the object or the table).
fn close_queries(object: ObjectModel, spread: Spread, attempts: usize) -> Vec<Option<usize>> {
    close_queries_then(SimConfig::default(), object, spread, attempts, |_, _| {})
}

/// [`close_queries`] in a world of `config`, with `then` given the world after each close
/// that the hand made, and the query it made.
fn close_queries_then(
    config: SimConfig,
    object: ObjectModel,
    spread: Spread,
    attempts: usize,
    mut then: impl FnMut(&mut SimWorld, &[f64; 12]),
) -> Vec<Option<usize>> {
    let hand = HandModel::sdh2().unwrap();
    let mut world = SimWorld::new(config, hand.clone(), object, 1).unwrap();
    // The object as the pipeline segments it from the camera's raw cloud.
    let (cloud, pose) = world.capture();
    let raw: Vec<[f64; 3]> = cloud.iter().map(|p| p.map(f64::from)).collect();
    let support = glance_gpis::SupportConfig::default();
    let view = glance_gpis::CameraView {
        eye: pose.translation.vector.into(),
        forward: (pose.rotation * nalgebra::Vector3::z()).into(),
    };
    let plane = glance_gpis::support_plane(&raw, &support);
    let camera = glance_gpis::segment(&raw, plane, support.inlier_m, Some(&view)).object;
    // The centre the shape model estimates lies near the middle of the object's box.
    let (lo, hi) = world.object.mesh.bounds();
    let middle = world.object_pose()
        * nalgebra::Point3::new(
            f64::from(lo.x + hi.x) / 2.0,
            f64::from(lo.y + hi.y) / 2.0,
            f64::from(lo.z + hi.z) / 2.0,
        );
    let domain = glance_planner::trial::grasp_domain(&camera, &hand).unwrap();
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
            if outcome.is_some() {
                then(&mut world, &query);
            }
            world.park();
            sampler.tell(&x, 0.0);
            outcome
        })
        .collect()
}

/// Runs `attempts` pinches of `spread` on `object` and checks that at least `min_three` close
/// with three fingers and `min_touching` touch at all.
fn check(object: ObjectModel, spread: Spread, name: &str, attempts: usize, min: (usize, usize)) {
    let object_name = object.name.clone();
    let fingers = close_queries(object, spread, attempts);
    let three = fingers.iter().filter(|f| **f == Some(3)).count();
    let touching = fingers.iter().filter(|f| f.is_some_and(|n| n > 0)).count();
    println!("{object_name} {name}: fingers per attempt {fingers:?}");
    assert!(
        three >= min.0 && touching >= min.1,
        "{object_name}, {name}: {three} of {attempts} attempts touched with three fingers (want \
         {}), {touching} with any (want {}); fingers per attempt {fingers:?}",
        min.0,
        min.1
    );
}

fn builtin(name: &str) -> ObjectModel {
    ObjectModel::builtin(name).unwrap()
}

fn v(x: f32, y: f32, z: f32) -> glance_sim::mesh::Vector {
    glance_sim::mesh::Vector::new(x, y, z)
}

#[test]
fn most_of_ten_baseline_pinches_close_three_fingers_on_the_softball() {
    // Before the pinch parameterisation (a Gaussian over the query box): 0 of 20 with three
    // fingers, 3 touching at all, 11 refused by the hand. With finger 1 alone across the
    // centre (finger 3 a finger spacing beside it): 7 of 40. Now 8 of 10 (23 of 40).
    check(builtin("softball"), Spread::PAPER, "baseline", 10, (6, 9));
}

#[test]
fn the_antipodal_sampler_closes_three_fingers_on_round_and_square_objects() {
    // Before: 1 of 40 with three fingers on the softball, 2 on the block; with finger 1 alone
    // across the centre: 12 and 5. Now 33 and 11.
    check(
        builtin("softball"),
        Spread::ANTIPODAL,
        "antipodal",
        40,
        (28, 36),
    );
    check(
        builtin("wood_block"),
        Spread::ANTIPODAL,
        "antipodal",
        40,
        (8, 28),
    );
}

/// Shapes none of the samplers' constants were chosen for: a low box, a thin bottle, a box
/// wider than the hand's span is deep, and a box well off the table's centre.
fn shapes() -> Vec<ObjectModel> {
    vec![
        ObjectModel::convex(
            "low_box",
            Mesh::cuboid(v(-0.06, -0.045, 0.0), v(0.06, 0.045, 0.04)),
            0.2,
        ),
        ObjectModel::convex(
            "thin_bottle",
            Mesh::cylinder(0.0, 0.0, 0.03, 0.03, 0.0, 0.26, 24),
            0.3,
        ),
        ObjectModel::convex(
            "wide_box",
            Mesh::cuboid(v(-0.06, -0.11, 0.0), v(0.06, 0.11, 0.12)),
            0.4,
        ),
        ObjectModel::convex(
            "off_centre_box",
            Mesh::cuboid(v(0.06, -0.14, 0.0), v(0.14, -0.06, 0.15)),
            0.3,
        ),
    ]
}

#[test]
fn pinches_close_three_fingers_on_low_tall_wide_and_off_centre_objects() {
    // What the cloud shows decides the approach. Measured: three fingers in 9, 16, 5 and 6 of
    // 20; touching in 19, 18, 16 and 18 (before the pinch at the support: 4, 13, 2 and 7; 20,
    // 18, 14 and 15).
    for object in shapes() {
        check(object, Spread::ANTIPODAL, "antipodal", 20, (2, 12));
    }
}

#[test]
fn pinches_from_above_reach_a_bar_lying_flat() {
    // The bar is 34 mm tall, lower than a distal pad's centre sits above its fingertip. Before
    // the pinch at the support (the pads held above the fingertips' clearance, a level palm,
    // the far point where the seen top ends), of 40 pinches none closed three fingers on it,
    // 4 and 3 two (antipodal, baseline), most of the rest the thumb alone. Now 4 and 5 three,
    // 13 and 10 two.
    for (spread, name) in [
        (Spread::ANTIPODAL, "antipodal"),
        (Spread::PAPER, "baseline"),
    ] {
        check(builtin("curved_bar"), spread, name, 40, (2, 14));
    }
}

#[test]
fn every_squeeze_of_every_built_in_object_is_within_the_joints_efforts() {
    // A finger once read 45 N and 6.9 N m on its 2.1 N m joint, from a manifold point the
    // solver had stopped solving; 30 % of the fingers of a run's hold tests read more torque
    // than their joints have, up to 3.3 times.
    let hand = HandModel::sdh2().unwrap();
    let (mut worst, mut deep, mut squeezes) = ((0.0f64, String::new()), Vec::new(), 0);
    for name in glance_sim::objects::BUILTIN {
        let config = SimConfig::default();
        close_queries_then(config, builtin(name), Spread::ANTIPODAL, 4, |world, _| {
            let loads = world.squeeze(world.config.hold.holding_force);
            squeezes += 1;
            for (finger, f) in loads.fingers.iter().zip(glance_kinematics::Finger::ALL) {
                let efforts = hand.flexion_efforts(f);
                if finger.penetration > 0.002 {
                    deep.push((finger.penetration, format!("{name}: {finger:?}")));
                    continue;
                }
                let used = (finger.joint_torques[0] / efforts[0])
                    .max(finger.joint_torques[1] / efforts[1]);
                if used > worst.0 {
                    worst = (used, format!("{name}: {finger:?}"));
                }
            }
        });
    }
    assert!(worst.0 <= 1.2, "{:.2} of an effort: {}", worst.0, worst.1);
    // Deeper than 2 mm, measured: 3 fingers of 41 squeezes at 2-4 mm (a link pressed at its
    // full torque off the taxels), and 2 at 16 and 38 mm on the bottle and the drill: the
    // narrow phase's depth of a cylinder link against a piece of the decomposed scan jumping
    // from a 0.4 mm gap to 15.8 mm in one step, the open case of docs/design.md.
    let deepest = deep.iter().filter(|(p, _)| *p > 0.005).count();
    assert!(
        deep.len() <= 6 && deepest <= 2,
        "of {squeezes} squeezes: {deep:#?}"
    );
}

/// The figures behind the samplers: per object (the built-in ones and [`shapes`]) and
/// sampler, how many of 40 pinches closed with three fingers, with two, and were refused.
/// `cargo test --release -p glance-tests --test pinches -- --ignored --nocapture`.
#[test]
#[ignore = "a survey that prints figures (about a minute in release)"]
fn survey() {
    let objects = glance_sim::objects::BUILTIN
        .iter()
        .map(|name| builtin(name))
        .chain(shapes());
    let mut total = [0; 2];
    println!(
        "{:>16}  antipodal 3/2/refused  baseline 3/2/refused",
        "object"
    );
    for object in objects {
        let mut line = format!("{:>16}", object.name);
        for (k, spread) in [Spread::ANTIPODAL, Spread::PAPER].into_iter().enumerate() {
            let fingers = close_queries(object.clone(), spread, 40);
            let count = |n: Option<usize>| fingers.iter().filter(|f| **f == n).count();
            total[k] += count(Some(3));
            line += &format!(
                "  {:>9} {:>3} {:>3}",
                count(Some(3)),
                count(Some(2)),
                count(None)
            );
        }
        println!("{line}");
    }
    println!(
        "three-finger closes in all: antipodal {}, baseline {}",
        total[0], total[1]
    );
}

#[test]
fn a_grasp_the_planner_admits_for_the_arm_is_one_the_arm_lifts_and_shakes() {
    // On the arm, 10 of 60 of the best grasps' lifts and shakes were cut short ("the wrist
    // would be 0.400 m from its shoulder, the elbow folds to 0.400 m"; a joint at its limit):
    // the planner's reach admitted the grasp pose and the approach's start, not the test's
    // path.
    let config = SimConfig {
        mount: Mount::Iiwa,
        ..SimConfig::default()
    };
    let reach_config = ReachConfig {
        restrict: Restrict::Arm,
        ..ReachConfig::default()
    };
    let hand = HandModel::sdh2().unwrap();
    let reach = Reach::new(&reach_config, ArmModel::iiwa7().unwrap(), hand.clone());
    let pose_only = ReachConfig {
        lift_height: 0.0,
        shake_turn_rad: 0.0,
        ..reach_config
    };
    let pose_only = Reach::new(&pose_only, ArmModel::iiwa7().unwrap(), hand);
    // (admitted, admitted for the pose alone, the lift or the shake cut short)
    let mut seen = Vec::new();
    // The objects where 16 pinches each of the 11 built-in ones found such grasps (5 of 86
    // closes, all cut short in the simulator; none of the 81 admitted was).
    for name in ["chips_can", "pitcher", "mug", "drill"] {
        close_queries_then(
            config.clone(),
            builtin(name),
            Spread::ANTIPODAL,
            8,
            |world, q| {
                world.squeeze(world.config.hold.holding_force);
                let cut = world.lift().cut_short.is_some() || world.shake().cut_short.is_some();
                seen.push((reach.admits(q), pose_only.admits(q), cut, name));
            },
        );
    }
    let admitted_cut: Vec<_> = seen.iter().filter(|s| s.0 && s.2).collect();
    let refused_for_path: Vec<_> = seen.iter().filter(|s| !s.0 && s.1).collect();
    println!("(admitted, pose alone, cut short, object): {seen:?}");
    assert!(admitted_cut.is_empty(), "{admitted_cut:?}");
    let cut = refused_for_path.iter().filter(|s| s.2).count();
    assert!(
        !refused_for_path.is_empty() && cut * 2 >= refused_for_path.len(),
        "most grasps refused for the hold test's path alone are cut short there: {refused_for_path:?}"
    );
}
