//! The shape model's costs: adding one touch (incremental, O(n^2)), with and without its
//! normal, against refitting from scratch at the same size, a 64^3 mean/variance grid, mesh
//! extraction, and the published centre of mass (16^3 cells): built for a trial's first
//! model, and brought up to date after an attempt's three touches with their normals (what
//! the process does per attempt); and a trial's first model from the camera's raw cloud (the
//! support found, the object segmented, the camera's free space with and without).

use std::time::Duration;

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use glance_gpis::tracker::scan_model;
use glance_gpis::{
    CameraView, CentreOfMassGrid, Gpis, GpisConfig, Kind, Observation, RaysConfig, SceneBox,
    centre_of_mass, extract, segment, support_plane,
};

/// n support points on and around a 5 cm sphere, deterministic.
fn observations(n: usize) -> Vec<Observation> {
    (0..n)
        .map(|i| {
            let golden = i as f64 * 2.399_963;
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).sqrt();
            let radius = if i % 7 == 0 { 0.07 } else { 0.05 };
            Observation::new(
                [
                    radius * r * golden.cos(),
                    radius * r * golden.sin(),
                    radius * z,
                ],
                if i % 7 == 0 {
                    Kind::FreeSpace
                } else {
                    Kind::Camera
                },
            )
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
        // The same touch with its normal: the point and two tangent slopes, three rows.
        group.bench_with_input(
            BenchmarkId::new("add_one_touch_with_normal", n),
            &n,
            |b, _| {
                b.iter_batched(
                    || base.clone(),
                    |mut m| {
                        m.add_touch([0.0, 0.0, -0.05], Some([0.0, 0.0, -1.0]))
                            .expect("in the scene")
                    },
                    BatchSize::LargeInput,
                )
            },
        );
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

/// What the camera sees of a 4 cm x 10 cm cylinder standing at the origin (the near half,
/// 4 mm apart), the model built from it as at a trial start, and `touches` contacts on the
/// far side.
fn camera_model(touches: usize) -> Gpis {
    let mut cloud = Vec::new();
    for i in 0..25 {
        for j in 0..40 {
            let a = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * f64::from(i) / 24.0;
            cloud.push([0.04 * a.cos(), 0.04 * a.sin(), 0.0025 * f64::from(j)]);
        }
    }
    let mut model = Gpis::from_camera(&cloud, GpisConfig::default()).expect("a valid cloud");
    for t in 0..touches {
        let a = std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * t as f64 / touches as f64;
        let z = 0.02 + 0.06 * (t % 4) as f64 / 3.0;
        model
            .add_contact([0.04 * a.cos(), 0.04 * a.sin(), z])
            .expect("in the scene");
    }
    model
}

fn centre_of_mass_grid(c: &mut Criterion) {
    let model = camera_model(60);
    let n = 16;
    let mut followed = CentreOfMassGrid::new(n);
    followed.update(&model, || false).expect("never stopped");
    let mut group = c.benchmark_group(format!("gpis_com16_n{}", model.len()));
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(3));
    group.bench_function("first_model", |b| b.iter(|| centre_of_mass(&model, n)));
    // What the process does over a trial's attempts: three touches in, the grid brought up to
    // date, 20 times (per attempt: a twentieth of it).
    group.bench_function("twenty_attempts", |b| {
        b.iter_batched(
            || (model.clone(), followed.clone()),
            |(mut m, mut grid)| {
                for a in 0..20 {
                    let angle = 0.3 * f64::from(a);
                    for (t, z) in [0.02, 0.05, 0.08].into_iter().enumerate() {
                        let u = angle + 2.0 * t as f64;
                        m.add_touch(
                            [0.04 * u.cos(), 0.04 * u.sin(), z],
                            Some([u.cos(), u.sin(), 0.0]),
                        )
                        .expect("in the scene");
                    }
                    grid.update(&m, || false).expect("never stopped");
                }
                grid
            },
            BatchSize::LargeInput,
        )
    });
    group.finish();
}

/// A raw depth image of 160 x 120 rays from (0.55, 0, 0.35): the chips can's cylinder where
/// a ray meets it first, else the table (every ray below the horizon does).
fn raw_cloud() -> Vec<[f64; 3]> {
    let eye = [0.55, 0.0, 0.35];
    let mut out = Vec::new();
    for u in 0..160 {
        for v in 0..120 {
            let (a, b) = (
                (f64::from(u) - 79.5) * 0.0049,
                (f64::from(v) - 59.5) * 0.0049,
            );
            let d = [-0.91, a, -0.41 - b];
            let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let d = d.map(|x| x / n);
            // Ray against the cylinder r = 37.5 mm, 0 <= z <= 0.242.
            let (qa, qb) = (d[0] * d[0] + d[1] * d[1], eye[0] * d[0] + eye[1] * d[1]);
            let qc = eye[0] * eye[0] + eye[1] * eye[1] - 0.0375f64.powi(2);
            let side = (qb * qb - qa * qc >= 0.0).then(|| (-qb - (qb * qb - qa * qc).sqrt()) / qa);
            let t = match side.filter(|t| (0.0..=0.242).contains(&(eye[2] + d[2] * t))) {
                Some(t) => t,
                None if d[2] < 0.0 => -eye[2] / d[2],
                None => continue,
            };
            out.push([0, 1, 2].map(|k| eye[k] + d[k] * t));
        }
    }
    out
}

/// A trial's first model from the camera's raw cloud: the support found and the object
/// segmented, then the model with and without the camera's free space.
fn scan(c: &mut Criterion) {
    let raw = raw_cloud();
    let view = CameraView {
        eye: [0.55, 0.0, 0.35],
        forward: [-0.91, 0.0, -0.41],
    };
    let config = GpisConfig::default();
    let mut group = c.benchmark_group(format!("gpis_scan_{}_points", raw.len()));
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(3));
    group.bench_function("support_and_segment", |b| {
        b.iter(|| {
            let plane = support_plane(&raw, &config.support);
            segment(&raw, plane, config.support.inlier_m, Some(&view))
        })
    });
    for budget in [0, 96] {
        let with = GpisConfig {
            rays: RaysConfig {
                budget,
                ..RaysConfig::default()
            },
            ..config
        };
        group.bench_function(BenchmarkId::new("first_model_rays_budget", budget), |b| {
            b.iter(|| scan_model(&raw, Some(&view), with).expect("a model"))
        });
    }
    group.finish();
}

criterion_group!(
    benches,
    add_versus_refit,
    grid_and_mesh,
    centre_of_mass_grid,
    scan
);
criterion_main!(benches);
