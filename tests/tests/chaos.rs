//! Nothing lost, nothing twice, whatever happens beside or to the pipeline: the same
//! 15-attempt trial unfaulted, with CPU hogs beside it, with `kill -9` of each of sim,
//! tactile, gpis and planner once mid-trial (the planner also during the pre-exploration), and
//! with `kill -9` of the supervisor and a rerun into the same folder, gives byte-identical
//! `results.jsonl` and shape-model logs (every attempt once, no touch lost or applied twice).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use glance_tests::{Pipeline, exploration_config, unique_instance};

const TIMEOUT: Duration = Duration::from_secs(300);
/// Who is killed after how many attempts of the 17 (2 prior grasps, 15 searched).
const KILLS: [(&str, usize); 6] = [
    ("sim", 6),
    ("tactile", 6),
    ("gpis", 6),
    ("planner", 6),
    // During the pre-exploration, whose pinches aim at the first model's centre.
    ("planner", 1),
    // The supervisor: its children end with it; the same command again resumes the run.
    ("supervisor", 6),
];

/// What a run leaves that must not depend on what happened during it.
#[derive(Debug, PartialEq)]
struct Record {
    results: String,
    shape_log: String,
}

/// Busy threads, one per core-hog, until dropped.
struct Hogs {
    stop: Arc<AtomicBool>,
    threads: Vec<std::thread::JoinHandle<()>>,
}

impl Hogs {
    fn start(n: usize) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let threads = (0..n)
            .map(|_| {
                let stop = Arc::clone(&stop);
                std::thread::spawn(move || {
                    let mut x = 0u64;
                    while !stop.load(Ordering::Relaxed) {
                        x = std::hint::black_box(
                            x.wrapping_mul(6364136223846793005).wrapping_add(1),
                        );
                    }
                })
            })
            .collect();
        Self { stop, threads }
    }
}

impl Drop for Hogs {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

/// One run of the trial; `kill` names the process to SIGKILL and after how many attempts.
fn run(kill: Option<(&str, usize)>, hogs: usize) -> Record {
    let instance = unique_instance("chaos");
    let dir = tempfile::tempdir().unwrap();
    let config = exploration_config(
        dir.path(),
        "objects = [\"softball\"]\nmethods = [\"bo\"]\nattempts = 17\nseed = 5",
    );
    let _hogs = Hogs::start(hogs);
    let mut pipeline = Pipeline::start(
        &instance,
        "chaos",
        &config,
        &["sim", "tactile", "gpis", "planner"],
    );
    match kill {
        Some(("supervisor", at)) => {
            glance_tests::wait_for(TIMEOUT, || {
                (pipeline.attempts_written() >= at).then_some(())
            })
            .expect("attempts come");
            nix::sys::signal::kill(
                nix::unistd::Pid::from_raw(pipeline.glance_pid()),
                nix::sys::signal::Signal::SIGKILL,
            )
            .unwrap();
            pipeline.rerun(TIMEOUT);
        }
        Some((name, at)) => pipeline.kill_after(at, name, TIMEOUT),
        None => {}
    }
    let status = pipeline.wait_exit(TIMEOUT);
    assert!(
        status.success(),
        "kill {kill:?}: glance run ended with {status}"
    );
    if let Some((name, _)) = kill.filter(|(n, _)| *n != "supervisor") {
        assert_eq!(pipeline.restarts_of(name), 1, "{name} was restarted once");
    }
    let read = |path: &str| std::fs::read_to_string(pipeline.run_dir().join(path)).unwrap();
    Record {
        results: read("results.jsonl"),
        shape_log: read("gpis/trial-1.jsonl"),
    }
}

#[test]
fn faults_and_load_change_nothing_in_the_results_or_the_shape_model() {
    let reference = run(None, 0);
    let attempts: Vec<u64> = reference
        .results
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .filter(|l| l["kind"] == "attempt")
        .map(|l| l["attempt"].as_u64().unwrap())
        .collect();
    assert_eq!(attempts, (1..=17).collect::<Vec<_>>(), "every attempt once");
    // Each close that the hand finished enters the shape model once (refused ones do not).
    let shape_attempts: Vec<u64> = reference
        .shape_log
        .lines()
        .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
        .filter_map(|l| l["attempt"]["attempt"].as_u64())
        .collect();
    assert!(
        shape_attempts.len() >= 12 && shape_attempts.windows(2).all(|w| w[0] < w[1]),
        "the shape model's attempts: {shape_attempts:?}"
    );

    let loaded = run(None, 2);
    assert!(loaded == reference, "two CPU hogs changed the results");
    for (name, at) in KILLS {
        let faulted = run(Some((name, at)), 0);
        assert!(
            faulted.results == reference.results,
            "kill -9 of {name} after {at} attempts changed results.jsonl:\n{}\nvs\n{}",
            faulted.results,
            reference.results
        );
        assert!(
            faulted.shape_log == reference.shape_log,
            "kill -9 of {name} after {at} attempts changed the shape model's log"
        );
    }
}
