//! The SDH2 model: FK against the hand's dimensions, IK of FK returns the angles, unreachable
//! targets give the closest reachable point and its distance, invalid URDFs are named.

use glance_kinematics::{Finger, HandModel, JointAngles, KinematicsError, SDH2_URDF};
use nalgebra::Point3;
use proptest::prelude::*;

fn hand() -> HandModel {
    HandModel::sdh2().expect("the shipped URDF loads")
}

#[test]
fn straight_fingers_reach_the_hand_dimensions() {
    let tips = hand().fingertips(&[0.0; 7]);
    let reach = 0.017 + 0.0865 + 0.0685;
    for (tip, (x, y)) in tips
        .iter()
        .zip([(0.0, -0.0381), (0.033, 0.01905), (-0.033, 0.01905)])
    {
        assert!((tip - Point3::new(x, y, reach)).norm() < 1e-12, "{tip}");
    }
    // A flexed thumb moves towards the fingers (+y); a flexed finger 1 towards the thumb (-y).
    let mut q: JointAngles = [0.0; 7];
    q[1] = 0.5;
    q[3] = 0.5;
    let bent = hand().fingertips(&q);
    assert!(bent[0].y > tips[0].y && bent[1].y < tips[1].y);
    let pads = hand().pad_poses(&[0.0; 7]);
    let inward = pads[0].rotation * nalgebra::Vector3::z();
    assert!(
        (inward - nalgebra::Vector3::y()).norm() < 1e-12,
        "the thumb's pad faces the fingers"
    );
}

proptest! {
    #[test]
    fn ik_of_fk_returns_the_angles(
        knuckle in 0.05f64..1.5,
        prox in prop::array::uniform3(0.1f64..1.2),
        dist in prop::array::uniform3(0.05f64..1.4),
        sign in prop::array::uniform3(prop::bool::ANY),
    ) {
        let hand = hand();
        let mut q: JointAngles = [0.0; 7];
        q[0] = knuckle;
        for (i, f) in Finger::ALL.iter().enumerate() {
            let (p, d) = f.flexion_joints();
            q[p] = if sign[i] { prox[i] } else { -prox[i] };
            q[d] = dist[i];
        }
        let tips = hand.fingertips(&q);
        let solution = hand.solve(&tips);
        prop_assert!(solution.max_distance() < 1e-9, "distance {}", solution.max_distance());
        for (a, b) in solution.joints.iter().zip(&q) {
            prop_assert!((a - b).abs() < 1e-6, "{:?} vs {:?}", solution.joints, q);
        }
    }
}

#[test]
fn unreachable_targets_give_the_closest_point_and_its_distance() {
    let hand = hand();
    let far = Point3::new(0.0, 0.3, 0.4);
    let s = hand.solve_finger(Finger::Thumb, 0.0, &far);
    assert!((s.distance - (s.reached - far).norm()).abs() < 1e-12);
    assert!(s.distance > 0.2);
    // No configuration in a dense grid within the limits gets closer.
    let chain = hand.chain(Finger::Thumb);
    let n = 200;
    let mut best = f64::INFINITY;
    for i in 0..=n {
        for j in 0..=n {
            let p = chain.proximal.lower
                + (chain.proximal.upper - chain.proximal.lower) * i as f64 / n as f64;
            let d = chain.distal.lower
                + (chain.distal.upper - chain.distal.lower) * j as f64 / n as f64;
            best = best.min((chain.frames(0.0, p, d).tip - far).norm());
        }
    }
    assert!(
        s.distance <= best + 1e-6,
        "IK {} vs grid {best}",
        s.distance
    );
    let inside = hand.solve_finger(
        Finger::Thumb,
        0.0,
        &hand.fingertips(&[0.0, 0.3, 0.4, 0.0, 0.0, 0.0, 0.0])[0],
    );
    assert!(inside.distance < 1e-9);
}

fn broken(edit: impl Fn(&str) -> String) -> KinematicsError {
    HandModel::from_urdf(&edit(SDH2_URDF)).expect_err("the edited URDF should be refused")
}

#[test]
fn invalid_urdfs_get_clear_errors() {
    let e = broken(|s| {
        s.replace(
            "name=\"finger3_distal\" type=\"revolute\"",
            "name=\"finger3_other\" type=\"revolute\"",
        )
    });
    assert_eq!(e, KinematicsError::MissingJoint("finger3_distal".into()));
    let e = broken(|s| {
        s.replacen(
            "<limit lower=\"-1.5708\" upper=\"1.5708\" effort=\"2.1\"",
            "<limit lower=\"1.5708\" upper=\"-1.5708\" effort=\"2.1\"",
            1,
        )
    });
    assert!(
        matches!(&e, KinematicsError::BadLimits { joint, .. } if joint == "thumb_proximal"),
        "{e}"
    );
    let e = broken(|s| {
        s.replacen(
            "<box size=\"0.029 0.028 0.0865\"/>",
            "<blob size=\"1\"/>",
            1,
        )
    });
    assert!(matches!(e, KinematicsError::Urdf(_)), "{e}");
    let e = broken(|s| {
        s.replace(
            "<mimic joint=\"knuckle\" multiplier=\"-1\" offset=\"0\"/>",
            "",
        )
    });
    assert!(e.to_string().contains("finger3_knuckle"), "{e}");
    let e = broken(|s| s.replacen("velocity=\"1.745\"", "", 1));
    assert!(e.to_string().contains("velocity"), "{e}");
    assert!(e.to_string().starts_with("URDF"), "{e}");
}
