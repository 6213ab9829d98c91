//! The exploration with the hand on the iiwa over real processes: the simulator with
//! `mount = "iiwa"` and the planner keeping to the arm's reach explore, test the best grasps
//! with the arm's lift and shake, and write why each refused command was refused; two runs of
//! one seed write the same results byte for byte.

use std::time::Duration;

use glance_runtime::refusal_log::{Cause, RefusalLog};
use glance_tests::{Pipeline, arm_exploration_config, unique_instance};
use serde_json::Value;

const TIMEOUT: Duration = Duration::from_secs(300);
const TRIALS: &str = "objects = [\"softball\"]\nmethods = [\"bo\"]\nattempts = 8\nseed = 2";

fn run(tag: &str) -> (String, Vec<glance_runtime::refusal_log::RefusalLine>) {
    let instance = unique_instance(tag);
    let dir = tempfile::tempdir().unwrap();
    let config = arm_exploration_config(dir.path(), TRIALS);
    let mut pipeline = Pipeline::start(&instance, tag, &config, &["sim", "planner"]);
    let status = pipeline.wait_exit(TIMEOUT);
    assert!(status.success(), "glance run ended with {status}");
    let run = pipeline.run_dir();
    let results = std::fs::read_to_string(run.join("results.jsonl")).unwrap();
    let refusals = RefusalLog::read(&run.join("refusals.jsonl")).unwrap_or_default();
    (results, refusals)
}

#[test]
fn the_hand_on_the_arm_explores_tests_its_grasps_and_says_why_it_refused() {
    let (results, refusals) = run("arm-a");
    let lines: Vec<Value> = results
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let attempts = lines.iter().filter(|l| l["kind"] == "attempt").count();
    assert_eq!(attempts, 8);
    let summary = lines.last().unwrap();
    assert_eq!(summary["kind"], "summary");
    let holds: Vec<&Value> = lines.iter().filter(|l| l["kind"] == "hold").collect();
    let stable = summary["stable_grasps"].as_u64().unwrap();
    assert!(
        stable > 0,
        "the arm found a stable grasp on the ball: {summary}"
    );
    assert_eq!(holds.len() as u64, stable.min(3));
    let lifts: Vec<&Value> = holds.iter().map(|h| &h["lift_passed"]).collect();
    assert!(
        lifts.iter().any(|l| **l == 1),
        "a lift with the arm held: {lifts:?}"
    );
    // The planner asks only for poses the arm reaches: what is refused is refused for the
    // hand, or for the arm's links or path, each with its reason.
    for r in &refusals {
        assert_ne!(r.cause, Cause::ArmReach, "{r:?}");
        assert!(!r.reason.is_empty());
    }
    let (again, refused_again) = run("arm-b");
    assert_eq!(
        results, again,
        "two runs of one seed write the same results"
    );
    assert_eq!(refusals, refused_again);
}
