//! The whole exploration over real processes: `glance run` with a `[trials]` table starts
//! glance-sim, glance-tactile, glance-gpis and glance-planner, announces each trial, and
//! completes by itself when the last summary arrives; every attempt is in `results.jsonl`
//! once, in order, and `summary.json` has every trial.

use std::time::Duration;

use glance_tests::{Pipeline, exploration_config, unique_instance};
use serde_json::Value;

const TIMEOUT: Duration = Duration::from_secs(300);

#[test]
fn glance_run_explores_every_trial_and_writes_its_results() {
    let instance = unique_instance("explore");
    let dir = tempfile::tempdir().unwrap();
    let config = exploration_config(
        dir.path(),
        "objects = [\"softball\"]\nmethods = [\"baseline\", \"bo\"]\nattempts = 3\nseed = 4",
    );
    let mut pipeline = Pipeline::start(&instance, "explore", &config, &["sim", "gpis", "planner"]);
    let status = pipeline.wait_exit(TIMEOUT);
    assert!(status.success(), "glance run ended with {status}");

    let results = std::fs::read_to_string(pipeline.run_dir().join("results.jsonl")).unwrap();
    let lines: Vec<Value> = results
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    // Every method gets the trial's 3 attempts, BO's 2 prior grasps among them.
    let mut tested = 0;
    for (trial, method, expected) in [(1, "baseline", 3), (2, "bo", 3)] {
        let of_trial: Vec<&Value> = lines.iter().filter(|l| l["trial"] == trial).collect();
        let attempts: Vec<u64> = of_trial
            .iter()
            .filter(|l| l["kind"] == "attempt")
            .map(|l| l["attempt"].as_u64().unwrap())
            .collect();
        assert_eq!(attempts, (1..=expected).collect::<Vec<_>>(), "{method}");
        assert!(
            of_trial
                .iter()
                .all(|l| l["method"] == method && l["object"] == "softball")
        );
        let summary = of_trial.last().unwrap();
        assert_eq!(summary["kind"], "summary");
        assert_eq!(summary["attempts"], expected);
        // The best stable grasps (at most 3) are tested with lift and shake before the summary.
        let holds = of_trial.iter().filter(|l| l["kind"] == "hold").count() as u64;
        let stable = summary["stable_grasps"].as_u64().unwrap();
        assert_eq!(holds, stable.min(3));
        assert_eq!(summary["hold_tests"].as_u64().unwrap(), holds);
        let best = of_trial
            .iter()
            .filter(|l| l["kind"] == "attempt")
            .map(|l| l["pfc"].as_f64().unwrap())
            .fold(0.0, f64::max);
        assert_eq!(summary["pfc"].as_f64().unwrap(), best);
        // Each tested grasp is rated against the weight the hand measured.
        let ball = glance_sim::ObjectModel::builtin("softball")
            .unwrap()
            .mass_kg;
        for hold in of_trial.iter().filter(|l| l["kind"] == "hold") {
            let carry = &hold["carry"];
            let kg = carry["mass_kg"].as_f64().unwrap();
            assert!((kg - f64::from(ball)).abs() < 1e-3, "{hold}");
            assert!(
                (0.0..=1.0).contains(&carry["pfc"].as_f64().unwrap()),
                "{hold}"
            );
        }
        tested += holds;
    }
    assert!(tested > 0, "the trials found stable grasps to test");
    let calibration = std::fs::read_to_string(pipeline.run_dir().join("calibration.csv")).unwrap();
    assert!(
        calibration.lines().any(|l| l.starts_with("carry,all,"))
            && calibration.lines().any(|l| l.starts_with("pfc,all,")),
        "{calibration}"
    );
    let summary: Value = serde_json::from_str(
        &std::fs::read_to_string(pipeline.run_dir().join("summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(summary["trials"].as_array().unwrap().len(), 2);
}
