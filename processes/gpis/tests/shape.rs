//! The shape model against known shapes: a sphere seen from one side and then touched on the
//! far side, a cylinder's centre of mass, incremental equal to batch, and bad input.

use glance_gpis::Tangents;
use glance_gpis::{
    Gpis, GpisConfig, GpisError, Kind, Observation, centre_of_mass, checked_cloud, extract,
    surface_distance,
};
use nalgebra::{DMatrix, DVector};
use parry3d::shape::Ball;

const R: f64 = 0.05;

/// A small deterministic generator, so the test data is the same on every run.
struct Lcg(u64);

impl Lcg {
    fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn gauss(&mut self) -> f64 {
        let (u, v) = (self.unit().max(1e-12), self.unit());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// Points on the sphere of radius R whose direction satisfies `keep`, with noise `sd`.
fn sphere_points(
    n: usize,
    sd: f64,
    rng: &mut Lcg,
    keep: impl Fn(&[f64; 3]) -> bool,
) -> Vec<[f64; 3]> {
    let mut out = Vec::new();
    while out.len() < n {
        let d = [rng.gauss(), rng.gauss(), rng.gauss()];
        let norm = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        let u = d.map(|v| v / norm);
        if keep(&u) {
            let r = R + sd * rng.gauss();
            out.push(u.map(|v| v * r));
        }
    }
    out
}

fn sphere_truth() -> parry3d::shape::TriMesh {
    let (v, i) = Ball::new(R as f32).to_trimesh(48, 24);
    parry3d::shape::TriMesh::new(v, i).unwrap()
}

#[test]
fn touching_the_far_side_halves_the_hausdorff_distance_of_a_sphere() {
    let mut rng = Lcg(7);
    // The camera looks along -x: it sees the x > 0 half.
    let near = sphere_points(1500, 0.001, &mut rng, |u| u[0] > 0.0);
    let mut model = Gpis::from_camera(&near, GpisConfig::default()).unwrap();
    let truth = sphere_truth();
    let far_probe: Vec<[f64; 3]> = sphere_points(200, 0.0, &mut rng, |u| u[0] < -0.3);

    // Distance to the truth (mesh must be closed) and summed variance on the far side.
    let measure = |model: &Gpis, when: &str| {
        let mesh = extract(model, 40);
        assert!(mesh.is_closed(), "the mesh {when} is not closed");
        let far_var: f64 = model
            .predict_batch(&far_probe)
            .iter()
            .map(|p| p.variance)
            .sum();
        (surface_distance(&mesh, &truth).unwrap(), far_var)
    };
    let (before, far_var_before) = measure(&model, "of the one-sided model");
    for p in sphere_points(60, 0.0005, &mut rng, |u| u[0] < 0.0) {
        model.add_contact(p).unwrap();
    }
    let (after, far_var_after) = measure(&model, "after touching");
    println!(
        "hausdorff {:.4} -> {:.4} m, Chamfer {:.4} -> {:.4} m, far-side variance {:.3e} -> {:.3e}",
        before.hausdorff,
        after.hausdorff,
        before.chamfer,
        after.chamfer,
        far_var_before,
        far_var_after
    );
    assert!(
        after.hausdorff <= 0.5 * before.hausdorff,
        "{before:?} -> {after:?}"
    );
    assert!(far_var_after < far_var_before);
}

#[test]
fn surface_normals_point_outwards() {
    let mut rng = Lcg(3);
    let all = sphere_points(800, 0.0, &mut rng, |_| true);
    let model = Gpis::from_camera(&all, GpisConfig::default()).unwrap();
    for p in sphere_points(20, 0.0, &mut rng, |_| true) {
        let n = model.normal(&p).unwrap();
        let radial = p.map(|v| v / R);
        let cos = n[0] * radial[0] + n[1] * radial[1] + n[2] * radial[2];
        assert!(
            cos > 0.9,
            "normal {n:?} at {p:?} is {:.1} deg off radial",
            cos.acos().to_degrees()
        );
        assert!(model.mean(&p).abs() < 0.1);
    }
    assert!(model.mean(&[0.0; 3]) < 0.0, "the centre is inside");
}

/// Settings that take a touch's normal as all three slopes.
fn with_normals() -> GpisConfig {
    let mut config = GpisConfig::default();
    config.normals.tactile = true;
    config.normals.along_normal = true;
    config.normals.tangents = Tangents::Both;
    config
}

/// The sphere seen from +x and touched on the far side: every third fingertip in free space,
/// the other touches with their normals (taken in when `config` says so).
fn touched_sphere(rng: &mut Lcg, config: GpisConfig) -> Gpis {
    let near = sphere_points(600, 0.001, rng, |u| u[0] > 0.0);
    let mut model = Gpis::from_camera(&near, config).unwrap();
    for (i, p) in sphere_points(30, 0.0, rng, |u| u[0] < 0.0)
        .into_iter()
        .enumerate()
    {
        if i % 3 == 0 {
            model.add_free_space(p.map(|v| v * 1.15)).unwrap();
        } else {
            model.add_touch(p, Some(p.map(|v| v / R))).unwrap();
        }
    }
    model
}

#[test]
fn incremental_model_equals_a_batch_fit() {
    let mut points_only = GpisConfig::default();
    points_only.normals.tactile = false;
    // 20 touches: no slopes, at most one each (the leaning tangent), three each.
    for (config, most) in [
        (points_only, 0),
        (GpisConfig::default(), 20),
        (with_normals(), 60),
    ] {
        let mut rng = Lcg(11);
        let model = touched_sphere(&mut rng, config);
        let slopes = model
            .observations()
            .iter()
            .filter(|o| o.kind == Kind::Slope)
            .count();
        assert!(slopes <= most && slopes >= most / 2, "{slopes} slopes");
        matches_a_batch_fit(&model, &mut rng);
    }
}

/// The model's predictions equal a dense Cholesky solve over all its observations (values
/// and slopes alike).
fn matches_a_batch_fit(model: &Gpis, rng: &mut Lcg) {
    let obs: &[Observation] = model.observations();
    let n = obs.len();
    let kernel = *model.kernel();
    let noise = model.config().noise;
    let noise_of = |o: &Observation| match o.kind {
        Kind::Slope => o.kind.noise(&noise) * model.slope().powi(2),
        _ => o.kind.noise(&noise),
    };
    let k = DMatrix::from_fn(n, n, |i, j| {
        obs[i].covariance(&kernel, &obs[j]) + if i == j { noise_of(&obs[i]) } else { 0.0 }
    });
    let y = DVector::from_iterator(n, obs.iter().map(|o| o.target));
    let chol = k.cholesky().expect("batch factor");
    let alpha = chol.solve(&y);
    for q in sphere_points(25, 0.01, rng, |_| true) {
        let ks = DVector::from_iterator(n, obs.iter().map(|o| o.covariance_at(&kernel, &q)));
        let mean = ks.dot(&alpha);
        let var = kernel.prior_variance() - ks.dot(&chol.solve(&ks));
        let p = model.predict(&q);
        assert!(
            (p.mean - mean).abs() <= 1e-8 * mean.abs().max(1.0),
            "mean {} vs {}",
            p.mean,
            mean
        );
        assert!(
            (p.variance - var).abs() <= 1e-8 * var.abs().max(kernel.prior_variance()),
            "variance {} vs {}",
            p.variance,
            var
        );
    }
}

/// `model`'s batch predictions at `queries` equal its single ones, the mean within `tolerance`.
fn batch_matches_single(model: &Gpis, queries: &[[f64; 3]], tolerance: f64) {
    for (q, b) in queries.iter().zip(model.predict_batch(queries)) {
        let p = model.predict(q);
        assert!(
            (p.mean - b.mean).abs() < tolerance && (p.variance - b.variance).abs() < 1e-12,
            "{p:?} vs {b:?}"
        );
    }
}

#[test]
fn batch_predictions_equal_single_ones() {
    let mut rng = Lcg(13);
    let model = Gpis::from_camera(
        &sphere_points(700, 0.001, &mut rng, |u| u[1] > 0.0),
        GpisConfig::default(),
    )
    .unwrap();
    batch_matches_single(&model, &sphere_points(300, 0.02, &mut rng, |_| true), 1e-12);
    assert!(model.predict_batch(&[]).is_empty());
    // Slopes among the observations: the blocks follow their basis functions too.
    let model = touched_sphere(&mut rng, with_normals());
    batch_matches_single(&model, &sphere_points(100, 0.02, &mut rng, |_| true), 1e-9);
}

#[test]
fn centre_of_mass_of_a_cylinder_seen_from_both_sides() {
    // The chips can: radius 37.5 mm, height 242 mm, standing on z = 0, axis at (0.1, -0.05).
    let (rad, h, cx, cy) = (0.0375, 0.242, 0.1, -0.05);
    let mut rng = Lcg(5);
    let mut side = |keep: &dyn Fn(f64) -> bool, n: usize| {
        let mut pts = Vec::new();
        while pts.len() < n {
            let a = rng.unit() * std::f64::consts::TAU;
            if keep(a.cos()) {
                pts.push([cx + rad * a.cos(), cy + rad * a.sin(), h * rng.unit()]);
            }
        }
        pts
    };
    let near = side(&|c| c > 0.0, 1200);
    let far = side(&|c| c < 0.0, 80);
    let mut top = Vec::new();
    for i in 0..40 {
        let (a, r) = (i as f64 * 0.7, rad * (i as f64 / 40.0).sqrt());
        top.push([cx + r * a.cos(), cy + r * a.sin(), h]);
    }
    let mut model = Gpis::from_camera(&[near, top].concat(), GpisConfig::default()).unwrap();
    for p in far {
        model.add_contact(p).unwrap();
    }
    let com = centre_of_mass(&model, 24).expect("some cells are inside");
    let truth = [cx, cy, h / 2.0];
    let err = (0..3)
        .map(|a| (com.mean[a] - truth[a]).powi(2))
        .sum::<f64>()
        .sqrt();
    println!(
        "COM {:?}, error {:.4} m, covariance diagonal {:?}",
        com.mean,
        err,
        [0, 1, 2].map(|a| com.covariance[a][a])
    );
    assert!(err < 0.005, "COM {:?} is {err} m from {truth:?}", com.mean);
    assert!((0..3).all(|a| com.covariance[a][a] >= 0.0));
    // The box ends 1 cm below the support and is widened by the can's width, not its height.
    let (scene, config) = (model.scene(), GpisConfig::default());
    assert!(
        (scene.min[2] - (-config.floor_margin_m)).abs() < 1e-3,
        "{scene:?}"
    );
    let margin = cx + rad - scene.max[0];
    assert!(
        margin.abs() > 0.6 * 0.06 && margin.abs() < 0.6 * 0.08,
        "{scene:?}"
    );
}

#[test]
fn nothing_is_inside_below_the_support() {
    // The near half of a tall can seen from +x, as the camera gives it: with a box down to
    // the support the model puts no inside there; deeper boxes grew phantom volume below.
    let (rad, h) = (0.0375, 0.242);
    let mut rng = Lcg(9);
    let mut near = Vec::new();
    while near.len() < 800 {
        let a = (rng.unit() - 0.5) * std::f64::consts::PI;
        near.push([rad * a.cos(), rad * a.sin(), h * rng.unit()]);
    }
    let model = Gpis::from_camera(&near, GpisConfig::default()).unwrap();
    let scene = *model.scene();
    assert!(scene.min[2] >= -0.011, "{scene:?}");
    let com = centre_of_mass(&model, 16).expect("some cells are inside");
    assert!(com.mean[2] > 0.05 && com.mean[2] < h, "COM {:?}", com.mean);
}

#[test]
fn a_stopping_process_gives_up_the_centre_of_mass() {
    let mut rng = Lcg(4);
    let pts = sphere_points(300, 0.0, &mut rng, |_| true);
    let model = Gpis::from_camera(&pts, GpisConfig::default()).unwrap();
    assert_eq!(
        glance_gpis::centre_of_mass_or_stop(&model, 16, || true),
        Err(glance_gpis::Stopped)
    );
    let running = glance_gpis::centre_of_mass_or_stop(&model, 16, || false);
    assert!(matches!(running, Ok(Some(_))), "{running:?}");
}

#[test]
fn bad_input_gets_clear_errors() {
    let cfg = GpisConfig::default();
    assert_eq!(
        Gpis::from_camera(&[], cfg).unwrap_err(),
        GpisError::EmptyCloud
    );
    let same = vec![[0.1, 0.2, 0.3]; 50];
    let e = Gpis::from_camera(&same, cfg).unwrap_err();
    assert_eq!(e, GpisError::Degenerate { count: 50 });
    assert!(e.to_string().contains("zero extent"));
    let e = checked_cloud(&[[0.0, 0.0, 0.0], [f32::NAN, 0.0, 0.0]]).unwrap_err();
    assert!(matches!(e, GpisError::NonFinite { index: 1, .. }), "{e}");
    let e = Gpis::from_camera(&[[0.0, 0.0, 0.0], [0.1, f64::INFINITY, 0.0]], cfg).unwrap_err();
    assert!(e.to_string().contains("point 1"), "{e}");

    let small = GpisConfig {
        capacity: 120,
        ..cfg
    };
    let mut rng = Lcg(1);
    let pts = sphere_points(500, 0.0, &mut rng, |_| true);
    // A capacity that cannot hold the cloud's budget is refused with the settings.
    let e = Gpis::from_camera(&pts, small).unwrap_err();
    assert!(
        matches!(
            e,
            GpisError::Config {
                field: "capacity",
                ..
            }
        ),
        "{e}"
    );

    let mut model = Gpis::from_camera(&pts, cfg).unwrap();
    let n = model.len();
    let e = model.add_contact([5.0, 0.0, 0.0]).unwrap_err();
    assert!(e.to_string().contains("outside the scene box"), "{e}");
    let e = model.add_contact([f64::NAN, 0.0, 0.0]).unwrap_err();
    assert!(matches!(e, GpisError::NonFinite { .. }), "{e}");
    assert_eq!(
        model.len(),
        n,
        "refused observations leave the model unchanged"
    );
    assert!(model.predict(&[0.0; 3]).mean.is_finite());
    let e = Gpis::from_camera(
        &pts,
        GpisConfig {
            voxel_budget: 0,
            ..cfg
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("voxel_budget"), "{e}");
    assert_eq!(Kind::FreeSpace.target(), 1.0);
}

#[test]
fn a_touch_beyond_the_scene_box_grows_the_box_and_counts() {
    // The seen face of a slab 10 cm deep: the box the cloud sets stops 3 cm behind the face,
    // 7 cm short of the far side.
    let face: Vec<[f64; 3]> = (0..200)
        .map(|i| {
            [
                0.05,
                -0.02 + 0.04 * (i % 10) as f64 / 9.0,
                0.2 * (i / 10) as f64 / 19.0,
            ]
        })
        .collect();
    let mut model = Gpis::from_camera(&face, GpisConfig::default()).unwrap();
    let far = [-0.05, 0.0, 0.1];
    assert!(!model.scene().contains(&far));
    let (n, anchors) = (model.len(), boundary_count(&model));
    assert!(
        model.add_free_space([-0.2, 0.0, 0.1]).is_err(),
        "a fingertip beyond the box is no news and grows nothing"
    );
    assert!(
        model.add_contact_growing(far, None).unwrap(),
        "the box grew"
    );
    assert!(model.scene().contains(&far));
    assert!(model.scene().min[0] <= -0.05 - GpisConfig::default().margin_min_m + 1e-12);
    assert_eq!(model.len(), n + 1, "the touch is in, nothing else was lost");
    assert_eq!(
        boundary_count(&model),
        anchors,
        "the anchors moved to the new faces"
    );
    assert!(
        model.mean(&far).abs() < 0.05,
        "on the surface: {}",
        model.mean(&far)
    );
    assert!(
        model.mean(&face[95]).abs() < 0.05,
        "the seen face stays on the surface"
    );
    // A touch inside the grown box is taken without growing it again.
    assert!(
        !model
            .add_contact_growing([-0.05, 0.01, 0.12], None)
            .unwrap()
    );
    assert_eq!(model.len(), n + 2);
}

fn boundary_count(model: &Gpis) -> usize {
    model
        .observations()
        .iter()
        .filter(|o| o.kind == Kind::Boundary)
        .count()
}
