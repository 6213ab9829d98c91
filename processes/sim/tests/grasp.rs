//! The simulated hand on real objects: guarded closing stops at first contact with accurate
//! contacts, lift and shake pass for a good grasp and fail for a bad one (whose loads say
//! why), and the close is deterministic.

mod common;

use common::{block_grasp, block_world, can_grasp, close, world};
use nalgebra::{Point3, Vector3};
use shared_types::{FINGERS, FingerContact};

fn check_contacts(
    name: &str,
    contacts: &[FingerContact; FINGERS],
    surface: impl Fn(&Point3<f64>) -> (f64, Vector3<f64>),
) {
    for (f, c) in contacts.iter().enumerate() {
        assert_eq!(c.valid, 1, "{name}: finger {f} touches");
        let p = Point3::from(c.point);
        let (distance, normal) = surface(&p);
        let angle = Vector3::from(c.normal).angle(&normal).to_degrees();
        println!(
            "{name} finger {f}: {:.2} mm off the surface, normal {angle:.1} deg off, {:.2} N",
            distance * 1000.0,
            c.force
        );
        assert!(
            distance < 0.003,
            "{name} finger {f}: {:.2} mm off",
            distance * 1000.0
        );
        assert!(angle < 15.0, "{name} finger {f}: normal {angle:.1} deg off");
    }
}

#[test]
fn closing_on_the_can_stops_each_finger_at_first_contact_on_the_surface() {
    let mut world = world("chips_can", 7);
    let out = close(&mut world, &can_grasp());
    println!("{out:?}");
    assert!(out.first_contact.iter().all(Option::is_some), "{out:?}");
    check_contacts("chips can", &out.contacts, |p| {
        let radial = Vector3::new(p.x, p.y, 0.0);
        ((radial.norm() - 0.0375).abs(), radial.normalize())
    });
}

#[test]
fn a_close_after_another_senses_only_its_own_contacts() {
    let mut world = world("chips_can", 7);
    let (wrist, q) = can_grasp();
    close(&mut world, &(wrist, q));
    // The same grasp from the other side of the can: the hand teleports half a turn round.
    let turn = nalgebra::Isometry3::rotation(Vector3::z() * std::f64::consts::PI);
    let out = close(&mut world, &(turn * wrist, q));
    check_contacts("chips can, second close", &out.contacts, |p| {
        let radial = Vector3::new(p.x, p.y, 0.0);
        ((radial.norm() - 0.0375).abs(), radial.normalize())
    });
}

#[test]
fn closing_on_the_block_stops_each_finger_at_first_contact_on_the_surface() {
    let mut world = block_world(7);
    let out = close(&mut world, &block_grasp());
    println!("{out:?}");
    assert!(out.first_contact.iter().all(Option::is_some), "{out:?}");
    check_contacts("wood block", &out.contacts, |p| {
        let n = Vector3::new(0.0, p.y.signum(), 0.0);
        ((p.y.abs() - 0.052).abs(), n)
    });
}

#[test]
fn a_good_block_grasp_passes_lift_and_shake() {
    let mut world = block_world(7);
    let out = close(&mut world, &block_grasp());
    assert!(out.first_contact.iter().all(Option::is_some), "{out:?}");
    world.squeeze(world.config.hold.holding_force);
    let start = world.object_pose().translation.vector;
    let lift = world.lift();
    let risen = world.object_pose().translation.vector.z - start.z;
    println!("lift {lift:?}, object rose {risen:.3} m");
    assert!(lift.held, "{lift:?}");
    assert!((risen - 0.2).abs() < 0.03, "the object came along: {risen}");
    let shake = world.shake();
    println!("shake {shake:?}");
    assert!(shake.held, "{shake:?}");
}

#[test]
fn a_grasp_with_only_the_thumb_on_the_object_fails_lift_and_says_why() {
    let mut world = block_world(7);
    let (wrist, mut q) = block_grasp();
    // Fingers 1 and 3 opened wide: they close on nothing, the thumb alone cannot hold.
    for j in [3, 5] {
        q[j] = -1.5;
        q[j + 1] = 0.0;
    }
    let out = close(&mut world, &(wrist, q));
    assert_eq!(out.first_contact[1], None, "{out:?}");
    assert_eq!(out.first_contact[2], None, "{out:?}");
    let squeeze = world.squeeze(world.config.hold.holding_force);
    let lift = world.lift();
    println!("lift {lift:?}");
    assert!(!lift.held, "{lift:?}");
    let reason = lift.loads.failure_reason(&squeeze);
    println!("why: {reason}");
    assert!(reason.contains("lost contact: thumb"), "{reason}");
}

#[test]
fn a_grasp_the_planner_found_on_the_scanned_softball_passes_lift_and_shake() {
    // Trial 18 of the 7-object protocol run (BO, seed 1), its best stable grasp.
    let query = [
        0.016415389135297706,
        -0.03817668836969834,
        0.08598021499449743,
        0.033483411949683364,
        0.03610906977531875,
        0.05771147903983638,
        0.020055750017993507,
        0.0040641474899482805,
        0.01897825757908811,
        -0.0829344004278465,
        -0.20678643765346033,
        0.013142535267045553,
    ];
    let mut world = world("softball", 7);
    let target = world.hand.model.target_for(&query);
    let out = close(&mut world, &(target.wrist, target.solution.joints));
    assert!(out.first_contact.iter().all(Option::is_some), "{out:?}");
    let squeeze = world.squeeze(world.config.hold.holding_force);
    let lift = world.lift();
    let shake = world.shake();
    println!("squeeze {squeeze:?}\nlift {lift:?}\nshake {shake:?}");
    assert!(lift.held, "{}", lift.loads.failure_reason(&squeeze));
    assert!(shake.held, "{}", shake.loads.failure_reason(&squeeze));
}
