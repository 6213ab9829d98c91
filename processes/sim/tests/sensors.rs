//! The camera sees the near side of the object within its noise, and the same seed gives the
//! same clouds, frames and contacts.

mod common;

use common::{block_grasp, block_world, extractor, world};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use shared_types::TactileFrame;

/// Distance from `p` to the surface of the chips can (radius 37.5 mm, 242 mm tall).
fn can_distance(p: [f32; 3]) -> f64 {
    let (r, h) = (0.0375, 0.242);
    let rho = f64::from(p[0]).hypot(f64::from(p[1]));
    let z = f64::from(p[2]);
    if rho <= r && (0.0..=h).contains(&z) {
        (r - rho).min(h - z).min(z)
    } else {
        let (dr, dz) = ((rho - r).max(0.0), (z - h).max(-z).max(0.0));
        dr.hypot(dz)
    }
}

#[test]
fn the_camera_sees_the_table_too_unless_told_to_keep_the_object_alone() {
    let mut world = world("chips_can", 3);
    let (scene, _) = world.capture();
    let sd = world.config.camera.noise_sd;
    let on_table = |p: &&[f32; 3]| p[2].abs() <= 4.0 * sd && can_distance(**p) > 0.01;
    let table = scene.iter().filter(on_table).count();
    assert!(
        table > 5000,
        "{table} of {} points on the table",
        scene.len()
    );
    assert!(
        scene
            .iter()
            .all(|p| on_table(&p) || can_distance(*p) < 0.01),
        "every point is the table's or the can's"
    );
    world.config.camera.keep = glance_sim::config::CameraKeep::Object;
    let (object, _) = world.capture();
    assert!(object.iter().all(|p| can_distance(*p) < 0.01));
    // The same rays less the table's (the table's within 1 cm of the can counted as the can's).
    let rest = scene.len() - table;
    assert!(
        object.len() <= rest && object.len() * 10 >= rest * 9,
        "{} of {rest}",
        object.len()
    );
}

#[test]
fn the_camera_cloud_lies_on_the_near_side_of_the_can_within_the_noise() {
    let mut world = world("chips_can", 3);
    world.config.camera.keep = glance_sim::config::CameraKeep::Object;
    let sd = f64::from(world.config.camera.noise_sd);
    let camera = Vector3::from(world.config.camera.position.map(f64::from));
    let (points, _) = world.capture();
    assert!(points.len() > 300, "{} points", points.len());
    let rms =
        (points.iter().map(|&p| can_distance(p).powi(2)).sum::<f64>() / points.len() as f64).sqrt();
    println!(
        "{} points, RMS residual {:.2} mm (noise {:.2} mm)",
        points.len(),
        rms * 1e3,
        sd * 1e3
    );
    assert!(
        rms <= sd * 1.1 && rms >= sd * 0.3,
        "RMS {rms} vs noise {sd}"
    );
    for p in points.iter().filter(|p| p[2] < 0.235) {
        let radial = Vector3::new(f64::from(p[0]), f64::from(p[1]), 0.0);
        let to_camera = camera - Vector3::from(p.map(f64::from));
        assert!(radial.dot(&to_camera) > 0.0, "{p:?} is on the far side");
    }
}

fn run(seed: u64) -> (Vec<[f32; 3]>, Vec<TactileFrame>, glance_sim::CloseOutcome) {
    let mut world = block_world(seed);
    let (cloud, _) = world.capture();
    let ex = extractor();
    let mut frames = Vec::new();
    let mut answer = common::answer_with(&ex);
    let mut reflex = |f: &TactileFrame| {
        frames.push(*f);
        answer(f)
    };
    let (wrist, q) = block_grasp();
    let mut frame: Box<TactileFrame> = bytemuck::zeroed_box();
    let out = world
        .close_guarded(&wrist, &q, &mut frame, &mut reflex)
        .expect("feasible");
    (cloud, frames, out)
}

#[test]
fn the_same_seed_gives_the_same_clouds_frames_and_contacts() {
    let (cloud_a, frames_a, out_a) = run(11);
    let (cloud_b, frames_b, out_b) = run(11);
    assert_eq!(cloud_a, cloud_b);
    assert_eq!(out_a, out_b);
    assert_eq!(frames_a.len(), frames_b.len());
    for (a, b) in frames_a.iter().zip(&frames_b) {
        assert_eq!(bytemuck::bytes_of(a), bytemuck::bytes_of(b));
    }
    assert!(out_a.first_contact.iter().all(Option::is_some), "{out_a:?}");
    let (cloud_c, _, _) = run(12);
    assert_ne!(cloud_a, cloud_c, "another seed draws other noise");
}

#[test]
fn a_palm_inside_the_table_or_object_is_refused_with_the_reason() {
    let mut world = block_world(1);
    let down = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
    let mut frame: Box<TactileFrame> = bytemuck::zeroed_box();
    let mut reflex = |_: &TactileFrame| None;
    let cases = [
        (
            Isometry3::from_parts(Translation3::new(0.3, 0.3, 0.0), UnitQuaternion::identity()),
            "table",
        ),
        (
            Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.15), down),
            "object",
        ),
    ];
    for (wrist, what) in cases {
        let err = world
            .close_guarded(&wrist, &[0.0; 7], &mut frame, &mut reflex)
            .expect_err("refused");
        assert!(
            err.reason.contains("palm") && err.reason.contains(what),
            "{}",
            err.reason
        );
    }
}

#[test]
fn an_obj_mesh_from_the_config_becomes_the_trials_object_standing_at_the_origin() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("can.obj");
    let can = glance_sim::ObjectModel::builtin("chips_can").unwrap();
    // The file's coordinates put the can off the origin and above the table, as scans do.
    let mut obj = String::new();
    for v in &can.mesh.vertices {
        obj += &format!("v {} {} {}\n", v.x + 0.3, v.y - 0.1, v.z + 0.05);
    }
    for t in &can.mesh.triangles {
        obj += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    std::fs::write(&path, obj).unwrap();
    let mut config = glance_sim::SimConfig::default();
    let mesh = |pose| glance_sim::config::MeshObject {
        mesh: path.clone(),
        mass_kg: 0.2,
        pose,
    };
    config.objects.insert("my_can".into(), mesh(None));
    let placed = glance_sim::ObjectModel::named("my_can", &config).unwrap();
    let (lo, hi) = placed.mesh.bounds();
    assert!(lo.z.abs() < 1e-6 && (lo.x + hi.x).abs() < 1e-6 && (lo.y + hi.y).abs() < 1e-6);
    let pose = glance_sim::config::Placement {
        position: [-0.3, 0.1, -0.05],
        rpy_deg: [0.0; 3],
    };
    config.objects.insert("posed".into(), mesh(Some(pose)));
    let posed = glance_sim::ObjectModel::named("posed", &config).unwrap();
    let (lo, hi) = posed.mesh.bounds();
    assert!(lo.z.abs() < 1e-6 && (hi.z - 0.242).abs() < 1e-5 && (hi.x - 0.0375).abs() < 1e-5);
    let hand = glance_kinematics::HandModel::sdh2().unwrap();
    let mut driver = glance_sim::driver::Driver::new(config, hand);
    let (points, _) = driver.start_trial("my_can", 1, 1).unwrap();
    assert!(points.len() > 300, "{} points", points.len());
    let err = driver.start_trial("teapot", 1, 1).unwrap_err().to_string();
    assert!(
        err.contains("teapot") && err.contains("[objects.teapot]"),
        "{err}"
    );
}
