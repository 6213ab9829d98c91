//! `glance experiment` over the real processes, shrunken to 2 objects, 3 trials of 20
//! attempts and a short attempts-to-grasps study, on two lanes: interrupted after its first
//! finished trial, then resumed with the same command, it runs every trial exactly once and
//! writes Table I for both methods.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use glance_tests::{binary, exploration_config, unique_instance, wait_for};
use serde_json::Value;

const TIMEOUT: Duration = Duration::from_secs(600);

fn start(config: &Path, out: &Path, instance: &str) -> Child {
    Command::new(binary("glance"))
        .arg("experiment")
        .arg(config)
        .arg("--out")
        .arg(out)
        .args(["--instance", instance])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("glance starts")
}

/// Trial numbers with a summary line, per lane folder of session `s<n>`.
fn summaries(out: &Path, session: u32) -> Vec<u64> {
    let mut trials = Vec::new();
    let Ok(lanes) = std::fs::read_dir(out.join("lanes")) else {
        return trials;
    };
    for lane in lanes {
        let lane = lane.unwrap().path();
        let name = lane.file_name().unwrap().to_str().unwrap().to_owned();
        if !name.starts_with(&format!("s{session}-")) {
            continue;
        }
        let text = std::fs::read_to_string(lane.join("results.jsonl")).unwrap_or_default();
        for line in text.lines() {
            let Ok(v) = serde_json::from_str::<Value>(line) else {
                continue;
            };
            if v["kind"] == "summary" {
                trials.push(v["trial"].as_u64().unwrap());
            }
        }
    }
    trials
}

/// Every result line of trial `trial` in any lane folder, in the order written.
fn lines_of(out: &Path, trial: u64) -> Vec<Value> {
    let mut lines = Vec::new();
    for lane in std::fs::read_dir(out.join("lanes")).unwrap() {
        let text =
            std::fs::read_to_string(lane.unwrap().path().join("results.jsonl")).unwrap_or_default();
        lines.extend(
            text.lines()
                .filter_map(|l| serde_json::from_str::<Value>(l).ok())
                .filter(|v| v["trial"].as_u64() == Some(trial)),
        );
    }
    lines
}

/// Writes an experiment config into `dir`: the `trials` table on two lanes, and one run per
/// method of an attempts-to-grasps study on the softball with `study` (cap and grasps).
fn write_config(dir: &Path, name: &str, trials: &str, study: &str) -> std::path::PathBuf {
    let config = format!(
        "[pipeline]\nname = \"{name}\"\n{}\n[experiment]\nlanes = 2\n\
         [experiment.ten_grasps]\nobjects = [\"softball\"]\nruns = 1\n{study}\n",
        exploration_config(dir, trials)
    );
    let path = dir.join("experiment.toml");
    std::fs::write(&path, config).unwrap();
    path
}

#[test]
fn a_shrunken_experiment_resumes_and_writes_table_one_for_both_methods() {
    let instance = unique_instance("experiment");
    let dir = tempfile::tempdir().unwrap();
    let trials = "objects = [\"softball\", \"wood_block\"]\nmethods = [\"bo\", \"baseline\"]\n\
                  trials = 3\nattempts = 20\nseed = 3";
    let config_path = write_config(dir.path(), "shrunken", trials, "cap = 10\ngrasps = 2");
    let out = dir.path().join("exp");

    // Interrupt the first session once a trial has finished.
    let mut first = start(&config_path, &out, &instance);
    wait_for(TIMEOUT, || (!summaries(&out, 1).is_empty()).then_some(()))
        .expect("no trial finished");
    let pid = nix::unistd::Pid::from_raw(first.id() as i32);
    nix::sys::signal::kill(pid, nix::sys::signal::Signal::SIGINT).unwrap();
    let status = first.wait().unwrap();
    assert!(
        !status.success(),
        "the interrupted session says so: {status}"
    );
    let before: BTreeSet<u64> = summaries(&out, 1).into_iter().collect();
    assert!(!before.is_empty() && before.len() < 14, "{before:?}");

    let mut second = start(&config_path, &out, &instance);
    let status = wait_for(TIMEOUT, || second.try_wait().unwrap()).expect("resumed in time");
    assert!(status.success(), "the resumed session ended with {status}");
    let after = summaries(&out, 2);
    let mut all: Vec<u64> = before
        .iter()
        .copied()
        .chain(after.iter().copied())
        .collect();
    all.sort();
    assert_eq!(
        all,
        (1..=14).collect::<Vec<_>>(),
        "12 Table I trials and 2 grasp runs, each once: before {before:?}, after {after:?}"
    );

    let table = std::fs::read_to_string(out.join("table1.md")).unwrap();
    for object in ["softball", "wood_block"] {
        let row = table
            .lines()
            .find(|l| l.starts_with(&format!("| {object} |")))
            .unwrap_or_else(|| panic!("no {object} row in\n{table}"));
        assert!(row.ends_with("| 3 / 3 |"), "{row}");
    }
    let csv = std::fs::read_to_string(out.join("table1.csv")).unwrap();
    let methods: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap())
        .collect();
    assert_eq!(methods, ["bo", "baseline", "bo", "baseline"], "{csv}");
    // The simulator weighs the object at the first lift, so every cell with hold tests has
    // their carry rating beside the hold rates.
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let column = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let mut tested_cells = 0;
    for line in csv.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let tested: u32 = cells[column("hold_tests")].parse().unwrap();
        let carry = cells[column("carry_pfc_mean")];
        assert_eq!(tested > 0, !carry.is_empty(), "{line}");
        tested_cells += usize::from(tested > 0);
    }
    assert!(tested_cells > 0, "no cell had hold tests: {csv}");
    let ten = std::fs::read_to_string(out.join("ten-grasps.csv")).unwrap();
    assert_eq!(ten.lines().count(), 3, "{ten}");
    // A grasp run ends at its 2nd grasp above PFC 0.8 (or at its cap, pre-exploration
    // included): no attempt after it.
    for trial in [13, 14] {
        let pfcs: Vec<f64> = lines_of(&out, trial)
            .iter()
            .filter(|v| v["kind"] == "attempt")
            .map(|v| v["pfc"].as_f64().unwrap())
            .collect();
        let good = |upto: usize| pfcs[..upto].iter().filter(|&&p| p > 0.8).count();
        assert!(!pfcs.is_empty(), "trial {trial}");
        assert!(good(pfcs.len() - 1) < 2, "trial {trial} went on: {pfcs:?}");
    }
    for file in [
        "report.md",
        "trials.json",
        "ten-grasps.md",
        "ten-grasps-softball.png",
        "ten-grasps-softball.svg",
        "best-pfc.png",
        "best-pfc.svg",
        "stable-grasps.png",
        "stable-grasps.svg",
    ] {
        assert!(out.join(file).is_file(), "{file} is missing");
    }
}

/// Runs `glance experiment CONFIG ARGS...` to its end and returns its stderr.
fn run_to_end(config: &Path, args: &[&str]) -> String {
    let out = Command::new(binary("glance"))
        .arg("experiment")
        .arg(config)
        .args(args)
        .stdout(Stdio::null())
        .output()
        .expect("glance runs");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "glance experiment {args:?}: {stderr}");
    stderr
}

fn merge(out: &Path, dirs: &[&Path]) -> std::process::Output {
    Command::new(binary("glance"))
        .args(["experiment", "merge"])
        .arg(out)
        .args(dirs)
        .output()
        .expect("glance runs")
}

#[test]
fn an_experiment_run_as_two_shards_and_merged_gives_the_tables_of_one_run() {
    let instance = unique_instance("shards");
    let dir = tempfile::tempdir().unwrap();
    let trials = "objects = [\"softball\"]\nmethods = [\"bo\", \"baseline\"]\n\
                  trials = 2\nattempts = 4\nseed = 5";
    let config_path = write_config(dir.path(), "sharded", trials, "cap = 6\ngrasps = 1");
    let folder = |name: &str| dir.path().join(name);
    let run = |name: &str, shard: Option<&str>| {
        let out = folder(name);
        let mut args = vec!["--out", out.to_str().unwrap(), "--instance", &instance];
        if let Some(s) = shard {
            args.extend(["--shard", s]);
        }
        run_to_end(&config_path, &args);
    };
    run("whole", None);
    run("shard1", Some("1/2"));
    run("shard2", Some("2/2"));
    // Shard 1 of 2 runs trials 1, 3 and 5 of the six.
    let mut shard1 = summaries(&folder("shard1"), 1);
    shard1.sort();
    assert_eq!(shard1, [1, 3, 5]);

    let merged = merge(&folder("merged"), &[&folder("shard1"), &folder("shard2")]);
    assert!(
        merged.status.success(),
        "{}",
        String::from_utf8_lossy(&merged.stderr)
    );
    for file in ["table1.csv", "ten-grasps.csv", "calibration.csv"] {
        let whole = std::fs::read_to_string(folder("whole").join(file)).unwrap();
        let joined = std::fs::read_to_string(folder("merged").join(file)).unwrap();
        assert_eq!(
            joined, whole,
            "{file} of the merged shards differs from one run's"
        );
    }
    // The experiment's calibration is over every lane's hold tests, by both qualities.
    let calibration = std::fs::read_to_string(folder("merged").join("calibration.csv")).unwrap();
    assert!(
        calibration.lines().any(|l| l.starts_with("pfc,all,"))
            && calibration.lines().any(|l| l.starts_with("carry,all,")),
        "{calibration}"
    );

    // One shard alone: the other's trials are named as missing.
    let half = merge(&folder("half"), &[&folder("shard2")]);
    let stderr = String::from_utf8_lossy(&half.stderr);
    assert!(
        half.status.success()
            && stderr.contains("3 trials have not finished: trial 1 (softball, bo)"),
        "{stderr}"
    );
    let report = std::fs::read_to_string(folder("half").join("report.md")).unwrap();
    assert!(
        report.contains("3 of 6 trials finished") && report.contains("## Missing"),
        "{report}"
    );

    // A shard of another plan (another seed) is refused, by name.
    let other = folder("other");
    std::fs::create_dir_all(&other).unwrap();
    let plan = std::fs::read_to_string(folder("shard2").join("experiment.json")).unwrap();
    let mut plan: Value = serde_json::from_str(&plan).unwrap();
    plan["table"][0]["seed"] = Value::from(99);
    std::fs::write(other.join("experiment.json"), plan.to_string()).unwrap();
    let refused = merge(&folder("mixed"), &[&folder("shard1"), &other]);
    let stderr = String::from_utf8_lossy(&refused.stderr);
    assert!(
        !refused.status.success()
            && stderr.contains("other/experiment.json is a shard of another experiment"),
        "{stderr}"
    );
}
