//! The same trials with the same seeds give the same results, run after run: the reflex loop
//! is lock-step, every random draw is seeded, and each attempt is scored with the model that
//! includes it.

use std::time::Duration;

use glance_tests::{Pipeline, exploration_config, unique_instance};

const TIMEOUT: Duration = Duration::from_secs(240);

fn results() -> String {
    let instance = unique_instance("repeat");
    let dir = tempfile::tempdir().unwrap();
    let config = exploration_config(
        dir.path(),
        "objects = [\"softball\"]\nmethods = [\"bo\"]\nattempts = 6\nseed = 9",
    );
    let mut pipeline = Pipeline::start(&instance, "repeat", &config, &["planner", "sim"]);
    let status = pipeline.wait_exit(TIMEOUT);
    assert!(status.success(), "glance run ended with {status}");
    std::fs::read_to_string(pipeline.run_dir().join("results.jsonl")).unwrap()
}

#[test]
fn the_same_seed_gives_the_same_results_twice() {
    let (first, second) = (results(), results());
    assert!(first.lines().count() >= 6, "{first}");
    assert_eq!(first, second);
}
