//! The whole exploration loop over real processes (glance-sim, glance-tactile, glance-gpis,
//! glance-planner under the supervisor): a short trial sends one guarded close per attempt,
//! scores each one and ends with a summary; attempts are numbered once each.

use std::time::Duration;

use glance_runtime::{Instance, ProcessContext};
use glance_tests::{Pipeline, binary, unique_instance, wait_for};
use shared_types::{Method, Phase, ResultKind, Stage, TrialResult, topics};

const TIMEOUT: Duration = Duration::from_secs(240);

#[test]
fn a_short_trial_runs_every_attempt_once_and_ends_with_a_summary() {
    let instance = unique_instance("explore");
    let dir = tempfile::tempdir().unwrap();
    let planner_config = dir.path().join("planner.toml");
    let shipped = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../configs/planner.toml"
    ))
    .unwrap();
    std::fs::write(
        &planner_config,
        shipped.replace("max_attempts = 30", "max_attempts = 2"),
    )
    .unwrap();
    let process = |name: &str, bin: &str, after: &str, args: &str| {
        format!(
            "[[process]]\nname = \"{name}\"\nexec = \"{}\"\nafter = [{after}]\nargs = [{args}]\n",
            binary(bin).display()
        )
    };
    let processes = [
        process("tactile", "glance-tactile", "", ""),
        process("sim", "glance-sim", "\"tactile\"", ""),
        process("gpis", "glance-gpis", "", ""),
        process(
            "planner",
            "glance-planner",
            "\"sim\", \"gpis\"",
            &format!("\"--config\", \"{}\"", planner_config.display()),
        ),
    ]
    .concat();
    let pipeline = Pipeline::start(
        &instance,
        "explore",
        &processes,
        &["sim", "gpis", "planner"],
    );
    pipeline.wait_running(4, TIMEOUT);
    let ctx = ProcessContext::new(
        "supervisor",
        Stage::Supervisor,
        Instance::new(&instance).unwrap(),
    )
    .unwrap();
    let control = ctx.publisher(&topics::TRIAL_CONTROL).unwrap();
    let results = ctx.subscriber(&topics::TRIAL_RESULT).unwrap();
    std::thread::sleep(Duration::from_millis(300));
    for (trial, method, expected) in [(1, Method::Baseline, 3), (2, Method::Bo, 2 + 3)] {
        control
            .publish(|c| {
                c.header.trial = trial;
                c.object[..8].copy_from_slice(b"softball");
                c.seed = 3;
                c.method = method.as_u32();
                c.phase = Phase::Start.as_u32();
                c.n_stop = 3;
            })
            .unwrap();
        let mut attempts = Vec::new();
        let summary: TrialResult = wait_for(TIMEOUT, || {
            let mut summary = None;
            results
                .drain(|m| {
                    let r = *m.payload;
                    assert_eq!(r.header.trial, trial);
                    if r.kind == ResultKind::Summary.as_u32() {
                        summary = Some(r);
                    } else {
                        attempts.push(r);
                    }
                })
                .unwrap();
            summary
        })
        .expect("the trial did not finish");
        for r in &attempts {
            let touched = r.contacts.iter().filter(|c| c.valid == 1).count();
            println!(
                "trial {trial} attempt {}: {touched} fingers touched, pfc {:.2}, y {:.3}",
                r.header.attempt, r.pfc, r.y
            );
        }
        let numbers: Vec<u32> = attempts.iter().map(|r| r.header.attempt).collect();
        assert_eq!(numbers, (1..=expected).collect::<Vec<_>>(), "{method:?}");
        assert_eq!(summary.attempts, expected);
        let best = attempts.iter().map(|r| r.pfc).fold(0.0, f64::max);
        assert_eq!(summary.pfc, best);
        assert!(attempts.iter().all(|r| r.method == method.as_u32()));
    }
}
