//! Faults mid-trial: SIGKILL of glance-planner and then of glance-gpis while a trial runs.
//! The supervisor restarts each; the planner resumes from its journal, the shape model from
//! its trial log; the run completes with every attempt recorded once, in order.

use std::time::Duration;

use glance_tests::{Pipeline, exploration_config, unique_instance, wait_for};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use serde_json::Value;

const TIMEOUT: Duration = Duration::from_secs(240);

fn attempts_written(pipeline: &Pipeline) -> usize {
    std::fs::read_to_string(pipeline.run_dir().join("results.jsonl"))
        .map(|t| {
            t.lines()
                .filter(|l| l.contains("\"kind\":\"attempt\""))
                .count()
        })
        .unwrap_or(0)
}

fn pid_of(pipeline: &Pipeline, name: &str) -> Option<i32> {
    let text = std::fs::read_to_string(pipeline.run_dir().join("processes.json")).ok()?;
    let all: Value = serde_json::from_str(&text).ok()?;
    let p = all.as_array()?.iter().find(|p| p["name"] == name)?;
    (p["state"] == "running")
        .then(|| p["pid"].as_i64())?
        .map(|pid| pid as i32)
}

/// Waits until `count` attempts are in the results, then SIGKILLs `name`.
fn kill_after(pipeline: &Pipeline, count: usize, name: &str) {
    wait_for(TIMEOUT, || {
        (attempts_written(pipeline) >= count).then_some(())
    })
    .unwrap_or_else(|| panic!("{count} attempts never came"));
    let pid = pid_of(pipeline, name).expect("the process runs");
    kill(Pid::from_raw(pid), Signal::SIGKILL).unwrap();
}

#[test]
fn killed_planner_and_shape_model_restart_and_the_trial_completes_without_duplicates() {
    let instance = unique_instance("faults");
    let dir = tempfile::tempdir().unwrap();
    let config = exploration_config(
        dir.path(),
        "objects = [\"softball\"]\nmethods = [\"bo\"]\nattempts = 8\nseed = 2",
    );
    let mut pipeline = Pipeline::start(&instance, "faults", &config, &["planner", "gpis", "sim"]);
    kill_after(&pipeline, 3, "planner");
    kill_after(&pipeline, 6, "gpis");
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
    let expected = 2 + 8;
    assert_eq!(attempts, (1..=expected).collect::<Vec<_>>());
    let summary = lines.iter().find(|l| l["kind"] == "summary").unwrap();
    assert_eq!(summary["attempts"], expected);
    let processes: Value = serde_json::from_str(
        &std::fs::read_to_string(pipeline.run_dir().join("processes.json")).unwrap(),
    )
    .unwrap();
    for name in ["planner", "gpis"] {
        let p = processes
            .as_array()
            .unwrap()
            .iter()
            .find(|p| p["name"] == name)
            .unwrap();
        assert_eq!(p["restarts"], 1, "{name} was restarted once");
    }
}
