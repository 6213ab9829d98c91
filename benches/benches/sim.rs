//! Simulator and tactile costs: a physics step with the hand closed on the wood block, the
//! camera cloud at 160x120, filling a tactile frame from the contacts, and extracting the
//! contacts from a frame; and what the arm costs: an attempt (place and guarded close) with
//! the floating hand against the hand on the iiwa, the arm's inverse kinematics of a grasp
//! pose, and one step of its path tracking.

use criterion::{Criterion, criterion_group, criterion_main};
use glance_kinematics::arm::READY_DEG;
use glance_kinematics::{ArmModel, HandModel, IkSettings, JointAngles};
use glance_sim::config::Mount;
use glance_sim::parallel_grasp;
use glance_sim::{CloseOutcome, ObjectModel, ReflexAnswer, SimConfig, SimWorld};
use glance_tactile::{Extractor, TactileConfig};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use shared_types::TactileFrame;

/// The block grasp from above: the palm 0.31 m up, facing down.
fn block_grasp() -> (Isometry3<f64>, JointAngles) {
    let wrist = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.31),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    );
    (wrist, parallel_grasp(0.0, [-0.0309, -0.05, -0.05], 0.0865))
}

/// The world of the wood block with the hand on `mount`.
fn block_world(mount: Mount) -> (SimWorld, Extractor) {
    let hand = HandModel::sdh2().unwrap();
    let extractor = Extractor::new(TactileConfig::default(), &hand);
    let object = ObjectModel::builtin("wood_block").unwrap();
    let config = SimConfig {
        mount,
        ..SimConfig::default()
    };
    (SimWorld::new(config, hand, object, 1).unwrap(), extractor)
}

/// One attempt: the scene reset, the hand placed and closed on the block.
fn attempt(world: &mut SimWorld, extractor: &Extractor, frame: &mut TactileFrame) -> CloseOutcome {
    let (wrist, q) = block_grasp();
    let mut reflex = |f: &TactileFrame| {
        Some(ReflexAnswer {
            seq: 1,
            contacts: extractor.extract(f),
            missed: 0,
        })
    };
    world.reset(1);
    world.close_guarded(&wrist, &q, frame, &mut reflex).unwrap()
}

fn closed_on_block() -> (SimWorld, Extractor, Box<TactileFrame>) {
    let (mut world, extractor) = block_world(Mount::Floating);
    let mut frame: Box<TactileFrame> = bytemuck::zeroed_box();
    let out = attempt(&mut world, &extractor, &mut frame);
    // The step is timed with pads pressing on the block. Since the solver went from 8 x 1 to
    // 2 x 4 passes, the thumb of this close no longer reaches the block (8 x 1: at step 346);
    // fingers 1 and 3 still touch it.
    assert!(
        out.first_contact[1..].iter().all(Option::is_some),
        "{out:?}"
    );
    (world, extractor, frame)
}

fn sim(c: &mut Criterion) {
    let (mut world, extractor, mut frame) = closed_on_block();
    let mut group = c.benchmark_group("sim");
    group.bench_function("physics step, hand closed on the block", |b| {
        b.iter(|| world.step())
    });
    group.bench_function("tactile frame from contacts", |b| {
        b.iter(|| world.fill_tactile_frame(&mut frame))
    });
    group.bench_function("camera cloud 160x120", |b| b.iter(|| world.capture()));
    group.bench_function("tactile extraction per frame", |b| {
        b.iter(|| extractor.extract(std::hint::black_box(&frame)))
    });
    group.finish();
}

fn arm(c: &mut Criterion) {
    let mut group = c.benchmark_group("arm");
    group.sample_size(10);
    let mut frame: Box<TactileFrame> = bytemuck::zeroed_box();
    for (name, mount) in [
        ("floating hand", Mount::Floating),
        ("hand on the iiwa", Mount::Iiwa),
    ] {
        let (mut world, extractor) = block_world(mount);
        group.bench_function(format!("attempt, {name}"), |b| {
            b.iter(|| attempt(&mut world, &extractor, &mut frame))
        });
        attempt(&mut world, &extractor, &mut frame);
        group.bench_function(format!("physics step closed on the block, {name}"), |b| {
            b.iter(|| world.step())
        });
    }
    let arm = ArmModel::iiwa7().unwrap();
    let ready = READY_DEG.map(f64::to_radians);
    let (wrist, _) = block_grasp();
    let settings = IkSettings::default();
    group.bench_function("inverse kinematics of the grasp pose from ready", |b| {
        b.iter(|| {
            arm.solve(std::hint::black_box(&wrist), &ready, &settings)
                .unwrap()
        })
    });
    let at = arm.solve(&wrist, &ready, &settings).unwrap().joints;
    let step = wrist * Translation3::new(0.0002, 0.0, 0.0);
    let tracking = IkSettings {
        restarts: 0,
        ..settings
    };
    group.bench_function("one step of path tracking (0.2 mm)", |b| {
        b.iter(|| {
            arm.solve_from(std::hint::black_box(&step), &at, &at, &tracking)
                .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, sim, arm);
criterion_main!(benches);
