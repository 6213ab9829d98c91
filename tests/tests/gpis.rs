//! `glance-gpis` in a supervised pipeline: it builds the model from a camera cloud, adds an
//! attempt's touches when the hand reports the close done, and after a SIGKILL it is
//! restarted and rebuilds the same model from its trial log, counting no attempt twice.

use std::time::Duration;

use glance_runtime::{Instance, ProcessContext, Publisher, Subscriber};
use glance_tests::{Pipeline, binary, unique_instance, wait_for};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use serde_json::Value;
use shared_types::{
    ContactSet, GpisModel, HandState, HandStatus, Method, Phase, Stage, TrialControl, topics,
};

const TIMEOUT: Duration = Duration::from_secs(30);
const TRIAL: u32 = 9;

fn start(instance: &str) -> Pipeline {
    let processes = format!(
        "[[process]]\nname = \"gpis\"\nexec = \"{}\"\n[process.restart]\nbackoff_ms = 50\n",
        binary("glance-gpis").display()
    );
    Pipeline::start(instance, "gpis", &processes, &["gpis"])
}

fn gpis_pid(pipeline: &Pipeline, other_than: Option<u64>) -> u64 {
    wait_for(TIMEOUT, || {
        let text = std::fs::read_to_string(pipeline.run_dir().join("processes.json")).ok()?;
        let all: Value = serde_json::from_str(&text).ok()?;
        let p = &all[0];
        let pid = p["pid"].as_u64()?;
        (p["state"] == "running" && Some(pid) != other_than).then_some(pid)
    })
    .expect("glance-gpis did not become running")
}

fn next_model(models: &Subscriber<GpisModel>) -> (u32, u32) {
    let mut got = None;
    wait_for(TIMEOUT, || {
        models
            .drain(|m| got = Some((m.payload.header.attempt, m.payload.count)))
            .unwrap();
        got
    })
    .expect("no gpis/model arrived")
}

fn touch(contacts: &Publisher<ContactSet>, states: &Publisher<HandState>, attempt: u32, z: f64) {
    contacts
        .publish(|c| {
            c.header.trial = TRIAL;
            c.header.attempt = attempt;
            c.fingers[0].valid = 1;
            c.fingers[0].point = [-0.05, 0.0, z];
            c.fingers[0].normal = [-1.0, 0.0, 0.0];
            c.fingers[0].force = 1.0;
            c.fingers[1].fingertip = [-0.03, 0.07, z];
            c.fingers[2].fingertip = [-0.03, -0.07, z];
        })
        .unwrap();
    std::thread::sleep(Duration::from_millis(50));
    states
        .publish(|s| {
            s.header.trial = TRIAL;
            s.header.attempt = attempt;
            s.wrist = shared_types::Pose::IDENTITY;
            s.fingertips = [shared_types::Pose::IDENTITY; 3];
            s.status = HandStatus::Done.as_u32();
        })
        .unwrap();
}

#[test]
fn the_model_grows_with_touches_and_survives_a_restart() {
    let instance = unique_instance("gpis");
    let pipeline = start(&instance);
    let first = gpis_pid(&pipeline, None);
    let ctx = ProcessContext::new("test", Stage::Probe, Instance::new(&instance).unwrap()).unwrap();
    let models = ctx.subscriber(&topics::GPIS_MODEL).unwrap();
    let control = ctx.publisher(&topics::TRIAL_CONTROL).unwrap();
    let clouds = ctx.publisher(&topics::CAMERA_CLOUD).unwrap();
    let contacts = ctx.publisher(&topics::TACTILE_CONTACTS).unwrap();
    let states = ctx.publisher(&topics::HAND_STATE).unwrap();

    control
        .publish(|c: &mut TrialControl| {
            c.header.trial = TRIAL;
            c.phase = Phase::Start.as_u32();
            c.method = Method::Bo.as_u32();
            c.n_stop = 60;
        })
        .unwrap();
    clouds
        .publish(|c| {
            c.header.trial = TRIAL;
            c.camera_pose = shared_types::Pose::IDENTITY;
            let n = 1500;
            c.count = n;
            for i in 0..n as usize {
                // the x > 0 half of a 5 cm sphere
                let (a, b) = (i as f32 * 2.399, (i as f32 + 0.5) / n as f32);
                let z = 1.0 - 2.0 * b;
                let r = (1.0 - z * z).sqrt();
                c.points[i] = [0.05 * (r * a.cos()).abs(), 0.05 * r * a.sin(), 0.05 * z];
            }
        })
        .unwrap();
    let (_, camera_only) = next_model(&models);
    assert!(camera_only > 100, "{camera_only} support points");

    touch(&contacts, &states, 1, 0.0);
    assert_eq!(
        next_model(&models),
        (1, camera_only + 3),
        "one contact and two free-space fingertips"
    );

    kill(Pid::from_raw(first as i32), Signal::SIGKILL).unwrap();
    let second = gpis_pid(&pipeline, Some(first));
    assert_ne!(first, second);
    let (_, rebuilt) = next_model(&models);
    assert_eq!(
        rebuilt,
        camera_only + 3,
        "the restarted process rebuilt the same model from its log"
    );

    touch(&contacts, &states, 1, 0.0);
    touch(&contacts, &states, 2, 0.02);
    assert_eq!(
        next_model(&models),
        (2, camera_only + 6),
        "attempt 1 was not added twice"
    );
    let log = std::fs::read_to_string(pipeline.run_dir().join(format!("gpis/trial-{TRIAL}.jsonl")))
        .unwrap();
    assert_eq!(log.lines().count(), 3, "camera + 2 attempts:\n{log}");
}
