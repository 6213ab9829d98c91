//! Probability of force closure: the share of N_S perturbed copies of a grasp whose
//! Ferrari-Canny epsilon exceeds a threshold. Normals, contact points, friction and the centre
//! of mass are drawn from Gaussians around their estimates.

use rand::{Rng, RngExt};
use rand_distr::StandardNormal;

use crate::load::LoadConfig;
use crate::quality::{HullView, ferrari_canny, hull_view};
use crate::surface::Surface;
use crate::wrench::{ConeModel, Contact, grasp_wrenches, tangents};

/// How perturbations are applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NoiseModel {
    /// Contact moved along the surface (sampled, then projected onto the model), its measured
    /// normal turned as the model's normal turns between the two points, then tilted by an
    /// angle about a random tangent axis.
    Physical,
    /// The paper read literally: Gaussian noise added to contact coordinates and to normal
    /// components (then renormalised), no surface.
    Literal,
}

/// PFC settings, each with its unit (left out: the `physical` value).
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PfcConfig {
    /// How contacts, normals and friction are perturbed.
    pub model: NoiseModel,
    /// N_S.
    pub samples: usize,
    /// A sample counts as force closure when epsilon exceeds this (delta).
    pub epsilon_threshold: f64,
    /// Mean finger-object friction (the simulator's), dimensionless.
    pub friction_mean: f64,
    /// Its standard deviation.
    pub friction_sd: f64,
    /// Physical: tilt angle sd, radians. Literal: sd of each normal component.
    pub normal_sd: f64,
    /// Contact position sd, metres.
    pub contact_sd_m: f64,
    /// Friction cone edges.
    pub cone_edges: usize,
    /// Soft-finger torsion (friction x patch radius), metres; 0: point contacts.
    pub torsion_m: f64,
    /// The load a sample must also carry to count (off with `mass_kg = 0`: the paper's PFC).
    pub load: LoadConfig,
}

impl PfcConfig {
    /// Defaults that score an ideal grasp near 1: contact sd 5 mm, normal tilt sd 0.1 rad,
    /// friction 1.0 +- 0.1 and soft fingers with 5 mm of torsion, as the simulator applies.
    pub const fn physical() -> Self {
        Self {
            model: NoiseModel::Physical,
            samples: 10,
            epsilon_threshold: 0.01,
            friction_mean: 1.0,
            friction_sd: 0.1,
            normal_sd: 0.1,
            contact_sd_m: 0.005,
            cone_edges: 8,
            torsion_m: 0.005,
            load: LoadConfig::off(),
        }
    }

    /// The paper's values read literally: sigma_n^2 = pi/8, sigma_c^2 = 0.0025 (m^2),
    /// sigma_mu^2 = 0.125.
    pub fn paper_literal() -> Self {
        Self {
            model: NoiseModel::Literal,
            friction_mean: 0.5,
            friction_sd: 0.125f64.sqrt(),
            normal_sd: (std::f64::consts::PI / 8.0).sqrt(),
            contact_sd_m: 0.0025f64.sqrt(),
            torsion_m: 0.0,
            ..Self::physical()
        }
    }

    /// The friction cone of the wrench space.
    pub fn cone(&self) -> ConeModel {
        ConeModel {
            edges: self.cone_edges,
            torsion_m: self.torsion_m,
        }
    }
}

impl Default for PfcConfig {
    fn default() -> Self {
        Self::physical()
    }
}

/// The centre-of-mass estimate: mean and covariance (m, m^2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ComEstimate {
    /// Mean, metres.
    pub mean: [f64; 3],
    /// Covariance, m^2.
    pub covariance: [[f64; 3]; 3],
}

impl ComEstimate {
    /// A centre of mass known exactly.
    pub fn certain(mean: [f64; 3]) -> Self {
        Self {
            mean,
            covariance: [[0.0; 3]; 3],
        }
    }

    /// A draw from N(mean, covariance) (Cholesky of the 3x3; a non-positive-definite
    /// covariance falls back to its clamped diagonal).
    fn sample(&self, rng: &mut impl Rng) -> [f64; 3] {
        let c = nalgebra::Matrix3::from_fn(|r, s| self.covariance[r][s]);
        let z = nalgebra::Vector3::from_fn(|_, _| rng.sample::<f64, _>(StandardNormal));
        let d = match c.cholesky() {
            Some(l) => l.l() * z,
            None => nalgebra::Vector3::new(
                c[(0, 0)].max(0.0).sqrt() * z[0],
                c[(1, 1)].max(0.0).sqrt() * z[1],
                c[(2, 2)].max(0.0).sqrt() * z[2],
            ),
        };
        [
            self.mean[0] + d[0],
            self.mean[1] + d[1],
            self.mean[2] + d[2],
        ]
    }
}

fn rotate(v: &[f64; 3], axis: &[f64; 3], angle: f64) -> [f64; 3] {
    // Rodrigues, with axis perpendicular to v.
    let (s, c) = angle.sin_cos();
    let k = axis;
    let cross = [
        k[1] * v[2] - k[2] * v[1],
        k[2] * v[0] - k[0] * v[2],
        k[0] * v[1] - k[1] * v[0],
    ];
    [0, 1, 2].map(|i| v[i] * c + cross[i] * s)
}

fn normalise(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n > 1e-12 { v.map(|x| x / n) } else { v }
}

/// `v` turned by the rotation that takes unit `from` onto unit `to` (unchanged when they are
/// opposite, where that rotation has no unique axis).
fn transport(v: &[f64; 3], from: &[f64; 3], to: &[f64; 3]) -> [f64; 3] {
    let (from, to) = (nalgebra::Vector3::from(*from), nalgebra::Vector3::from(*to));
    match nalgebra::UnitQuaternion::rotation_between(&from, &to) {
        Some(r) => (r * nalgebra::Vector3::from(*v)).into(),
        None => *v,
    }
}

/// The model's normal at each contact, where the contact projects onto the model.
fn model_normals(contacts: &[Contact], surface: Option<&dyn Surface>) -> Vec<Option<[f64; 3]>> {
    contacts
        .iter()
        .map(|c| surface.and_then(|s| s.project(&c.point)).map(|(_, n)| n))
        .collect()
}

/// One perturbed copy of the contacts and their frictions. `anchors` are the model's normals
/// at the contacts themselves ([`model_normals`]).
fn perturb(
    contacts: &[Contact],
    anchors: &[Option<[f64; 3]>],
    config: &PfcConfig,
    surface: Option<&dyn Surface>,
    rng: &mut impl Rng,
) -> (Vec<Contact>, Vec<f64>) {
    let mut out = Vec::with_capacity(contacts.len());
    let mut friction = Vec::with_capacity(contacts.len());
    for (c, anchor) in contacts.iter().zip(anchors) {
        // Draw every variate whatever the model uses, so the draws do not depend on the values.
        let dp = [
            rng.sample::<f64, _>(StandardNormal),
            rng.sample::<f64, _>(StandardNormal),
            rng.sample::<f64, _>(StandardNormal),
        ]
        .map(|z| z * config.contact_sd_m);
        let dn = [
            rng.sample::<f64, _>(StandardNormal),
            rng.sample::<f64, _>(StandardNormal),
            rng.sample::<f64, _>(StandardNormal),
        ];
        let axis_angle = rng.random::<f64>() * std::f64::consts::TAU;
        let mu = (config.friction_mean + config.friction_sd * rng.sample::<f64, _>(StandardNormal))
            .max(0.0);
        friction.push(mu);
        let moved = [c.point[0] + dp[0], c.point[1] + dp[1], c.point[2] + dp[2]];
        let contact = match config.model {
            NoiseModel::Literal => Contact {
                point: moved,
                normal: normalise([0, 1, 2].map(|i| c.normal[i] + config.normal_sd * dn[i])),
            },
            NoiseModel::Physical => {
                // The touch measured the normal; the model's own normal can be far off where
                // its zero set is poorly pinned (touches along an edge pin a line, not its
                // orientation), so the model only says how the normal turns as the contact
                // moves.
                let (point, normal) = match (surface.and_then(|s| s.project(&moved)), anchor) {
                    (Some((point, there)), Some(here)) => {
                        (point, transport(&c.normal, here, &there))
                    }
                    (Some((point, _)), None) => (point, c.normal),
                    (None, _) => (moved, c.normal),
                };
                let (t1, t2) = tangents(&normal);
                let (sa, ca) = axis_angle.sin_cos();
                let axis = [0, 1, 2].map(|i| ca * t1[i] + sa * t2[i]);
                Contact {
                    point,
                    normal: normalise(rotate(&normal, &axis, config.normal_sd * dn[0])),
                }
            }
        };
        out.push(contact);
    }
    (out, friction)
}

/// Tolerance of a [`Reference`]'s decisions, relative to the wrenches' scale: far above
/// qhull's joggle (~1e-11), so a sample it decides is one qhull would decide the same way.
const DECIDED: f64 = 1e-9;

/// Reference facets whose normals are tried as witnesses that a sample is not force closure:
/// the ones nearest the origin (of some 900 for three contacts; all of them settle a few more
/// samples near the threshold than 64 do, for twice the work).
const WITNESSES: usize = 64;

/// The hull of the unperturbed grasp, which settles most perturbed copies without a hull of
/// their own, by two exact bounds on a sample's epsilon:
/// - from below: every unit direction u lies in the normal cone of some reference vertex j,
///   a non-negative mix of the normals n_F of the facets F at j, and the sample's support
///   h(u) >= u.w_j >= min over those F of n_F.w_j when all of these are positive (the norm of
///   a mix of unit normals is at most the sum of its weights). So epsilon >= the least n_F.w_j
///   over every facet F and vertex j of it, with w_j the sample's wrench of that index;
/// - from above: epsilon is at most the sample's support along any unit direction, such as a
///   reference facet's normal.
struct Reference {
    view: Option<HullView>,
}

impl Reference {
    fn new(wrenches: &[[f64; 6]]) -> Self {
        Self {
            view: hull_view(wrenches),
        }
    }

    /// Whether `sample`'s epsilon exceeds `threshold`, when the bounds tell; None when only
    /// its own hull can.
    fn decide(&self, sample: &[[f64; 6]], threshold: f64) -> Option<bool> {
        let view = self.view.as_ref()?;
        let scale = sample.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
        let margin = DECIDED * scale.max(1.0);
        let along = |n: &[f64; 6], w: &[f64; 6]| n.iter().zip(w).map(|(a, b)| a * b).sum::<f64>();
        let mut below = f64::INFINITY;
        for facet in &view.facets {
            for &j in &facet.vertices {
                below = below.min(along(&facet.normal, sample.get(j)?));
            }
        }
        if below > threshold + margin {
            return Some(true);
        }
        let support = |n: &[f64; 6]| {
            sample
                .iter()
                .map(|w| along(n, w))
                .fold(f64::NEG_INFINITY, f64::max)
        };
        view.facets
            .iter()
            .take(WITNESSES)
            .any(|f| support(&f.normal) < threshold - margin)
            .then_some(false)
    }
}

/// PFC of `contacts` with torques scaled by `length` (the object's largest radius, m).
pub fn probability_of_force_closure(
    contacts: &[Contact],
    com: &ComEstimate,
    length: f64,
    surface: Option<&dyn Surface>,
    config: &PfcConfig,
    rng: &mut impl Rng,
) -> f64 {
    if contacts.is_empty() || config.samples == 0 {
        return 0.0;
    }
    let cone = config.cone();
    let anchors = match config.model {
        NoiseModel::Physical => model_normals(contacts, surface),
        NoiseModel::Literal => vec![None; contacts.len()],
    };
    let threshold = config.epsilon_threshold;
    let friction = vec![config.friction_mean; contacts.len()];
    let reference = Reference::new(&grasp_wrenches(
        contacts, &friction, &com.mean, length, &cone,
    ));
    // Draw every sample first (one RNG, fixed order: deterministic); the reference settles
    // most, and the rest get their own hulls on all cores (each thread builds its own: Qh is
    // not Send). Either way a sample's verdict is its hull's, so the count does not depend on
    // which settled it. A sample in force closure then counts when it also carries the load.
    let tasks = config.load.tasks();
    let mut verdicts = vec![false; config.samples];
    // The perturbed grasps the load check needs (none kept without a load).
    let mut drawn = Vec::with_capacity(if tasks.is_empty() { 0 } else { config.samples });
    let mut undecided = Vec::new();
    for (k, verdict) in verdicts.iter_mut().enumerate() {
        let (sampled, friction) = perturb(contacts, &anchors, config, surface, rng);
        let centre = com.sample(rng);
        let wrenches = grasp_wrenches(&sampled, &friction, &centre, length, &cone);
        match reference.decide(&wrenches, threshold) {
            Some(decided) => *verdict = decided,
            None => undecided.push((k, wrenches)),
        }
        if !tasks.is_empty() {
            drawn.push((sampled, friction, centre));
        }
    }
    if !undecided.is_empty() {
        let threads = std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(undecided.len());
        let chunk = undecided.len().div_ceil(threads);
        let settled: Vec<(usize, bool)> = std::thread::scope(|scope| {
            let handles: Vec<_> = undecided
                .chunks(chunk)
                .map(|sets| {
                    scope.spawn(move || {
                        sets.iter()
                            .map(|(k, w)| (*k, ferrari_canny(w) > threshold))
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            handles
                .into_iter()
                .flat_map(|h| h.join().expect("a hull thread never panics"))
                .collect()
        });
        for (k, verdict) in settled {
            verdicts[k] = verdict;
        }
    }
    let closed = if tasks.is_empty() {
        verdicts.iter().filter(|&&closure| closure).count()
    } else {
        verdicts
            .iter()
            .zip(&drawn)
            .filter(|(closure, (sampled, friction, centre))| {
                **closure
                    && config.load.least_margin(
                        &tasks,
                        sampled,
                        friction,
                        config.torsion_m,
                        centre,
                        1.0,
                    ) >= 1.0
            })
            .count()
    };
    closed as f64 / config.samples as f64
}

/// Epsilon of the unperturbed grasp with the mean friction.
pub fn nominal_epsilon(
    contacts: &[Contact],
    com: &[f64; 3],
    length: f64,
    config: &PfcConfig,
) -> f64 {
    let friction = vec![config.friction_mean; contacts.len()];
    ferrari_canny(&grasp_wrenches(
        contacts,
        &friction,
        com,
        length,
        &config.cone(),
    ))
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::surface::Sphere;

    /// Three contacts on a 5 cm sphere's equator, spread by `spread` radians from 120 degrees
    /// apart: 0 is a sound grasp, larger ones slide towards losing closure.
    fn grasp(spread: f64) -> Vec<Contact> {
        (0..3)
            .map(|k| {
                let a = k as f64 * (std::f64::consts::TAU / 3.0 - spread);
                let n = [a.cos(), a.sin(), 0.0];
                Contact {
                    point: n.map(|v| v * 0.05),
                    normal: n,
                }
            })
            .collect()
    }

    #[test]
    fn what_the_reference_settles_its_hull_would_settle_the_same_way() {
        let sphere = Sphere {
            centre: [0.0; 3],
            radius: 0.05,
        };
        let config = PfcConfig::physical();
        let com = ComEstimate::certain([0.0; 3]);
        for spread in [0.0, 0.6, 0.9, 1.2, 1.6, 2.0] {
            let (mut settled, mut total) = (0, 0);
            let contacts = grasp(spread);
            let anchors = model_normals(&contacts, Some(&sphere));
            let friction = vec![config.friction_mean; 3];
            let cone = config.cone();
            let reference = Reference::new(&grasp_wrenches(
                &contacts, &friction, &com.mean, 0.05, &cone,
            ));
            let mut rng = ChaCha8Rng::seed_from_u64(9);
            for _ in 0..60 {
                let (sampled, friction) =
                    perturb(&contacts, &anchors, &config, Some(&sphere), &mut rng);
                let w = grasp_wrenches(&sampled, &friction, &com.mean, 0.05, &cone);
                total += 1;
                if let Some(verdict) = reference.decide(&w, config.epsilon_threshold) {
                    settled += 1;
                    assert_eq!(verdict, ferrari_canny(&w) > config.epsilon_threshold);
                }
            }
            // Sound grasps and hopeless ones are mostly settled; those near the threshold
            // need their hulls.
            if spread <= 0.6 || spread >= 1.6 {
                assert!(settled * 4 > total * 3, "{spread}: {settled} of {total}");
            }
        }
    }

    #[test]
    fn a_sample_counts_only_when_it_carries_the_load_and_no_load_changes_no_draw() {
        let sphere = Sphere {
            centre: [0.0; 3],
            radius: 0.05,
        };
        let com = ComEstimate::certain([0.0; 3]);
        let pfc = |mass_kg: f64| {
            let mut config = PfcConfig::physical();
            config.samples = 40;
            config.load.mass_kg = mass_kg;
            let mut rng = ChaCha8Rng::seed_from_u64(3);
            probability_of_force_closure(&grasp(0.0), &com, 0.05, Some(&sphere), &config, &mut rng)
        };
        let closure = pfc(0.0);
        assert!(closure > 0.9, "{closure}");
        // Three 17 N fingers at friction 1 on the equator carry a 0.5 kg ball, not a 10 kg one.
        assert_eq!(pfc(0.5), closure);
        assert_eq!(pfc(10.0), 0.0);
    }
}
