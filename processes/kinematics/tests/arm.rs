//! The iiwa model: FK at poses worked out by hand from the published link lengths, the
//! Jacobian against finite differences, IK round trips over random reachable poses, refusals
//! with their reasons, and invalid URDFs named.

use glance_kinematics::arm::ARM_JOINTS;
use glance_kinematics::{
    ArmAngles, ArmModel, IIWA7_URDF, IkSettings, KinematicsError, Unreachable,
};
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use std::f64::consts::FRAC_PI_2;

fn arm() -> ArmModel {
    ArmModel::iiwa7().expect("the shipped URDF loads")
}

/// Base to shoulder, shoulder to elbow, elbow to wrist, wrist to flange, flange to palm.
const SHOULDER: f64 = 0.34;
const UPPER: f64 = 0.40;
const FOREARM: f64 = 0.40;
const FLANGE: f64 = 0.126;
const ADAPTER: f64 = 0.075;

/// The base's place in the world (configs/iiwa7.urdf's "placement"): 0.6 m on -y, its x
/// axis along world +y.
fn in_world(p: [f64; 3]) -> Point3<f64> {
    Point3::new(-p[1], -0.6 + p[0], p[2])
}

fn assert_near(a: &Point3<f64>, b: &Point3<f64>, what: &str) {
    assert!((a - b).norm() < 1e-9, "{what}: {a} vs {b}");
}

#[test]
fn forward_kinematics_puts_the_palm_where_the_link_lengths_say() {
    let arm = arm();
    let reach = UPPER + FOREARM + FLANGE + ADAPTER;
    let at = |q: ArmAngles| Point3::from(arm.palm(&q).translation.vector);
    let mut q = [0.0; ARM_JOINTS];
    assert_near(
        &at(q),
        &in_world([0.0, 0.0, SHOULDER + reach]),
        "straight up",
    );
    // Joint 2 at +90 deg lays the arm along the base's x axis.
    q[1] = FRAC_PI_2;
    assert_near(&at(q), &in_world([reach, 0.0, SHOULDER]), "joint 2 at 90");
    let palm_z = arm.palm(&q).rotation * Vector3::z();
    assert!(
        (palm_z - Vector3::y()).norm() < 1e-9,
        "the palm faces world +y"
    );
    // Joint 1 at +90 deg then turns it onto the base's y axis.
    q[0] = FRAC_PI_2;
    assert_near(
        &at(q),
        &in_world([0.0, reach, SHOULDER]),
        "joints 1 and 2 at 90",
    );
    // Joint 4 (axis -y) at +90 deg folds the forearm back along -x at the elbow's height.
    let mut q = [0.0; ARM_JOINTS];
    q[3] = FRAC_PI_2;
    let elbow = SHOULDER + UPPER;
    assert_near(
        &at(q),
        &in_world([-(FOREARM + FLANGE + ADAPTER), 0.0, elbow]),
        "joint 4 at 90",
    );
    // Joint 7 turns the palm about its own axis and moves nothing.
    let mut turned = [0.0; ARM_JOINTS];
    turned[6] = 1.0;
    assert_near(&at(turned), &at([0.0; ARM_JOINTS]), "joint 7");
    let x = arm.palm(&turned).rotation * Vector3::x();
    let base_x = arm.palm(&[0.0; ARM_JOINTS]).rotation * Vector3::x();
    assert!((x.dot(&base_x) - 1f64.cos()).abs() < 1e-9);
}

#[test]
fn the_model_carries_the_iiwa_limits_and_masses() {
    let arm = arm();
    let deg = [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0f64];
    let torque = [176.0, 176.0, 110.0, 110.0, 110.0, 40.0, 40.0];
    for ((joint, limit), effort) in arm.joints.iter().zip(deg).zip(torque) {
        assert!(
            (joint.revolute.upper.to_degrees() - limit).abs() < 0.01,
            "{}",
            joint.name
        );
        assert!((joint.revolute.lower + joint.revolute.upper).abs() < 1e-9);
        assert_eq!(joint.revolute.effort, effort, "{}", joint.name);
        assert!(
            joint.velocity > 1.5 && joint.velocity < 3.2,
            "{}",
            joint.name
        );
    }
    let moving: f64 = arm.segments[1..].iter().map(|s| s.mass).sum();
    assert!((moving - 15.2).abs() < 0.1, "moving mass {moving}");
    assert!(arm.segments.iter().all(|s| !s.shapes.is_empty()));
    let reach = arm.reach().expect("the iiwa is a shoulder-elbow-wrist arm");
    assert!(
        (reach.max - 0.8).abs() < 1e-9 && (reach.min - 0.4).abs() < 1e-4,
        "{reach:?}"
    );
}

#[test]
fn the_jacobian_is_the_derivative_of_the_palm_pose() {
    let arm = arm();
    let q = [0.3, -0.7, 0.5, 1.2, -0.4, 0.9, 0.2];
    let j = arm.jacobian(&q);
    let h = 1e-6;
    for i in 0..ARM_JOINTS {
        let mut qh = q;
        qh[i] += h;
        let (a, b) = (arm.palm(&q), arm.palm(&qh));
        let v = (b.translation.vector - a.translation.vector) / h;
        let w = (b.rotation * a.rotation.inverse()).scaled_axis() / h;
        for k in 0..3 {
            assert!((j[(k, i)] - v[k]).abs() < 1e-5, "linear, joint {i}");
            assert!((j[(k + 3, i)] - w[k]).abs() < 1e-5, "angular, joint {i}");
        }
    }
}

/// A configuration the arm works from between attempts: elbow bent, palm facing down.
const READY: ArmAngles = [0.0, 0.5, 0.0, -1.2, 0.0, 0.9, 0.0];

fn pose_error(a: &Isometry3<f64>, b: &Isometry3<f64>) -> (f64, f64) {
    (
        (a.translation.vector - b.translation.vector).norm(),
        (a.rotation * b.rotation.inverse()).angle(),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn ik_of_a_reachable_pose_returns_a_configuration_with_that_pose(
        u in prop::array::uniform7(-0.95f64..0.95)
    ) {
        let arm = arm();
        let q: ArmAngles = std::array::from_fn(|i| u[i] * arm.joints[i].revolute.upper);
        let target = arm.palm(&q);
        let solution = arm.solve(&target, &READY, &IkSettings::default());
        let solution = solution.map_err(|e| TestCaseError::fail(format!("{q:?}: {e}")))?;
        for (a, joint) in solution.joints.iter().zip(&arm.joints) {
            prop_assert!(*a >= joint.revolute.lower && *a <= joint.revolute.upper);
        }
        let (dp, dr) = pose_error(&arm.palm(&solution.joints), &target);
        prop_assert!(dp < 1e-3 && dr < 0.01, "{q:?}: {dp} m, {dr} rad");
    }
}

#[test]
fn ik_stays_with_the_current_configuration_when_it_can() {
    let arm = arm();
    let settings = IkSettings::default();
    let target = arm.palm(&READY);
    let same = arm.solve(&target, &READY, &settings).expect("reachable");
    assert_eq!(same.start, 0);
    assert!(
        same.joints
            .iter()
            .zip(&READY)
            .all(|(a, b)| (a - b).abs() < 1e-9)
    );
    // A centimetre away the arm moves a little, not onto another branch of its solutions.
    let moved = Isometry3::from_parts(
        Translation3::from(target.translation.vector + Vector3::new(0.01, 0.0, -0.01)),
        target.rotation,
    );
    let near = arm.solve(&moved, &READY, &settings).expect("reachable");
    let travel = near
        .joints
        .iter()
        .zip(&READY)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        travel < 0.1,
        "moved {travel} rad for 14 mm: {:?}",
        near.joints
    );
    // The same question gives the same bits.
    assert_eq!(arm.solve(&moved, &READY, &settings), Ok(near));
}

#[test]
fn an_unreachable_pose_is_refused_with_its_reason() {
    let arm = arm();
    let settings = IkSettings::default();
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let at = |p: Point3<f64>| Isometry3::from_parts(Translation3::from(p.coords), down);
    let far = arm.solve(&at(Point3::new(0.0, 0.9, 0.3)), &READY, &settings);
    let Err(Unreachable::TooFar { distance, reach }) = far else {
        panic!("{far:?}");
    };
    assert!(distance > reach);
    assert!(
        far.unwrap_err()
            .to_string()
            .starts_with("out of reach: the arm's wrist would be"),
        "the reason is said"
    );
    // Palm facing down, the wrist centre 0.2 m under the shoulder: inside the elbow's fold.
    let shoulder = in_world([0.0, 0.0, SHOULDER]);
    let close = arm.solve(
        &at(shoulder - Vector3::new(0.0, 0.0, FLANGE + ADAPTER + 0.2)),
        &READY,
        &settings,
    );
    assert!(
        matches!(close, Err(Unreachable::TooClose { .. })),
        "{close:?}"
    );
    // The wrist centre straight below the shoulder at 0.64 m: the upper arm would have to
    // lean 143 deg from vertical, past joint 2's 120.
    let below = arm.solve(
        &at(shoulder - Vector3::new(0.0, 0.0, FLANGE + ADAPTER + 0.64)),
        &READY,
        &settings,
    );
    let Err(e @ Unreachable::NoSolution { .. }) = &below else {
        panic!("{below:?}");
    };
    assert!(e.to_string().contains("within the joint limits"), "{e}");
    let nan = Isometry3::from_parts(Translation3::new(f64::NAN, 0.0, 0.0), down);
    assert_eq!(
        arm.solve(&nan, &READY, &settings),
        Err(Unreachable::NotFinite)
    );
}

#[test]
fn invalid_arm_urdfs_are_named() {
    let six = IIWA7_URDF.replace(
        r#"<joint name="iiwa_joint_7" type="revolute">"#,
        r#"<joint name="iiwa_joint_7" type="fixed">"#,
    );
    let err = ArmModel::from_urdf(&six).unwrap_err();
    assert!(matches!(err, KinematicsError::ArmChain(_)), "{err}");
    assert!(err.to_string().contains("6 revolute joints"), "{err}");
    let weak = IIWA7_URDF.replace(
        r#"effort="40" velocity="3.1416"/></joint>
  <link name="iiwa_link_7">"#,
        r#"effort="0" velocity="3.1416"/></joint>
  <link name="iiwa_link_7">"#,
    );
    assert_eq!(
        ArmModel::from_urdf(&weak),
        Err(KinematicsError::BadEffort {
            joint: "iiwa_joint_7".into(),
            effort: 0.0
        })
    );
    let mesh = IIWA7_URDF.replace(
        r#"<cylinder radius="0.045" length="0.045"/>"#,
        r#"<mesh filename="link_7.obj"/>"#,
    );
    let err = ArmModel::from_urdf(&mesh).unwrap_err();
    assert!(err.to_string().contains("link 'iiwa_link_7'"), "{err}");
    let handless = IIWA7_URDF.replace("\"palm\"", "\"flange\"");
    let err = ArmModel::from_urdf(&handless).unwrap_err();
    assert!(err.to_string().contains("no link 'palm'"), "{err}");
    let path = std::path::Path::new("no/such/arm.urdf");
    let err = ArmModel::load(Some(path)).unwrap_err();
    assert!(err.to_string().starts_with("no/such/arm.urdf: "), "{err}");
}
