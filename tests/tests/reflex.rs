//! `glance-sim` and `glance-tactile` as real processes under the supervisor: a trial start
//! gives a camera cloud, a guarded close runs lock-step over tactile/frame and
//! tactile/contacts and reports done with every finger touching and the contact set it ended
//! on, and the same trial and seed give identical clouds, contacts and joint angles.

use std::time::Duration;

use glance_kinematics::pose::from_isometry;
use glance_runtime::{Instance, ProcessContext, Publisher, Subscriber};
use glance_sim::parallel_grasp;
use glance_tests::{Pipeline, binary, unique_instance, wait_for};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use shared_types::{
    ContactSet, FingerContact, HandCommand, HandMode, HandState, HandStatus, Method, Phase,
    PointCloud, Stage, TrialControl, topics,
};

const TIMEOUT: Duration = Duration::from_secs(60);

struct Planner {
    control: Publisher<TrialControl>,
    commands: Publisher<HandCommand>,
    clouds: Subscriber<PointCloud>,
    states: Subscriber<HandState>,
    contacts: Subscriber<ContactSet>,
}

/// One trial on the chips can: its cloud, the close's last contacts and the joint angles.
fn trial(p: &Planner, trial: u32) -> (Vec<[f32; 3]>, [FingerContact; 3], [f64; 7]) {
    p.control
        .publish(|c| {
            c.header.trial = trial;
            c.object[..9].copy_from_slice(b"chips_can");
            c.seed = 5;
            c.method = Method::Bo.as_u32();
            c.phase = Phase::Start.as_u32();
            c.n_stop = 1;
        })
        .unwrap();
    let mut cloud = Vec::new();
    wait_for(TIMEOUT, || {
        p.clouds
            .drain(|m| cloud = m.payload.points().to_vec())
            .unwrap();
        (!cloud.is_empty()).then_some(())
    })
    .expect("no camera cloud");
    // From the side at mid height, the fingers wrapping the can in a horizontal plane.
    let wrist = Isometry3::from_parts(
        Translation3::new(0.1365, 0.0, 0.12),
        UnitQuaternion::from_basis_unchecked(&[Vector3::z(), Vector3::y(), -Vector3::x()]),
    );
    let q = parallel_grasp(0.0, [-0.0164, -0.03545, -0.03545], 0.0865);
    p.commands
        .publish(|c| {
            c.header.trial = trial;
            c.header.attempt = 1;
            c.wrist = from_isometry(&wrist);
            c.joint_targets = q;
            c.mode = HandMode::CloseGuarded.as_u32();
        })
        .unwrap();
    let mut state = None;
    wait_for(TIMEOUT, || {
        p.states.drain(|m| state = Some(*m.payload)).unwrap();
        state
    })
    .expect("no hand/state");
    let state = state.unwrap();
    assert_eq!(state.status, HandStatus::Done.as_u32());
    let mut last = None;
    p.contacts
        .drain(|m| {
            if m.payload.header.trial == trial {
                last = Some(m.payload.fingers);
            }
        })
        .unwrap();
    let last = last.expect("contacts of the close");
    assert_eq!(
        state.contacts, last,
        "the reply carries the contact set the close ended on"
    );
    (cloud, last, state.joints)
}

#[test]
fn a_lock_step_close_across_processes_touches_and_repeats_exactly() {
    let instance = unique_instance("reflex");
    let processes = format!(
        "[[process]]\nname = \"tactile\"\nexec = \"{}\"\n[[process]]\nname = \"sim\"\nexec = \"{}\"\nafter = [\"tactile\"]\n",
        binary("glance-tactile").display(),
        binary("glance-sim").display()
    );
    let pipeline = Pipeline::start(&instance, "reflex", &processes, &["sim", "tactile"]);
    pipeline.wait_running(2, TIMEOUT);
    // Only now: the supervisor refuses an instance that already has live nodes.
    let ctx =
        ProcessContext::new("planner", Stage::Probe, Instance::new(&instance).unwrap()).unwrap();
    let planner = Planner {
        control: ctx.publisher(&topics::TRIAL_CONTROL).unwrap(),
        commands: ctx.publisher(&topics::HAND_COMMAND).unwrap(),
        clouds: ctx.subscriber(&topics::CAMERA_CLOUD).unwrap(),
        states: ctx.subscriber(&topics::HAND_STATE).unwrap(),
        contacts: ctx.subscriber(&topics::TACTILE_CONTACTS).unwrap(),
    };
    std::thread::sleep(Duration::from_millis(500));
    let (cloud_a, contacts_a, joints_a) = trial(&planner, 1);
    assert!(cloud_a.len() > 300, "{} points", cloud_a.len());
    assert!(contacts_a.iter().all(|c| c.valid == 1), "{contacts_a:?}");
    let (cloud_b, contacts_b, joints_b) = trial(&planner, 1);
    assert_eq!(cloud_a, cloud_b);
    assert_eq!(contacts_a, contacts_b);
    assert_eq!(joints_a, joints_b);
}
