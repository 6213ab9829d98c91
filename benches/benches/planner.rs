//! Grasp quality and search costs: PFC with N_S = 10 and 100 for three contacts (and at 10
//! carrying a 1 kg load through the lift and shake), one BO ask() in
//! 12-D at 10, 60 and 300 observations, the surrogate's refit at 60 and 300, and the arm's
//! reach test of one query with and without the hold test's path.

use std::time::Duration;

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use glance_planner::{
    BayesOpt, BoConfig, ComEstimate, Contact, Domain, Hyper, Optimizer, PfcConfig, Sphere,
    Surrogate, probability_of_force_closure,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn pfc(c: &mut Criterion) {
    let r = 0.05;
    let contacts: Vec<Contact> = (0..3)
        .map(|k| {
            let a = k as f64 * std::f64::consts::TAU / 3.0;
            let n = [a.cos(), a.sin(), 0.0];
            Contact {
                point: n.map(|v| v * r),
                normal: n,
            }
        })
        .collect();
    let sphere = Sphere {
        centre: [0.0; 3],
        radius: r,
    };
    let com = ComEstimate {
        mean: [0.0; 3],
        covariance: [[1e-6, 0.0, 0.0], [0.0, 1e-6, 0.0], [0.0, 0.0, 1e-6]],
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    // 10: the search's N_S; 100: the confirmed PFC of every attempt on which all fingers touched.
    // With a 1 kg load to carry, each closed sample also solves five cone programs.
    for (samples, mass_kg) in [(10, 0.0), (100, 0.0), (10, 1.0)] {
        let mut config = PfcConfig {
            samples,
            ..PfcConfig::physical()
        };
        config.load.mass_kg = mass_kg;
        let load = if mass_kg > 0.0 { "_carrying_1kg" } else { "" };
        c.bench_function(&format!("pfc_ns{samples}_3_contacts{load}"), |b| {
            b.iter(|| {
                probability_of_force_closure(&contacts, &com, r, Some(&sphere), &config, &mut rng)
            })
        });
    }
}

fn ask(c: &mut Criterion) {
    let domain = Domain::new(vec![0.0; 12], vec![1.0; 12]).expect("valid box");
    let mut group = c.benchmark_group("bo_ask_12d");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(3));
    for n in [10, 60, 300] {
        let mut bo = BayesOpt::new(domain.clone(), BoConfig::default(), 2);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..n {
            let x: Vec<f64> = (0..12).map(|_| rng.random::<f64>()).collect();
            let y = -x.iter().map(|v| (v - 0.3).powi(2)).sum::<f64>();
            bo.tell(&x, y);
        }
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter_batched(|| bo.clone(), |mut bo| bo.ask(), BatchSize::LargeInput)
        });
    }
    group.finish();
}

/// The surrogate's marginal-likelihood refit (every `refit_every` observations) at the sizes of
/// a search and of the attempts-to-10 study's longest runs.
fn refit(c: &mut Criterion) {
    let mut group = c.benchmark_group("bo_refit_12d");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(5));
    for n in [60, 300] {
        let mut gp = Surrogate::new(Hyper::PAPER);
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        for _ in 0..n {
            let x: Vec<f64> = (0..12).map(|_| rng.random::<f64>()).collect();
            let y = -x.iter().map(|v| (v - 0.3).powi(2)).sum::<f64>();
            gp.add(x, y);
        }
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter_batched(
                || gp.clone(),
                |mut gp| gp.fit_marginal_likelihood(),
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

/// The arm's reach test of one query the iiwa admits: its grasp pose and stand-off alone, and
/// with the hold test's lift and shake (8 more solves, each from the last).
fn reach(c: &mut Criterion) {
    use glance_kinematics::{ArmModel, HandModel};
    use glance_planner::{Reach, ReachConfig, Restrict};
    let hand = HandModel::sdh2().expect("the built-in hand");
    let with_path = ReachConfig {
        restrict: Restrict::Arm,
        ..ReachConfig::default()
    };
    let pose_only = ReachConfig {
        lift_height: 0.0,
        shake_turn_rad: 0.0,
        ..with_path
    };
    // A pinch across a 6 cm object 10 cm above the table, from the side facing the arm.
    let query = [
        0.03, 0.0, 0.1, -0.03, 0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
    ];
    let mut group = c.benchmark_group("arm_reach");
    group.sample_size(20);
    for (name, config) in [
        ("pose_and_standoff", pose_only),
        ("with_hold_path", with_path),
    ] {
        let arm = ArmModel::iiwa7().expect("the built-in arm");
        let reach = Reach::new(&config, arm, hand.clone());
        let admitted = reach.admits(&query);
        group.bench_function(format!("{name}_admitted_{admitted}"), |b| {
            b.iter(|| reach.admits(std::hint::black_box(&query)))
        });
    }
    group.finish();
}

criterion_group!(benches, pfc, ask, refit, reach);
criterion_main!(benches);
