//! BO against the baseline-style Gaussian search on standard test functions (Branin 2-D,
//! Hartmann 6-D, Rosenbrock 12-D), same budget, median best over 10 seeds.

use glance_planner::{BayesOpt, BoConfig, Domain, GaussianSearch, Hyper, Optimizer};

fn branin(x: &[f64]) -> f64 {
    let (a, b, c) = (
        1.0,
        5.1 / (4.0 * std::f64::consts::PI.powi(2)),
        5.0 / std::f64::consts::PI,
    );
    let (r, s, t) = (6.0, 10.0, 1.0 / (8.0 * std::f64::consts::PI));
    a * (x[1] - b * x[0] * x[0] + c * x[0] - r).powi(2) + s * (1.0 - t) * x[0].cos() + s
}

fn hartmann6(x: &[f64]) -> f64 {
    const ALPHA: [f64; 4] = [1.0, 1.2, 3.0, 3.2];
    const A: [[f64; 6]; 4] = [
        [10.0, 3.0, 17.0, 3.5, 1.7, 8.0],
        [0.05, 10.0, 17.0, 0.1, 8.0, 14.0],
        [3.0, 3.5, 1.7, 10.0, 17.0, 8.0],
        [17.0, 8.0, 0.05, 10.0, 0.1, 14.0],
    ];
    const P: [[f64; 6]; 4] = [
        [0.1312, 0.1696, 0.5569, 0.0124, 0.8283, 0.5886],
        [0.2329, 0.4135, 0.8307, 0.3736, 0.1004, 0.9991],
        [0.2348, 0.1451, 0.3522, 0.2883, 0.3047, 0.6650],
        [0.4047, 0.8828, 0.8732, 0.5743, 0.1091, 0.0381],
    ];
    -(0..4)
        .map(|i| {
            ALPHA[i]
                * (-(0..6)
                    .map(|j| A[i][j] * (x[j] - P[i][j]).powi(2))
                    .sum::<f64>())
                .exp()
        })
        .sum::<f64>()
}

fn rosenbrock(x: &[f64]) -> f64 {
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

struct Problem {
    name: &'static str,
    f: fn(&[f64]) -> f64,
    domain: Domain,
    budget: usize,
}

/// Best (lowest) value found: optimisers maximise -f.
fn run(opt: &mut dyn Optimizer, f: fn(&[f64]) -> f64, budget: usize) -> f64 {
    for _ in 0..budget {
        let x = opt.ask();
        let y = -f(&x);
        opt.tell(&x, y);
    }
    -opt.best().expect("observations were told").1
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

#[test]
fn bo_beats_gaussian_search_on_standard_functions() {
    let problems = [
        Problem {
            name: "Branin 2-D",
            f: branin,
            domain: Domain::new(vec![-5.0, 0.0], vec![10.0, 15.0]).unwrap(),
            budget: 25,
        },
        Problem {
            name: "Hartmann 6-D",
            f: hartmann6,
            domain: Domain::new(vec![0.0; 6], vec![1.0; 6]).unwrap(),
            budget: 40,
        },
        Problem {
            name: "Rosenbrock 12-D",
            f: rosenbrock,
            domain: Domain::new(vec![-2.0; 12], vec![2.0; 12]).unwrap(),
            budget: 50,
        },
    ];
    let fitted = BoConfig {
        fit_marginal_likelihood: true,
        ..BoConfig::default()
    };
    let paper = BoConfig {
        hyper: Hyper::PAPER,
        ..BoConfig::default()
    };
    let seeds = 0..10u64;
    println!(
        "| function | budget | BO (ML-fitted) | BO (paper hyperparameters) | Gaussian search |"
    );
    println!("|---|---:|---:|---:|---:|");
    for p in &problems {
        let median_best = |make: &dyn Fn(u64) -> Box<dyn Optimizer>| {
            median(
                seeds
                    .clone()
                    .map(|s| run(make(s).as_mut(), p.f, p.budget))
                    .collect(),
            )
        };
        let bo_ml = median_best(&|s| Box::new(BayesOpt::new(p.domain.clone(), fitted, s)));
        let bo_paper = median_best(&|s| Box::new(BayesOpt::new(p.domain.clone(), paper, s)));
        let gauss = median_best(&|s| Box::new(GaussianSearch::centred(p.domain.clone(), s)));
        println!(
            "| {} | {} | {bo_ml:.4} | {bo_paper:.4} | {gauss:.4} |",
            p.name, p.budget
        );
        assert!(
            bo_ml < gauss,
            "{}: BO median best {bo_ml} is not better than Gaussian search {gauss}",
            p.name
        );
    }
}

#[test]
fn asks_stay_in_the_box_and_runs_are_reproducible() {
    let domain = Domain::new(vec![-1.0, 2.0, 0.0], vec![1.0, 3.0, 0.5]).unwrap();
    let trace = |seed| {
        let mut bo = BayesOpt::new(domain.clone(), BoConfig::default(), seed);
        (0..8)
            .map(|_| {
                let x = bo.ask();
                assert!(
                    x.iter()
                        .zip(domain.lower.iter().zip(&domain.upper))
                        .all(|(v, (l, u))| v >= l && v <= u)
                );
                bo.tell(&x, -x.iter().map(|v| v * v).sum::<f64>());
                x
            })
            .collect::<Vec<_>>()
    };
    assert_eq!(trace(4), trace(4));
    assert_ne!(trace(4), trace(5));
    assert!(Domain::new(vec![1.0], vec![0.0]).is_err());
}
