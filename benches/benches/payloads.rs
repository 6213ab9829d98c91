//! Micro-benchmarks of the plumbing every message pays for: validation of each payload on
//! receive, an in-process publish -> drain through iceoryx2 shared memory, and the metrics
//! snapshot a process's loop takes on each tick.

use std::time::Duration;

use bytemuck::Zeroable;
use criterion::{Criterion, criterion_group, criterion_main};
use glance_benches::scenario::{contacts_from, fill_cloud, fill_frame};
use glance_runtime::{Instance, Metrics, ProcessContext};
use shared_types::point_cloud::CLOUD_CAPACITY;
use shared_types::{ContactSet, Payload, PointCloud, Stage, TactileFrame, topics};

fn validation(c: &mut Criterion) {
    let mut cloud: Box<PointCloud> = bytemuck::allocation::zeroed_box();
    fill_cloud(&mut cloud, 0, true);
    // 8192 points, the figure the README quotes (the capacity was 8192 then); a full cloud of
    // CLOUD_CAPACITY points is the same work per point.
    cloud.count = 8192.min(CLOUD_CAPACITY) as u32;
    let mut frame = TactileFrame::zeroed();
    fill_frame(&mut frame, 0, true);
    let mut contacts = ContactSet::zeroed();
    contacts_from(&frame, &mut contacts);
    let mut group = c.benchmark_group("validate");
    group.bench_function("point_cloud_8192", |b| {
        b.iter(|| std::hint::black_box(cloud.as_ref()).validate())
    });
    group.bench_function("tactile_frame", |b| {
        b.iter(|| std::hint::black_box(&frame).validate())
    });
    group.bench_function("contact_set", |b| {
        b.iter(|| std::hint::black_box(&contacts).validate())
    });
    group.finish();
}

fn publish_drain(c: &mut Criterion) {
    let instance = Instance::new(&format!("crit-{}", std::process::id())).expect("valid instance");
    let ctx = ProcessContext::new("criterion", Stage::Probe, instance).expect("node");
    let contacts_pub = ctx.publisher(&topics::TACTILE_CONTACTS).expect("publisher");
    let contacts_sub = ctx
        .subscriber(&topics::TACTILE_CONTACTS)
        .expect("subscriber");
    let cloud_pub = ctx.publisher(&topics::CAMERA_CLOUD).expect("publisher");
    let cloud_sub = ctx.subscriber(&topics::CAMERA_CLOUD).expect("subscriber");
    let mut group = c.benchmark_group("publish_drain");
    group.bench_function("contact_set", |b| {
        b.iter(|| {
            contacts_pub.publish(|c| c.header.seq = 1).expect("publish");
            contacts_sub.drain(|m| {
                std::hint::black_box(m.payload.header.seq);
            })
        })
    });
    group.bench_function("point_cloud_64k", |b| {
        b.iter(|| {
            cloud_pub
                .publish(|c| fill_cloud(c, 1, true))
                .expect("publish");
            cloud_sub.drain(|m| {
                std::hint::black_box(m.payload.count);
            })
        })
    });
    group.finish();
}

/// A process's metrics as the simulator's look after a run: a dozen histograms, one with tens of
/// thousands of samples spread over three decades.
fn metrics_snapshot(c: &mut Criterion) {
    let mut metrics = Metrics::new("bench");
    for stage in 0..12 {
        let name = format!("stage/bench/{stage}");
        for i in 0..40_000u64 {
            metrics.record(&name, 1_000 + (i * 7919) % 1_000_000);
        }
    }
    c.bench_function("metrics/snapshot", |b| {
        b.iter(|| std::hint::black_box(metrics.snapshot()))
    });
}

criterion_group! {
    name = benches;
    config = Criterion::default().measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_secs(1));
    targets = validation, publish_drain, metrics_snapshot
}
criterion_main!(benches);
