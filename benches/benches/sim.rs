//! Simulator and tactile costs: a physics step with the hand closed on the wood block, the
//! camera cloud at 160x120, filling a tactile frame from the contacts, and extracting the
//! contacts from a frame.

use criterion::{Criterion, criterion_group, criterion_main};
use glance_kinematics::HandModel;
use glance_sim::parallel_grasp;
use glance_sim::{ObjectModel, ReflexAnswer, SimConfig, SimWorld};
use glance_tactile::{Extractor, TactileConfig};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use shared_types::TactileFrame;

fn closed_on_block() -> (SimWorld, Extractor, Box<TactileFrame>) {
    let hand = HandModel::sdh2().unwrap();
    let extractor = Extractor::new(TactileConfig::default(), &hand);
    let object = ObjectModel::builtin("wood_block").unwrap();
    let mut world = SimWorld::new(SimConfig::default(), hand, object, 1).unwrap();
    let wrist = Isometry3::from_parts(
        Translation3::new(0.0, 0.0, 0.31),
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI),
    );
    let q = parallel_grasp(0.0, [-0.0309, -0.05, -0.05], 0.0865);
    let mut frame: Box<TactileFrame> = bytemuck::zeroed_box();
    let mut reflex = |f: &TactileFrame| {
        Some(ReflexAnswer {
            seq: 1,
            contacts: extractor.extract(f),
            missed: 0,
        })
    };
    let out = world
        .close_guarded(&wrist, &q, &mut frame, &mut reflex)
        .unwrap();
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

criterion_group!(benches, sim);
criterion_main!(benches);
