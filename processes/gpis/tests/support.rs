//! What the robot knows of the world reaches the model: the camera's raw cloud holds the
//! table, the model finds it, segments the object, never takes a touch of the table for a
//! touch of the object, and holds no surface below it.

use bytemuck::Zeroable;
use glance_gpis::trial_log::{Entry, TrialLog};
use glance_gpis::{CameraView, GpisConfig, SupportMode, Tracker, extract, surface_distance};
use parry3d::shape::Ball;
use shared_types::{HandState, HandStatus, Method, Phase, TrialControl};

const R: f64 = 0.048;
const CENTRE: [f64; 3] = [0.0, 0.0, R];

fn view() -> CameraView {
    let (eye, target) = ([0.55, 0.0, 0.35], [0.0, 0.0, 0.1]);
    let d: [f64; 3] = [0, 1, 2].map(|a| target[a] - eye[a]);
    let n = d.iter().map(|x| x * x).sum::<f64>().sqrt();
    CameraView {
        eye,
        forward: d.map(|x| x / n),
    }
}

/// Where a ray from `o` along unit `d` first meets the ball resting on the table.
fn ball(o: [f64; 3], d: [f64; 3]) -> Option<f64> {
    let o: [f64; 3] = [0, 1, 2].map(|k| o[k] - CENTRE[k]);
    let b = (0..3).map(|k| o[k] * d[k]).sum::<f64>();
    let c = o.iter().map(|x| x * x).sum::<f64>() - R * R;
    (b * b - c >= 0.0).then(|| -b - (b * b - c).sqrt())
}

/// Where a ray first meets a 80 x 80 x 120 mm box standing on the table (slabs).
fn block(o: [f64; 3], d: [f64; 3]) -> Option<f64> {
    let (lo, hi) = ([-0.04, -0.04, 0.0], [0.04, 0.04, 0.12]);
    let (mut near, mut far) = (f64::NEG_INFINITY, f64::INFINITY);
    for k in 0..3 {
        let (a, b) = ((lo[k] - o[k]) / d[k], (hi[k] - o[k]) / d[k]);
        near = near.max(a.min(b));
        far = far.min(a.max(b));
    }
    (near <= far && near > 0.0).then_some(near)
}

/// An object resting on a table as a 120 x 90 depth image sees it: every ray to its first
/// hit, the object's (`hit`) or the table's (within 1.5 m), with 2 mm of depth noise.
fn raw_cloud(hit: fn([f64; 3], [f64; 3]) -> Option<f64>) -> Vec<[f32; 3]> {
    let v = view();
    let right = [0.0, 1.0, 0.0];
    let up = [
        -v.forward[2] * v.forward[0],
        -v.forward[2] * v.forward[1],
        1.0 - v.forward[2] * v.forward[2],
    ];
    let un = up.iter().map(|x| x * x).sum::<f64>().sqrt();
    let up = up.map(|x| x / un);
    let mut state = 7u64;
    let mut noise = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.007
    };
    let mut out = Vec::new();
    for i in 0..120 {
        for j in 0..90 {
            let (a, b) = (
                (f64::from(i) - 59.5) * 0.0068,
                (f64::from(j) - 44.5) * 0.0068,
            );
            let d: [f64; 3] = [0, 1, 2].map(|k| v.forward[k] + a * right[k] + b * up[k]);
            let n = d.iter().map(|x| x * x).sum::<f64>().sqrt();
            let d = d.map(|x| x / n);
            let table = (d[2] < 0.0).then(|| -v.eye[2] / d[2]);
            let t = match (hit(v.eye, d), table) {
                (Some(s), _) => s,
                (None, Some(t)) if t < 1.5 => t,
                _ => continue,
            };
            let t = t + noise();
            out.push([0, 1, 2].map(|k| (v.eye[k] + d[k] * t) as f32));
        }
    }
    out
}

fn control() -> TrialControl {
    let mut c = TrialControl::zeroed();
    c.header.trial = 1;
    c.phase = Phase::Start.as_u32();
    c.method = Method::Bo.as_u32();
    c
}

/// The thumb touches the ball's far side; finger 1 either presses the table 12 cm beside the
/// ball or closes on nothing with its tip at the same place; finger 3 closes on nothing.
fn attempt(finger_1_on_table: bool) -> HandState {
    let mut s = HandState::zeroed();
    s.header.trial = 1;
    s.header.attempt = 1;
    s.status = HandStatus::Done.as_u32();
    s.contacts_seq = 1;
    let f = &mut s.contacts;
    f[0].valid = 1;
    f[0].point = [-R, 0.0, R];
    f[0].normal = [-1.0, 0.0, 0.0];
    f[0].force = 2.0;
    f[1].fingertip = [-0.02, 0.12, 0.004];
    if finger_1_on_table {
        f[1].valid = 1;
        f[1].point = [-0.02, 0.12, -0.001];
        f[1].normal = [0.0, 0.0, 1.0];
        f[1].force = 3.0;
    }
    f[2].fingertip = [0.0, -0.09, 0.03];
    s
}

fn tracked(config: GpisConfig, finger_1_on_table: bool, dir: &std::path::Path) -> Tracker {
    let mut t = Tracker::new(config, Some(dir.to_owned()));
    t.on_control(&control()).unwrap();
    assert!(t.on_cloud(1, &raw_cloud(ball), Some(view())).unwrap());
    assert!(t.on_hand_state(&attempt(finger_1_on_table)).unwrap());
    t
}

#[test]
fn a_finger_pressing_the_table_beside_the_object_is_a_finger_that_missed() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let pressed = tracked(GpisConfig::default(), true, a.path());
    let missed = tracked(GpisConfig::default(), false, b.path());
    let (p, m) = (pressed.model().unwrap(), missed.model().unwrap());
    let plane = p.support().expect("the table is found in the raw cloud");
    assert!(
        plane.normal[2] > 0.999 && plane.offset.abs() < 0.002,
        "{plane:?}"
    );
    assert_eq!(
        p.observations(),
        m.observations(),
        "the same support points"
    );
    assert_eq!(p.weights(), m.weights(), "the same model, to the bit");
    let touched = [-0.02, 0.12, -0.001];
    assert_eq!(p.mean(&touched), m.mean(&touched));
    assert!(
        p.mean(&touched) > 0.0,
        "outside the object where the table was touched"
    );
    let (truth_v, truth_i) = Ball::new(R as f32).to_trimesh(48, 24);
    let truth_v: Vec<[f64; 3]> = truth_v
        .iter()
        .map(|v| [0, 1, 2].map(|k| f64::from(v[k]) + CENTRE[k]))
        .collect();
    let truth = glance_gpis::trimesh("ball", &truth_v, &truth_i).unwrap();
    let n = GpisConfig::default().mesh_grid;
    let (dp, dm) = (
        surface_distance(&extract(p, n), &truth).unwrap(),
        surface_distance(&extract(m, n), &truth).unwrap(),
    );
    assert_eq!(dp, dm, "the same Hausdorff, Chamfer and F-score");
    // The log records the touch of the support, apart from the object's contacts.
    let log = TrialLog::read(&glance_gpis::trial_log::path_for(a.path(), 1)).unwrap();
    let Some(Entry::Attempt {
        contacts, support, ..
    }) = log.last()
    else {
        panic!("no attempt logged: {log:?}");
    };
    assert_eq!((contacts.len(), support.as_slice()), (1, &[touched][..]));

    // Without the support, the same press is an object contact and changes the model.
    let off = GpisConfig {
        support: glance_gpis::SupportConfig {
            mode: SupportMode::Off,
            ..Default::default()
        },
        ..GpisConfig::default()
    };
    let c = tempfile::tempdir().unwrap();
    let blind = tracked(off, true, c.path());
    assert!(blind.model().unwrap().support().is_none());
    assert!(
        blind.model().unwrap().mean(&touched).abs() < 0.01,
        "a blob on the table"
    );
}

#[test]
fn the_model_holds_no_surface_below_the_support() {
    let mut t = Tracker::new(GpisConfig::default(), None);
    t.on_control(&control()).unwrap();
    assert!(t.on_cloud(1, &raw_cloud(block), Some(view())).unwrap());
    let model = t.model().unwrap();
    let plane = model.support().unwrap();
    let mesh = extract(model, GpisConfig::default().mesh_grid);
    let lowest = mesh
        .vertices
        .iter()
        .map(|v| plane.height(v))
        .fold(f64::INFINITY, f64::min);
    assert!(
        lowest.abs() <= 0.001,
        "the lowest vertex is {lowest} m from the support"
    );
    assert!(mesh.is_closed(), "cut at the plane and still closed");
    // The unseen bottom bulges below the table when the model is not cut there.
    let bulge = glance_gpis::level_set(model.scene(), GpisConfig::default().mesh_grid, |p| {
        model.mean(p)
    });
    let below = bulge
        .vertices
        .iter()
        .map(|v| v[2])
        .fold(f64::INFINITY, f64::min);
    assert!(
        below < plane.offset - 0.001,
        "the uncut mean reaches {below} m"
    );
    // The centre of mass lies above the support.
    let com = glance_gpis::centre_of_mass(model, 16).unwrap();
    assert!(com.mean[2] > 0.0, "{com:?}");
}
