//! Faults mid-trial: SIGKILL of glance-planner and then of glance-gpis while a trial runs.
//! The supervisor restarts each; the planner resumes from its journal, the shape model from
//! its trial log; the run completes with every attempt recorded once, in order.

use std::time::Duration;

use glance_tests::{Pipeline, exploration_config, unique_instance};
use serde_json::Value;

const TIMEOUT: Duration = Duration::from_secs(240);

#[test]
fn killed_planner_and_shape_model_restart_and_the_trial_completes_without_duplicates() {
    let instance = unique_instance("faults");
    let dir = tempfile::tempdir().unwrap();
    let config = exploration_config(
        dir.path(),
        "objects = [\"softball\"]\nmethods = [\"bo\"]\nattempts = 8\nseed = 2",
    );
    let mut pipeline = Pipeline::start(&instance, "faults", &config, &["planner", "gpis", "sim"]);
    pipeline.kill_after(3, "planner", TIMEOUT);
    pipeline.kill_after(6, "gpis", TIMEOUT);
    let status = pipeline.wait_exit(TIMEOUT);
    assert!(status.success(), "glance run ended with {status}");

    let text = std::fs::read_to_string(pipeline.run_dir().join("results.jsonl")).unwrap();
    let lines: Vec<Value> = text
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let attempts: Vec<u64> = lines
        .iter()
        .filter(|l| l["kind"] == "attempt")
        .map(|l| l["attempt"].as_u64().unwrap())
        .collect();
    let expected = 8;
    assert_eq!(attempts, (1..=expected).collect::<Vec<_>>());
    let summary = lines.iter().find(|l| l["kind"] == "summary").unwrap();
    assert_eq!(summary["attempts"], expected);
    for name in ["planner", "gpis"] {
        assert_eq!(pipeline.restarts_of(name), 1, "{name} was restarted once");
    }
}

fn alive(pid: i32) -> bool {
    // A zombie would still answer kill(0): look at its state.
    std::fs::read_to_string(format!("/proc/{pid}/stat")).is_ok_and(|s| !s.contains(") Z "))
}

#[test]
fn a_killed_supervisor_leaves_no_child_after_one_second_even_mid_close() {
    let instance = unique_instance("orphans");
    let dir = tempfile::tempdir().unwrap();
    let config = exploration_config(
        dir.path(),
        "objects = [\"softball\"]\nmethods = [\"bo\"]\nattempts = 8\nseed = 2",
    );
    let mut pipeline = Pipeline::start(&instance, "orphans", &config, &["sim"]);
    glance_tests::wait_for(TIMEOUT, || (pipeline.attempts_written() >= 2).then_some(()))
        .expect("the trial runs");
    let names = ["tactile", "sim", "gpis", "planner"];
    let pids: Vec<i32> = names
        .iter()
        .map(|n| pipeline.pid_of(n).expect("running"))
        .collect();
    nix::sys::signal::kill(
        nix::unistd::Pid::from_raw(pipeline.glance_pid()),
        nix::sys::signal::Signal::SIGKILL,
    )
    .unwrap();
    pipeline.wait_exit(TIMEOUT);
    let gone = glance_tests::wait_for(Duration::from_secs(1), || {
        pids.iter().all(|&p| !alive(p)).then_some(())
    });
    let left: Vec<_> = names
        .iter()
        .zip(&pids)
        .filter(|(_, p)| alive(**p))
        .collect();
    assert!(
        gone.is_some(),
        "alive 1 s after the supervisor's SIGKILL: {left:?}"
    );
}
