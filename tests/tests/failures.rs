//! Errors reach the terminal, and a run folder is never written twice: a trial that cannot
//! start fails the run at once with the message of the process that found out, and a rerun
//! into the folder of an interrupted run resumes it.

use std::time::{Duration, Instant};

use glance_tests::{Pipeline, binary, exploration_config, unique_instance, wait_for};

const TIMEOUT: Duration = Duration::from_secs(240);

fn config(dir: &std::path::Path, trials: &str) -> String {
    exploration_config(dir, trials)
}

#[test]
fn a_misspelt_object_fails_the_run_within_ten_seconds_with_the_simulators_message() {
    let dir = tempfile::tempdir().unwrap();
    let trials = "objects = [\"softbal\"]\nmethods = [\"bo\"]\nattempts = 4\nseed = 1";
    let started = Instant::now();
    let mut pipeline = Pipeline::start(
        &unique_instance("misspelt"),
        "misspelt",
        &config(dir.path(), trials),
        &["sim"],
    );
    let status = pipeline.wait_exit(Duration::from_secs(10));
    let took = started.elapsed();
    let stderr = pipeline.stderr();
    assert_eq!(status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("trial 1 (softbal, bo) failed")
            && stderr.contains("unknown object 'softbal'"),
        "the terminal shows the simulator's message: {stderr}"
    );
    assert!(took < Duration::from_secs(10), "{took:?}");
    let results = std::fs::read_to_string(pipeline.run_dir().join("results.jsonl")).unwrap();
    let line: serde_json::Value = serde_json::from_str(results.lines().next().unwrap()).unwrap();
    assert_eq!(line["kind"], "failed");
    assert!(
        line["reason"].as_str().unwrap().contains("unknown object"),
        "{line}"
    );
}

#[test]
fn glance_check_has_every_process_check_its_settings_and_the_objects() {
    let dir = tempfile::tempdir().unwrap();
    let trials = "objects = [\"softball\", \"softbal\"]\nmethods = [\"bo\"]\nattempts = 4";
    let path = dir.path().join("pipeline.toml");
    let bad_gpis = dir.path().join("gpis.toml");
    std::fs::write(&bad_gpis, "capacity = 100\n").unwrap();
    let text = format!(
        "[pipeline]\nname = \"check\"\n{}",
        config(dir.path(), trials).replacen(
            &format!(
                "exec = \"{}\"\nafter = []\nargs = []",
                binary("glance-gpis").display()
            ),
            &format!(
                "exec = \"{}\"\nafter = []\nargs = [\"--config\", \"gpis.toml\"]",
                binary("glance-gpis").display()
            ),
            1
        )
    );
    assert!(text.contains("gpis.toml"), "{text}");
    std::fs::write(&path, text).unwrap();
    let out = std::process::Command::new(binary("glance"))
        .arg("check")
        .arg(&path)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(1), "{stdout}");
    // The verdict lines: the process's name, then "ok" or "REFUSED".
    let line = |name: &str| {
        let verdict = |l: &&str| {
            l.trim_start().starts_with(&format!("{name} "))
                && (l.contains(" ok ") || l.contains("REFUSED"))
        };
        stdout.lines().find(verdict).unwrap_or_default().to_owned()
    };
    assert!(
        line("sim").contains("REFUSED") && line("sim").contains("unknown object 'softbal'"),
        "{stdout}"
    );
    assert!(
        line("gpis").contains("REFUSED") && line("gpis").contains("capacity"),
        "a relative --config path is found beside the pipeline config: {stdout}"
    );
    assert!(line("planner").contains(" ok "), "{stdout}");
    // The topic graph: who publishes and who subscribes each topic.
    let command = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("hand/command"))
        .unwrap_or_default();
    assert!(
        command.contains("HandCommand")
            && command.contains("planner")
            && command.contains("driver"),
        "{stdout}"
    );
}

#[test]
fn a_rerun_into_the_folder_of_an_interrupted_run_resumes_it_to_the_same_results() {
    let trials = "objects = [\"softball\"]\nmethods = [\"bo\"]\nattempts = 8\nseed = 4";
    let run = |interrupt_at: Option<usize>| {
        let dir = tempfile::tempdir().unwrap();
        let mut pipeline = Pipeline::start(
            &unique_instance("rerun"),
            "rerun",
            &config(dir.path(), trials),
            &["planner"],
        );
        if let Some(n) = interrupt_at {
            wait_for(TIMEOUT, || (pipeline.attempts_written() >= n).then_some(()))
                .expect("attempts come");
            pipeline.interrupt();
            pipeline.rerun(TIMEOUT);
        }
        let status = pipeline.wait_exit(TIMEOUT);
        assert!(status.success(), "{}", pipeline.stderr());
        let sessions = std::fs::read_dir(pipeline.run_dir().join("metrics"))
            .unwrap()
            .count();
        let results = std::fs::read_to_string(pipeline.run_dir().join("results.jsonl")).unwrap();
        (results, sessions)
    };
    let (whole, sessions) = run(None);
    assert_eq!(sessions, 1);
    let (resumed, sessions) = run(Some(4));
    assert_eq!(sessions, 2, "each session's metrics apart");
    assert!(
        resumed == whole,
        "the resumed run differs:\n{resumed}\nvs\n{whole}"
    );
}

#[test]
fn a_run_folder_of_other_trials_is_refused_naming_the_trial_that_differs() {
    let dir = tempfile::tempdir().unwrap();
    let trials = |seed: u32| {
        format!("objects = [\"softball\"]\nmethods = [\"bo\"]\nattempts = 2\nseed = {seed}")
    };
    let mut pipeline = Pipeline::start(
        &unique_instance("other"),
        "other",
        &config(dir.path(), &trials(1)),
        &[],
    );
    assert!(
        pipeline.wait_exit(TIMEOUT).success(),
        "{}",
        pipeline.stderr()
    );
    let before = std::fs::read_to_string(pipeline.run_dir().join("results.jsonl")).unwrap();
    // The same folder, another seed.
    let path = pipeline.run_dir().parent().unwrap().join("pipeline.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, text.replace("seed = 1", "seed = 7")).unwrap();
    pipeline.rerun(TIMEOUT);
    let status = pipeline.wait_exit(TIMEOUT);
    let stderr = pipeline.stderr();
    assert_eq!(status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("holds the results of another config")
            && stderr.contains("trial 1 is softball with bo, seed 2")
            && stderr.contains("plans softball with bo, seed 8"),
        "{stderr}"
    );
    let after = std::fs::read_to_string(pipeline.run_dir().join("results.jsonl")).unwrap();
    assert_eq!(before, after, "nothing already written is lost or added to");
}
