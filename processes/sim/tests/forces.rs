//! Forces the hand can make, on grasps of a scanned 1.1 kg bottle that BO found (their queries
//! from a run's results): each finger's load is what its joints can hold, and a lift that
//! starts at the arm's acceleration keeps the grasp that a speed reached in one step lost.
//! Once a finger read 132-198 N here: the solver's impulses on speculative points of another
//! convex piece, millimetres away, that do not act (the forces on the object at rest did not
//! balance by 110-190 N). And on a wood block a finger read 45 N and 6.9 N m on its 2.1 N m
//! joint: a manifold point the solver had stopped solving kept its last impulse.

mod common;

use glance_kinematics::HandModel;
use glance_sim::{ObjectModel, SimConfig, SimWorld};
use shared_types::TactileFrame;

/// Grasps of `bleach_cleanser` from a BO run (seed 2, attempts 69, 72 and 74).
const QUERIES: [[f64; 12]; 3] = [
    [
        0.022958829521490587,
        -0.002648605760935563,
        0.20877117841446727,
        0.04435853730700848,
        0.010343733753873402,
        0.2113634176035287,
        0.00012336866077658493,
        -0.003768281374511684,
        -0.02914129340484667,
        -0.0723526225786717,
        -0.29378726631280727,
        0.021494676539539816,
    ],
    [
        0.0313286286772394,
        0.0018004355684680673,
        0.2072983728622156,
        0.04576010688981638,
        0.011785341657056803,
        0.207809951970066,
        0.0005348590633955999,
        -0.003580246966317084,
        0.005838331071015057,
        -0.13449302008709574,
        -0.2651933650222876,
        0.02084046998644389,
    ],
    [
        0.018600348975809367,
        -0.0038707575722826404,
        0.21066882241474286,
        0.03947661006453329,
        0.007788691437661199,
        0.20866855642588628,
        -0.0007520154969317197,
        -0.004241589577184485,
        -0.007682111555432747,
        -0.21215343855875668,
        -0.28752800783447874,
        0.021128690473419896,
    ],
];

/// A grasp of `wood_block` from a BO run (seed 11, attempt 67): finger 3 on a face the thumb
/// does not oppose.
const BLOCK_QUERY: [f64; 12] = [
    0.004342356604995018,
    -0.022984541364631905,
    0.1577004245953257,
    -0.031244557935792297,
    0.03012899685482931,
    0.1178514561563607,
    0.004935258101976661,
    0.007987612433622851,
    0.1505997130297153,
    -std::f64::consts::FRAC_PI_2,
    -0.2770747792283544,
    0.015778202869438363,
];

/// Each finger's joints carry at most this multiple of their efforts: the servo's overshoot
/// while it settles, as the solver resolves its motor.
const EFFORT_MARGIN: f64 = 1.2;

/// Closes on `query` to `object` (built-in).
fn closed(config: &SimConfig, object: &str, query: &[f64; 12]) -> SimWorld {
    let model = HandModel::sdh2().unwrap();
    let object = ObjectModel::builtin(object).unwrap();
    let mut world = SimWorld::new(config.clone(), model.clone(), object, 1).unwrap();
    let target = model.target_for(query);
    let ex = common::extractor();
    let mut reflex = common::answer_with(&ex);
    let mut frame: Box<TactileFrame> = bytemuck::zeroed_box();
    world
        .close_guarded(
            &target.wrist,
            &target.solution.joints,
            &mut frame,
            &mut reflex,
        )
        .unwrap();
    world
}

/// Closes on a grasp of the bottle.
fn squeezed(config: &SimConfig, query: &[f64; 12]) -> SimWorld {
    closed(config, "bleach_cleanser", query)
}

/// Asserts that every finger of `loads` is within its joints' efforts.
fn within_efforts(loads: &shared_types::HoldLoads) {
    let hand = glance_kinematics::HandModel::sdh2().unwrap();
    for (f, finger) in loads.fingers.iter().enumerate() {
        let limits = hand
            .flexion_efforts(glance_kinematics::Finger::ALL[f])
            .map(|e| EFFORT_MARGIN * e);
        for (torque, limit) in finger.joint_torques.iter().zip(limits) {
            assert!(*torque <= limit, "finger {f}: {torque:.2} N m: {loads:?}");
        }
        assert!(finger.penetration < 0.002, "finger {f}: {loads:?}");
    }
}

#[test]
fn a_squeeze_on_a_scanned_bottle_needs_no_more_torque_than_the_joints_have() {
    let config = SimConfig::default();
    for query in &QUERIES {
        let mut world = squeezed(&config, query);
        let loads = world.squeeze(config.hold.holding_force);
        for (f, finger) in loads.fingers.iter().enumerate() {
            // About the holding force (15 N) and the servo's resistance, not 130-200 N.
            assert!(finger.normal_force < 40.0, "finger {f}: {loads:?}");
            assert!(finger.peak_normal_force < 40.0, "finger {f}: {loads:?}");
        }
        within_efforts(&loads);
    }
}

#[test]
fn a_finger_the_thumb_does_not_oppose_presses_no_harder_than_its_joints_can() {
    let config = SimConfig::default();
    let mut world = closed(&config, "wood_block", &BLOCK_QUERY);
    let squeeze = world.squeeze(config.hold.holding_force);
    // Finger 3 read 45 N (6.9 N m) against the thumb's 17.6 N at right angles to it.
    assert!(squeeze.fingers[2].normal_force < 20.0, "{squeeze:?}");
    within_efforts(&squeeze);
    let lift = world.lift();
    assert!(lift.held, "{lift:?}");
    within_efforts(&lift.loads);
    let shake = world.shake();
    within_efforts(&shake.loads);
}

#[test]
fn a_lift_at_the_arms_acceleration_keeps_a_grasp_a_one_step_start_lost() {
    let mut config = SimConfig::default();
    let query = &QUERIES[2];
    let lift = |config: &SimConfig| {
        let mut world = squeezed(config, query);
        world.squeeze(config.hold.holding_force);
        world.lift()
    };
    let smooth = lift(&config);
    assert!(smooth.held, "{smooth:?}");
    // Up to speed in one 1 ms step: every finger let go at once and the object stayed behind.
    config.hold.lift_acceleration = config.hold.lift_speed / config.physics.dt;
    let jerked = lift(&config);
    assert!(!jerked.held && jerked.displacement > 0.1, "{jerked:?}");
}
