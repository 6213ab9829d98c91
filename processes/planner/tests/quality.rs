//! Force closure and PFC on hand-made grasps with known answers, against an independent
//! epsilon (brute-force facet enumeration), and the properties epsilon and PFC must have.

use glance_planner::{
    ComEstimate, ConeModel, Contact, PfcConfig, Sphere, Surface, ferrari_canny, grasp_wrenches,
    nominal_epsilon, probability_of_force_closure,
};
use nalgebra::SMatrix;
use proptest::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const R: f64 = 0.05;

fn on_sphere(theta: f64, z: f64) -> Contact {
    let r = (1.0 - z * z).sqrt();
    let n = [r * theta.cos(), r * theta.sin(), z];
    Contact {
        point: n.map(|v| v * R),
        normal: n,
    }
}

fn tripod() -> Vec<Contact> {
    (0..3)
        .map(|k| on_sphere(k as f64 * std::f64::consts::TAU / 3.0, 0.0))
        .collect()
}

fn pfc(contacts: &[Contact], config: &PfcConfig, samples: usize, seed: u64) -> f64 {
    let config = PfcConfig { samples, ..*config };
    let sphere = Sphere {
        centre: [0.0; 3],
        radius: R,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    probability_of_force_closure(
        contacts,
        &ComEstimate::certain([0.0; 3]),
        R,
        Some(&sphere),
        &config,
        &mut rng,
    )
}

#[test]
fn three_fingers_at_120_degrees_are_force_closure_with_high_pfc() {
    let physical = PfcConfig {
        friction_mean: 0.5,
        friction_sd: 0.0,
        ..PfcConfig::physical()
    };
    let eps = nominal_epsilon(&tripod(), &[0.0; 3], R, &physical);
    assert!(eps > 0.05, "epsilon {eps}");
    let high = pfc(&tripod(), &physical, 300, 1);
    let literal = pfc(&tripod(), &PfcConfig::paper_literal(), 300, 1);
    let defaults = pfc(&tripod(), &PfcConfig::physical(), 300, 1);
    println!(
        "tripod, 300 samples: mu 0.5 physical {high:.2}, default {defaults:.2}, paper literal {literal:.2}"
    );
    assert!(high > 0.6, "{high}");
    assert!(
        defaults > 0.9,
        "the default preset scores an ideal grasp near 1: {defaults}"
    );
    assert!(
        literal < 0.4,
        "the literal paper noise makes even an ideal grasp weak: {literal}"
    );
}

/// A model that puts every point where it is but whose normal always points up: the shape
/// model of a face it has only touched along a line (an edge touched many times pins the zero
/// set there, not its orientation).
struct UpEverywhere;

impl Surface for UpEverywhere {
    fn project(&self, p: &[f64; 3]) -> Option<([f64; 3], [f64; 3])> {
        Some((*p, [0.0, 0.0, 1.0]))
    }
}

#[test]
fn the_touched_normal_survives_a_model_whose_normals_are_wrong() {
    let config = PfcConfig {
        samples: 200,
        ..PfcConfig::physical()
    };
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let wrong = probability_of_force_closure(
        &tripod(),
        &ComEstimate::certain([0.0; 3]),
        R,
        Some(&UpEverywhere),
        &config,
        &mut rng,
    );
    let right = pfc(&tripod(), &config, 200, 3);
    assert!(
        wrong > 0.9 && right > 0.9,
        "the model only turns the touched normal as the contact moves, it never replaces it: \
         wrong model {wrong}, sphere {right}"
    );
}

#[test]
fn an_antipodal_pinch_needs_soft_fingers() {
    let pinch = [on_sphere(0.0, 0.0), on_sphere(std::f64::consts::PI, 0.0)];
    let point = PfcConfig {
        torsion_m: 0.0,
        ..PfcConfig::physical()
    };
    assert_eq!(nominal_epsilon(&pinch, &[0.0; 3], R, &point), 0.0);
    let soft = PfcConfig {
        torsion_m: 0.01,
        ..point
    };
    assert!(nominal_epsilon(&pinch, &[0.0; 3], R, &soft) > 0.0);
}

#[test]
fn one_contact_one_face_and_degenerate_sets_score_zero() {
    let cfg = PfcConfig::physical();
    assert_eq!(
        nominal_epsilon(&[on_sphere(0.0, 0.0)], &[0.0; 3], R, &cfg),
        0.0
    );
    // Three contacts on the top face of a box, all pushing down.
    let face: Vec<Contact> = [[0.0, 0.0], [0.02, 0.0], [0.0, 0.02]]
        .iter()
        .map(|&[x, y]| Contact {
            point: [x, y, 0.03],
            normal: [0.0, 0.0, 1.0],
        })
        .collect();
    assert_eq!(nominal_epsilon(&face, &[0.0; 3], R, &cfg), 0.0);
    let repeated = vec![on_sphere(0.3, 0.1); 3];
    assert_eq!(nominal_epsilon(&repeated, &[0.0; 3], R, &cfg), 0.0);
    assert_eq!(
        ferrari_canny(&[[0.0; 6]; 20]),
        0.0,
        "all-zero wrenches do not crash"
    );
    assert_eq!(ferrari_canny(&[]), 0.0);
    assert_eq!(pfc(&[], &cfg, 10, 0), 0.0);
}

/// Epsilon by enumerating every 6-subset as a candidate facet: the six points span a
/// hyperplane a.x = b; it is a facet when all wrenches lie on one side. Independent of qhull.
fn brute_force_epsilon(w: &[[f64; 6]]) -> f64 {
    let n = w.len();
    let mut best = f64::INFINITY;
    let mut idx = [0usize, 1, 2, 3, 4, 5];
    loop {
        let x = SMatrix::<f64, 6, 6>::from_fn(|r, c| w[idx[r]][c]);
        let svd = x.svd(false, true);
        let sv = svd.singular_values;
        let vt = svd.v_t.expect("v_t requested");
        let plane = if sv.min() > 1e-9 * sv.max() {
            // Not through the origin: a.x = 1 for the six points.
            x.lu()
                .solve(&SMatrix::<f64, 6, 1>::repeat(1.0))
                .map(|a| (a, 1.0))
        } else {
            // Through the origin when the six points have rank 5: a is the null vector.
            let mut sorted: Vec<f64> = sv.iter().copied().collect();
            sorted.sort_by(f64::total_cmp);
            let rank5 = sorted[1] > 1e-9 * sv.max();
            let k = sv.imin();
            rank5.then(|| (vt.row(k).transpose(), 0.0))
        };
        if let Some((a, b)) = plane {
            let norm = a.norm();
            let (a, b) = (a / norm, b / norm);
            let side: Vec<f64> = w
                .iter()
                .map(|p| a.iter().zip(p).map(|(u, v)| u * v).sum::<f64>() - b)
                .collect();
            let below = side.iter().all(|&s| s <= 1e-9);
            let above = side.iter().all(|&s| s >= -1e-9);
            if below || above {
                // Signed distance of the origin inside the facet's half-space.
                let d = if below { b } else { -b };
                if d <= 1e-12 {
                    return 0.0;
                }
                best = best.min(d);
            }
        }
        if !continue_next(&mut idx, n) {
            break;
        }
    }
    if best.is_finite() { best } else { 0.0 }
}

/// Advances a sorted 6-combination of 0..n; false when done.
fn continue_next(idx: &mut [usize; 6], n: usize) -> bool {
    let mut i = 5;
    loop {
        if idx[i] < n - 6 + i {
            idx[i] += 1;
            for j in i + 1..6 {
                idx[j] = idx[j - 1] + 1;
            }
            return true;
        }
        if i == 0 {
            return false;
        }
        i -= 1;
    }
}

fn random_grasp(seed: u64) -> Vec<[f64; 6]> {
    use rand::RngExt;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let contacts: Vec<Contact> = (0..3)
        .map(|_| {
            on_sphere(
                rng.random::<f64>() * std::f64::consts::TAU,
                rng.random::<f64>() * 1.2 - 0.6,
            )
        })
        .collect();
    let cone = ConeModel {
        edges: 4,
        torsion_m: 0.0,
    };
    grasp_wrenches(&contacts, &[0.6; 3], &[0.0; 3], R, &cone)
}

#[test]
fn epsilon_agrees_with_an_independent_computation() {
    let mut closed = 0;
    for seed in 0..12 {
        let w = random_grasp(seed);
        let (ours, reference) = (ferrari_canny(&w), brute_force_epsilon(&w));
        assert!(
            (ours - reference).abs() < 1e-6,
            "seed {seed}: qhull {ours} vs brute force {reference}"
        );
        closed += usize::from(reference > 0.0);
    }
    assert!(
        closed >= 3,
        "the sample should hold force-closure grasps too ({closed})"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    #[test]
    fn epsilon_does_not_depend_on_order(seed in 0u64..1000, shuffle in any::<u64>()) {
        let mut w = random_grasp(seed);
        let before = ferrari_canny(&w);
        let mut rng = ChaCha8Rng::seed_from_u64(shuffle);
        use rand::seq::SliceRandom;
        w.shuffle(&mut rng);
        prop_assert!((ferrari_canny(&w) - before).abs() < 1e-9);
    }

    #[test]
    fn pfc_does_not_fall_when_friction_rises(seed in 0u64..1000, mu in 0.2f64..0.9) {
        let contacts = [on_sphere(0.0, 0.2), on_sphere(2.2, -0.1), on_sphere(4.1, 0.0)];
        let low = PfcConfig { friction_mean: mu, ..PfcConfig::physical() };
        let high = PfcConfig { friction_mean: mu + 0.3, ..low };
        prop_assert!(pfc(&contacts, &high, 10, seed) >= pfc(&contacts, &low, 10, seed));
    }
}
