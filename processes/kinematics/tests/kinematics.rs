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

#[test]
fn ik_for_pad_centres_returns_the_angles_of_their_fk() {
    let hand = hand();
    let q: JointAngles = [0.4, 0.3, 0.5, -0.2, 0.9, 0.6, 0.1];
    let pads = hand.pad_centres(&q);
    let s = hand.solve_with_knuckle_at(q[0], &pads, glance_kinematics::EndPoint::DistalPad);
    assert!(s.max_distance() < 1e-9, "{}", s.max_distance());
    for (a, b) in s.joints.iter().zip(&q) {
        assert!((a - b).abs() < 1e-6, "{:?} vs {q:?}", s.joints);
    }
}

#[test]
fn the_fingertip_follows_from_the_distal_pad_pose() {
    let hand = hand();
    let q: JointAngles = [0.4, 0.3, 0.5, -0.2, 0.9, 0.6, 0.1];
    let (tips, pads) = (hand.fingertips(&q), hand.pad_poses(&q));
    for f in Finger::ALL {
        let tip = pads[2 * f as usize + 1] * hand.fingertip_in_distal_pad(f);
        assert!(
            (tip - tips[f as usize]).norm() < 1e-12,
            "{f:?}: {tip} vs {}",
            tips[f as usize]
        );
    }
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
            "<cylinder radius=\"0.014\" length=\"0.0865\"/>",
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
    let e = broken(|s| s.replacen("effort=\"1.4\"", "effort=\"0\"", 1));
    assert!(
        matches!(&e, KinematicsError::BadEffort { joint, .. } if joint == "thumb_distal"),
        "{e}"
    );
    let e = broken(|s| s.replacen("velocity=\"1.745\"", "", 1));
    assert!(e.to_string().contains("velocity"), "{e}");
    assert!(e.to_string().starts_with("URDF"), "{e}");
}

#[test]
fn the_flexion_joints_torque_limits_are_the_urdfs_efforts() {
    let hand = HandModel::sdh2().unwrap();
    for finger in glance_kinematics::Finger::ALL {
        assert_eq!(hand.flexion_efforts(finger), [2.1, 1.4]);
    }
    let weaker = SDH2_URDF.replacen("effort=\"1.4\"", "effort=\"0.7\"", 1);
    let weaker = HandModel::from_urdf(&weaker).unwrap();
    assert_eq!(
        weaker.flexion_efforts(glance_kinematics::Finger::Thumb),
        [2.1, 0.7]
    );
}

#[test]
fn a_hand_model_file_loads_and_its_errors_name_the_file() {
    let dir = std::env::temp_dir().join(format!("glance-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let good = dir.join("hand.urdf");
    std::fs::write(&good, SDH2_URDF).unwrap();
    assert!(HandModel::load(Some(&good)).is_ok());
    assert!(
        HandModel::load(None).is_ok(),
        "without a file: the shipped SDH2"
    );
    let bad = dir.join("bad.urdf");
    std::fs::write(&bad, SDH2_URDF.replacen("velocity=\"1.745\"", "", 1)).unwrap();
    let e = HandModel::load(Some(&bad)).unwrap_err().to_string();
    assert!(e.contains("bad.urdf") && e.contains("velocity"), "{e}");
    let e = HandModel::load(Some(&dir.join("missing.urdf")))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.urdf"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

mod query {
    use glance_kinematics::query::{APPROACH, DIM, FINGER1, GRASP_POINT, THUMB};
    use glance_kinematics::{HandModel, JointAngles};
    use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

    fn lcg(state: &mut u64) -> f64 {
        *state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn a_query_becomes_a_wrist_pose_and_joints_whose_pads_reach_its_targets() {
        let hand = HandModel::sdh2().unwrap();
        let mut s = 9u64;
        let mut reachable = 0;
        let mut misses = Vec::new();
        for _ in 0..60 {
            let mut q: JointAngles = [0.0; 7];
            q[0] = 0.1 + 1.3 * lcg(&mut s);
            for (j, angle) in q.iter_mut().enumerate().skip(1) {
                // proximal joints at odd indices, distal at even
                *angle = if j % 2 == 1 {
                    0.2 + 0.6 * lcg(&mut s)
                } else {
                    0.1 + 0.9 * lcg(&mut s)
                };
            }
            let wrist = Isometry3::from_parts(
                Translation3::new(lcg(&mut s) - 0.5, lcg(&mut s) - 0.5, 0.3),
                UnitQuaternion::from_euler_angles(
                    lcg(&mut s) - 0.5,
                    lcg(&mut s) - 0.5,
                    3.0 * lcg(&mut s),
                ),
            );
            let x = hand.query_for(&wrist, &q);
            let target = hand.target_for(&x);
            assert!(
                (target.wrist.rotation.angle_to(&wrist.rotation)).abs() < 1e-9,
                "the wrist keeps the query's orientation"
            );
            misses.push(target.solution.max_distance());
            if target.solution.max_distance() < 1e-9 {
                reachable += 1;
                let tips = hand.pad_centres(&target.solution.joints);
                for (tip, range) in [(tips[0], THUMB), (tips[1], FINGER1)] {
                    let want = Point3::new(x[range.start], x[range.start + 1], x[range.start + 2]);
                    assert!((target.wrist * tip - want).norm() < 1e-9);
                }
            }
        }
        misses.sort_by(f64::total_cmp);
        println!(
            "{reachable}/60 queries from real configurations reachable after the palm placement; misses: median {:.4} m, max {:.4} m",
            misses[30], misses[59]
        );
        assert!(
            reachable >= 30,
            "most queries made from real configurations are reachable ({reachable}/60)"
        );
    }

    #[test]
    fn a_pinch_opposes_finger_one_to_the_thumb_without_turning_the_knuckle() {
        let hand = HandModel::sdh2().unwrap();
        // Pinches 60 to 100 mm wide, from above and from the side (a quarter swing).
        for (width, swing) in [(0.06, 0.0), (0.08, 1.5), (0.1, -1.5), (0.075, 0.7)] {
            let mut x = [0.0; DIM];
            x[THUMB].copy_from_slice(&[width / 2.0, 0.0, 0.12]);
            x[FINGER1].copy_from_slice(&[-width / 2.0, 0.0, 0.12]);
            x[9] = swing;
            let target = hand.target_for(&x);
            let knuckle = target.solution.joints[0];
            assert!(knuckle.abs() < 0.05, "width {width}: knuckle {knuckle} rad");
            let miss = target.solution.max_distance();
            assert!(
                miss < 1e-6,
                "width {width}, swing {swing}: misses by {miss} m"
            );
            let back = hand.query_for(&target.wrist, &target.solution.joints);
            assert!((back[9] - swing).abs() < 1e-6, "{} vs {swing}", back[9]);
        }
    }

    #[test]
    fn the_approach_offset_backs_the_palm_off_along_its_normal() {
        let hand = HandModel::sdh2().unwrap();
        let mut x = [0.0; DIM];
        x[THUMB].copy_from_slice(&[0.0, -0.03, 0.1]);
        x[FINGER1].copy_from_slice(&[0.0, 0.03, 0.1]);
        let near = hand.target_for(&x).wrist;
        x[APPROACH] = 0.02;
        let far = hand.target_for(&x).wrist;
        let shift = far.translation.vector - near.translation.vector;
        // Zero angles: the palm faces straight down, so backing off raises it.
        assert!(
            (shift - Vector3::new(0.0, 0.0, 0.02)).norm() < 1e-12,
            "{shift}"
        );
        let midpoint = near.inverse() * Point3::new(0.0, 0.0, 0.1);
        assert!(
            (midpoint.y - GRASP_POINT[1]).abs() < 1e-12
                && (midpoint.z - GRASP_POINT[2]).abs() < 1e-12
        );
        let thumb = near.inverse() * Point3::new(0.0, -0.03, 0.1);
        assert!(
            thumb.x.abs() < 1e-12,
            "the thumb target lies in the thumb's plane"
        );
    }
}
