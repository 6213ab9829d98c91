//! The hand on the iiwa (`mount = "iiwa"`): the arm holds its ready configuration where its
//! kinematics put it, drives to a grasp and tracks lift and shake with an error it reports,
//! ends a test it cannot follow with the joint that stopped it, and refuses a wrist pose it
//! cannot reach with the reason; the same commands give the same bytes.

mod common;

use common::{block_grasp, can_grasp, close};
use glance_kinematics::HandModel;
use glance_runtime::refusal_log::Cause;
use glance_sim::config::Mount;
use glance_sim::world::ready;
use glance_sim::{ObjectModel, SimConfig, SimWorld};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};

fn arm_world(object: &str, seed: u64) -> SimWorld {
    let config = SimConfig {
        mount: Mount::Iiwa,
        ..SimConfig::default()
    };
    let object = ObjectModel::builtin(object).unwrap();
    SimWorld::new(config, HandModel::sdh2().unwrap(), object, seed).unwrap()
}

#[test]
fn the_arm_holds_its_ready_configuration_where_its_kinematics_put_the_palm() {
    let mut world = arm_world("softball", 1);
    let arm = world.arm.as_ref().unwrap();
    let expected = arm.model.palm(&ready(&world.config));
    let at_start = arm.palm_pose(&world.physics);
    assert!((at_start.translation.vector - expected.translation.vector).norm() < 1e-5);
    for _ in 0..500 {
        world.step();
    }
    let arm = world.arm.as_ref().unwrap();
    let drift =
        (arm.palm_pose(&world.physics).translation.vector - expected.translation.vector).norm();
    assert!(drift < 1e-4, "the palm sagged {:.3} mm", drift * 1e3);
    let hand_palm = world.hand.palm_pose(&world.physics);
    assert!((hand_palm.translation.vector - expected.translation.vector).norm() < 1e-3);
}

#[test]
fn the_arm_drives_to_a_grasp_and_tracks_lift_and_shake() {
    let mut world = arm_world("wood_block", 7);
    let grasp = block_grasp();
    let out = close(&mut world, &grasp);
    assert!(out.first_contact.iter().all(Option::is_some), "{out:?}");
    let palm = world.hand.palm_pose(&world.physics);
    let off = (palm.translation.vector - grasp.0.translation.vector).norm();
    assert!(
        off < 2e-3,
        "the palm closed {:.2} mm off its pose",
        off * 1e3
    );
    world.squeeze(15.0);
    let lift = world.lift();
    assert!(lift.held && lift.cut_short.is_none(), "{lift:?}");
    // The servos lag the path: a real error, of millimetres.
    assert!(
        lift.loads.tracking > 1e-5 && lift.loads.tracking < 0.01,
        "{}",
        lift.loads.tracking
    );
    let top = world.object_pose().translation.z;
    assert!(top > 0.15, "the block came up with the hand: {top}");
    let shake = world.shake();
    assert!(shake.held && shake.cut_short.is_none(), "{shake:?}");
    assert_eq!((lift.loads.cut_short, shake.loads.cut_short), (0, 0));
    assert!(
        shake.loads.tracking > 1e-5 && shake.loads.tracking < 0.01,
        "{}",
        shake.loads.tracking
    );
}

#[test]
fn a_shake_the_arm_cannot_follow_ends_the_test_naming_the_joint() {
    // The can from its +x side, the arm standing at -y: turning the palm about its x axis
    // (world z) runs joint 6 into its limit before the shake is done.
    let mut world = arm_world("chips_can", 7);
    close(&mut world, &can_grasp());
    world.squeeze(15.0);
    assert!(world.lift().held);
    let shake = world.shake();
    let reason = shake.cut_short.as_deref().expect("the shake is cut short");
    assert!(!shake.held, "{shake:?}");
    assert!(reason.contains("iiwa_joint_6 at a limit"), "{reason}");
    // The hold record says so, not that the object slid.
    assert_eq!(shake.loads.cut_short, 1);
    let why = shake.loads.failure_reason(&world.squeeze(15.0));
    assert!(
        why.starts_with("the arm could not follow the path"),
        "{why}"
    );
}

#[test]
fn a_wrist_pose_beyond_the_arms_reach_is_refused_with_the_distances() {
    let mut world = arm_world("chips_can", 7);
    // The can's far side from the arm, palm facing -y: feasible for the floating hand.
    let rotation =
        UnitQuaternion::from_basis_unchecked(&[Vector3::z(), -Vector3::x(), -Vector3::y()]);
    let wrist = Isometry3::from_parts(Translation3::new(0.0, 0.1365, 0.12), rotation);
    let q = common::parallel(0.0, [-0.0165, -0.0355, -0.0355]);
    let refusal = world.place(&wrist, &q).unwrap_err();
    assert!(
        refusal
            .reason
            .starts_with("the arm cannot take the wrist to the grasp: out of reach"),
        "{}",
        refusal.reason
    );
    let mut floating = common::world("chips_can", 7);
    assert_eq!(floating.place(&wrist, &q), Ok(()));
}

#[test]
fn a_close_refused_for_the_arm_says_so_though_its_first_pre_shape_hit_the_object() {
    // The can's far side again, the fingers planned 5 cm inside the can: the first pre-shapes
    // start inside it, a wider one clears it, and the arm cannot reach the pose at all.
    let rotation =
        UnitQuaternion::from_basis_unchecked(&[Vector3::z(), -Vector3::x(), -Vector3::y()]);
    let wrist = Isometry3::from_parts(Translation3::new(0.0, 0.1365, 0.12), rotation);
    let mut floating = common::world("chips_can", 7);
    let q = common::parallel(0.0, [0.0335, 0.0145, 0.0145]);
    let first = floating.preshapes(&q)[0];
    assert_eq!(
        floating.place(&wrist, &first).map_err(|e| e.cause),
        Err(Cause::Hand)
    );
    let out = close(&mut floating, &(wrist, q));
    assert!(
        out.steps > 0,
        "a wider pre-shape closes for the floating hand"
    );
    let mut world = arm_world("chips_can", 7);
    let ex = common::extractor();
    let mut frame: Box<shared_types::TactileFrame> = bytemuck::zeroed_box();
    let refusal = world
        .close_guarded(&wrist, &q, &mut frame, &mut common::answer_with(&ex))
        .unwrap_err();
    assert_eq!(refusal.cause, Cause::ArmReach, "{}", refusal.reason);
}

#[test]
fn the_same_commands_on_the_arm_give_the_same_bytes() {
    let run = || {
        let mut world = arm_world("wood_block", 3);
        let out = close(&mut world, &block_grasp());
        let lift = world.lift();
        let arm = world.arm.as_ref().unwrap();
        (
            out,
            lift,
            arm.joint_angles(&world.physics),
            world.object_pose(),
        )
    };
    assert_eq!(run(), run());
}

#[test]
fn a_shake_starts_where_the_lift_left_the_arm() {
    // A grasp of the block that an arm run dropped: the lift left joint 3 inside its limit
    // margin, balanced by the pull back to the lift's start. With the shake's own start as
    // the reference, its first step pushed the joint out, 0.07 rad at the joint's speed
    // limit, the palm 14 mm off the path, and the block fell out (356 mm).
    let query = [
        -0.030734, 0.039789, 0.175597, -0.016587, -0.052395, 0.153433, 0.002777, -0.010808,
        -0.118388, -0.976422, 0.093753, 0.013264,
    ];
    let mut world = arm_world("wood_block", 1);
    let target = world.hand.model.target_for(&query);
    let out = close(&mut world, &(target.wrist, target.solution.joints));
    assert!(out.first_contact.iter().all(Option::is_some), "{out:?}");
    world.squeeze(15.0);
    let lift = world.lift();
    assert!(lift.held, "{lift:?}");
    let shake = world.shake();
    assert!(
        shake.held && shake.loads.tracking < 0.005,
        "the block moved {:.1} mm, the palm {:.1} mm off the shake's path",
        shake.displacement * 1e3,
        shake.loads.tracking * 1e3
    );
}
