//! The grasp-physics bench's known answers: canonical grasps that Coulomb friction says hold
//! (capacity at least twice the weight) pass lift and shake, those it says slip (capacity
//! below the weight) drop, and the fingers deliver about the holding force they were given.
//! `glance-grasp-bench` runs every case and prints the table.

mod common;

use glance_kinematics::HandModel;
use glance_sim::SimConfig;
use glance_sim::bench::{Case, CaseOutcome, Grip, Verdict};

fn run(grip: Grip, mass_kg: f64, friction: f32) -> (Case, CaseOutcome) {
    run_with(&SimConfig::default(), grip, mass_kg, friction)
}

fn run_with(config: &SimConfig, grip: Grip, mass_kg: f64, friction: f32) -> (Case, CaseOutcome) {
    let case = Case {
        grip,
        mass_kg,
        friction,
        holding_force: SimConfig::default().hold.holding_force,
    };
    let ex = common::extractor();
    let mut reflex = common::answer_with(&ex);
    let out = case
        .run(config, HandModel::sdh2().unwrap(), &mut reflex)
        .unwrap();
    println!(
        "{} {mass_kg} kg, friction {friction}: {:?}, lift {:.1} mm, shake {:.1} mm, squeeze {:?} N",
        grip.name(),
        case.verdict(),
        out.lift.displacement * 1e3,
        out.shake.displacement * 1e3,
        out.squeeze.fingers.map(|f| f.normal_force.round())
    );
    (case, out)
}

#[test]
fn coulomb_decides_at_twice_the_weight_and_below_it() {
    let case = |mass_kg, friction| Case {
        grip: Grip::Pinch,
        mass_kg,
        friction,
        holding_force: 15.0,
    };
    // 2 x 0.5 x 15 N = 15 N of capacity.
    assert_eq!(case(0.7, 0.5).verdict(), Verdict::Holds);
    assert_eq!(case(1.0, 0.5).verdict(), Verdict::Marginal);
    assert_eq!(case(1.6, 0.5).verdict(), Verdict::Slips);
}

#[test]
fn a_pinch_that_coulomb_says_holds_survives_lift_and_shake_with_the_force_delivered() {
    let (case, out) = run(Grip::Pinch, 0.5, 1.0);
    assert_eq!(case.verdict(), Verdict::Holds);
    assert!(out.held(), "{out:?}");
    for finger in &out.squeeze.fingers[1..] {
        let delivered = finger.normal_force / case.holding_force;
        assert!((0.6..1.4).contains(&delivered), "{out:?}");
    }
    let expected = f64::from(case.friction) * 2.0 * case.holding_force;
    assert!(
        (out.lift.loads.friction_capacity / expected - 1.0).abs() < 0.4,
        "{out:?}"
    );
    slid_no_more_than_the_object_moved(&out);
    within_the_hands_torques(&out);
}

/// The joint torques a hold's contact forces need stay within the SDH2's efforts (with a
/// fifth for the links' own weight and acceleration, which the contacts do not see), and no
/// pad sinks 2 mm into the object: the forces the hand could make.
fn within_the_hands_torques(out: &CaseOutcome) {
    let hand = HandModel::sdh2().unwrap();
    for (step, loads) in [
        ("squeeze", &out.squeeze),
        ("lift", &out.lift.loads),
        ("shake", &out.shake.loads),
    ] {
        for (f, finger) in loads.fingers.iter().enumerate() {
            let limits = hand
                .flexion_efforts(glance_kinematics::Finger::ALL[f])
                .map(|e| 1.2 * e);
            for (torque, limit) in finger.joint_torques.iter().zip(limits) {
                assert!(
                    *torque <= limit,
                    "{step}, finger {f}: {torque:.2} N m over {limit:.2}: {out:?}"
                );
            }
            assert!(
                finger.peak_normal_force < 40.0,
                "{step}, finger {f}: {out:?}"
            );
            assert!(finger.penetration < 0.002, "{step}, finger {f}: {out:?}");
        }
    }
}

/// A held grasp's slip reads about what the object moved in the hand, not the hand's travel
/// (it once summed the bodies' speed difference and read 100-400 mm in held shakes; a finger
/// that never touched reads 0).
fn slid_no_more_than_the_object_moved(out: &CaseOutcome) {
    for hold in [&out.lift, &out.shake] {
        for finger in &hold.loads.fingers {
            assert!(
                finger.slip_distance < hold.displacement + 0.002,
                "slid {:.1} mm, the object moved {:.1} mm: {out:?}",
                finger.slip_distance * 1e3,
                hold.displacement * 1e3
            );
        }
    }
}

#[test]
fn a_pinch_that_coulomb_says_slips_drops_and_says_why() {
    let (case, out) = run(Grip::Pinch, 1.0, 0.3);
    assert_eq!(case.verdict(), Verdict::Slips);
    assert!(!out.lift.held, "{out:?}");
    let reason = out.lift.loads.failure_reason(&out.squeeze);
    println!("why: {reason}");
    assert!(reason.contains("lost contact"), "{reason}");
    // It slid out between the pads early in the lift: the pads lost it for most of the lift.
    assert!(out.lift.displacement > 0.1, "{out:?}");
    for finger in &out.lift.loads.fingers[1..] {
        assert!(finger.contact_time < 0.5, "{out:?}");
    }
}

#[test]
fn a_tripod_that_coulomb_says_holds_survives_lift_and_shake_without_creeping() {
    // Friction 0.3 at 2.75 x the weight: the case that used to creep out in the shake.
    let (case, out) = run(Grip::Tripod, 0.5, 0.3);
    assert_eq!(case.verdict(), Verdict::Holds);
    assert!(out.held(), "{out:?}");
    assert!(out.shake.displacement < 0.005, "{out:?}");
    slid_no_more_than_the_object_moved(&out);
    within_the_hands_torques(&out);
}

/// The shake's time with the wrist still: what friction alone does to a held object.
fn still(stick_rate_hz: f32) -> SimConfig {
    let mut config = SimConfig::default();
    config.hold.shake_peak = 0.0;
    config.physics.stick.rate_hz = stick_rate_hz;
    config
}

#[test]
fn a_held_object_stays_put_in_a_still_hand_because_the_pads_stick() {
    let (_, out) = run_with(
        &still(SimConfig::default().physics.stick.rate_hz),
        Grip::Tripod,
        0.1,
        1.0,
    );
    assert!(out.shake.displacement < 0.0005, "{out:?}");
    // rapier's velocity-level friction alone lets the same grasp creep by millimetres
    // (7 mm measured): the reason for the anchors.
    let (_, out) = run_with(&still(0.0), Grip::Tripod, 0.1, 1.0);
    assert!(out.shake.displacement > 0.002, "{out:?}");
}

#[test]
fn a_tripod_that_coulomb_says_slips_drops() {
    let (case, out) = run(Grip::Tripod, 1.5, 0.3);
    assert_eq!(case.verdict(), Verdict::Slips);
    assert!(!out.lift.held, "{out:?}");
}
