//! A touch's normal in the shape model: a box seen from one corner and touched on its hidden
//! faces comes out closer to the truth with the touches' normals than with their points alone,
//! and the model's surface at a touch turns to the touched normal.

use glance_gpis::{Gpis, GpisConfig, Plane, Scan, extract, surface_distance};
use parry3d::math::Vector;
use parry3d::shape::Cuboid;

/// The box: 6 x 8 x 10 cm, standing on the table (z = 0) at the origin.
const HALF: [f64; 3] = [0.03, 0.04, 0.05];

fn centre() -> [f64; 3] {
    [0.0, 0.0, HALF[2]]
}

/// A grid of points on the face of the box whose outward normal is `axis` with `sign`.
fn face(axis: usize, sign: f64, per_edge: usize) -> Vec<[f64; 3]> {
    let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut out = Vec::new();
    for i in 0..per_edge {
        for j in 0..per_edge {
            let s = (i as f64 + 0.5) / per_edge as f64 * 2.0 - 1.0;
            let t = (j as f64 + 0.5) / per_edge as f64 * 2.0 - 1.0;
            let mut p = centre();
            p[axis] += sign * HALF[axis];
            p[u] += s * HALF[u];
            p[v] += t * HALF[v];
            out.push(p);
        }
    }
    out
}

fn axis_normal(axis: usize, sign: f64) -> [f64; 3] {
    let mut n = [0.0; 3];
    n[axis] = sign;
    n
}

/// The model of the box seen on its +x, +y and top faces, then touched on the hidden -x and
/// -y faces (three by three each), with the touches' normals when `config` takes them.
fn touched_box(config: GpisConfig) -> Gpis {
    let seen = [face(0, 1.0, 20), face(1, 1.0, 20), face(2, 1.0, 20)].concat();
    let scan = Scan {
        object: &seen,
        support: Plane::new([0.0, 0.0, 1.0, 0.0]),
        camera: None,
    };
    let mut model = Gpis::from_scan(&scan, config).unwrap();
    for (axis, sign) in [(0, -1.0), (1, -1.0)] {
        for p in face(axis, sign, 3) {
            model.add_touch(p, Some(axis_normal(axis, sign))).unwrap();
        }
    }
    model
}

fn without_normals() -> GpisConfig {
    let mut config = GpisConfig::default();
    config.normals.tactile = false;
    config
}

#[test]
fn the_touches_normals_bring_a_box_closer_to_the_truth() {
    let half = Vector::new(HALF[0] as f32, HALF[1] as f32, HALF[2] as f32);
    let (mut vertices, indices) = Cuboid::new(half).to_trimesh();
    for v in &mut vertices {
        v.z += HALF[2] as f32;
    }
    let truth = parry3d::shape::TriMesh::new(vertices, indices).unwrap();
    let measure = |config| surface_distance(&extract(&touched_box(config), 40), &truth).unwrap();
    let (points, normals) = (measure(without_normals()), measure(GpisConfig::default()));
    println!("points only {points:?}\nwith normals {normals:?}");
    assert!(
        normals.chamfer < points.chamfer && normals.fscore[1] > points.fscore[1],
        "points only {points:?}, with normals {normals:?}"
    );
}

#[test]
fn the_model_turns_to_a_touched_normal() {
    let angle_at = |model: &Gpis, p: &[f64; 3], n: &[f64; 3]| {
        let m = model.normal(p).unwrap();
        (m[0] * n[0] + m[1] * n[1] + m[2] * n[2])
            .acos()
            .to_degrees()
    };
    let (points, normals) = (
        touched_box(without_normals()),
        touched_box(GpisConfig::default()),
    );
    let (mut without, mut with) = (0.0, 0.0);
    for (axis, sign) in [(0, -1.0), (1, -1.0)] {
        let n = axis_normal(axis, sign);
        for p in face(axis, sign, 3) {
            let (a, b) = (angle_at(&points, &p, &n), angle_at(&normals, &p, &n));
            assert!(b <= a, "at {p:?}: {a:.1} deg without, {b:.1} with");
            (without, with) = (without + a / 18.0, with + b / 18.0);
        }
    }
    assert!(
        with < 0.5 * without,
        "mean {without:.1} deg without, {with:.1} with"
    );
}
