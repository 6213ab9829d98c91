//! The shape model's costs: adding one touch (incremental, O(n^2)) against refitting from
//! scratch at the same size, a 64^3 mean/variance grid, and mesh extraction.

use std::time::Duration;

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use glance_gpis::{Gpis, GpisConfig, Kind, Observation, SceneBox, extract};

/// n support points on and around a 5 cm sphere, deterministic.
fn observations(n: usize) -> Vec<Observation> {
    (0..n)
        .map(|i| {
            let golden = i as f64 * 2.399_963;
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let radius = if i % 7 == 0 { 0.07 } else { 0.05 };
            Observation {
                point: [
                    radius * r * golden.cos(),
                    radius * r * golden.sin(),
                    radius * z,
                ],
                kind: if i % 7 == 0 {
                    Kind::FreeSpace
                } else {
                    Kind::Camera
                },
            }
        })
        .collect()
}

fn scene() -> SceneBox {
    SceneBox {
        min: [-0.1; 3],
        max: [0.1; 3],
    }
}

fn model_of(n: usize) -> Gpis {
    let mut model = Gpis::empty(scene(), GpisConfig::default()).expect("valid config");
    model.add_all(&observations(n)).expect("points fit");
    model
}

fn add_versus_refit(c: &mut Criterion) {
    let mut group = c.benchmark_group("gpis_update");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(2));
    for n in [250, 500, 1000, 2000] {
        let base = model_of(n);
        group.bench_with_input(BenchmarkId::new("add_one_contact", n), &n, |b, _| {
            b.iter_batched(
                || base.clone(),
                |mut m| m.add_contact([0.0, 0.0, -0.05]).expect("in the scene"),
                BatchSize::LargeInput,
            )
        });
        let obs = observations(n + 1);
        group.bench_with_input(BenchmarkId::new("refit", n), &n, |b, _| {
            b.iter(|| {
                let mut m = Gpis::empty(scene(), GpisConfig::default()).expect("valid config");
                m.add_all(&obs).expect("points fit");
                m
            })
        });
    }
    group.finish();
}

fn grid_and_mesh(c: &mut Criterion) {
    let model = model_of(500);
    let n = 64;
    let s = scene();
    let mut grid = Vec::with_capacity(n * n * n);
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                grid.push(s.cell_centre(n, i, j, k));
            }
        }
    }
    let mut group = c.benchmark_group("gpis_query_n500");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(2));
    group.bench_function("grid64_mean", |b| {
        b.iter(|| grid.iter().map(|p| model.mean(p)).sum::<f64>())
    });
    group.bench_function("grid64_mean_variance", |b| {
        b.iter(|| model.predict_batch(&grid))
    });
    group.bench_function("mesh_grid40", |b| b.iter(|| extract(&model, 40)));
    group.finish();
}

criterion_group!(benches, add_versus_refit, grid_and_mesh);
criterion_main!(benches);
