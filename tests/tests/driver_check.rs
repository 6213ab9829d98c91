//! `glance driver-check` against real driver executables: the simulator passes every check of
//! the driver contract, and so does `glance-replay` playing back the recording of that check;
//! drivers broken one way each fail the check that names their fault.

use std::path::Path;
use std::process::Command;

use glance_tests::{binary, unique_instance};

/// What `glance driver-check` printed for `driver` with `args`, and whether it passed.
fn driver_check(driver: &str, args: &[&str], timeout_ms: u64) -> (bool, String) {
    let dir = tempfile::tempdir().unwrap();
    driver_check_in(dir.path(), &[], driver, args, timeout_ms)
}

/// `glance driver-check` with the checker's `flags`, its run folder `dir`.
fn driver_check_in(
    dir: &Path,
    flags: &[&str],
    driver: &str,
    args: &[&str],
    timeout_ms: u64,
) -> (bool, String) {
    let instance = unique_instance("driver-check");
    let out = Command::new(binary("glance"))
        .arg("driver-check")
        .arg(binary(driver))
        .args(["--timeout-ms", &timeout_ms.to_string(), "--instance"])
        .arg(&instance)
        .arg("--out")
        .arg(dir)
        .args(flags)
        .arg("--")
        .args(args)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let stderr = String::from_utf8_lossy(&out.stderr);
    (
        out.status.success(),
        format!("{stdout}\n--- stderr:\n{stderr}"),
    )
}

fn line<'a>(output: &'a str, check: &str) -> Option<&'a str> {
    output
        .lines()
        .find(|l| l.get(6..).is_some_and(|rest| rest.starts_with(check)))
}

fn passed(output: &str, check: &str) -> bool {
    line(output, check).is_some_and(|l| l.starts_with("pass"))
}

fn failed(output: &str, check: &str) -> bool {
    line(output, check).is_some_and(|l| l.starts_with("FAIL"))
}

/// The checks every driver can pass, a hand or not.
const RULES: [&str; 7] = [
    "ready",
    "camera cloud",
    "reply to move and open",
    "squeeze of a grasp not made answers lost",
    "command of a trial not started is ignored",
    "valid payloads",
    "clean stop on SIGTERM",
];

/// The checks only a driver that completes a close can pass.
const GRASP: [&str; 6] = [
    "reply to close-guarded",
    "tactile frames in lock-step",
    "reply to squeeze",
    "reply to lift",
    "reply to shake",
    "repeated command answered from the record",
];

fn passes_every_check(output: &str) {
    passes(output, &GRASP);
}

/// Every rule and the grasp checks `grasp` passed, and no other check ran.
fn passes(output: &str, grasp: &[&str]) {
    for check in RULES.iter().chain(grasp) {
        assert!(passed(output, check), "{check}:\n{output}");
    }
    assert!(
        output.contains("13 of 13 checks passed"),
        "a check ran that the test does not know:\n{output}"
    );
}

#[test]
fn the_simulator_and_the_replay_of_its_check_pass_every_check_of_the_driver_contract() {
    let sim = tempfile::tempdir().unwrap();
    let (ok, output) = driver_check_in(sim.path(), &["--record"], "glance-sim", &[], 60_000);
    assert!(ok, "{output}");
    passes_every_check(&output);

    let recording = sim.path().join("recording.mcap");
    assert!(
        output.contains(&format!("recording: {}", recording.display())),
        "{output}"
    );
    let replay = tempfile::tempdir().unwrap();
    let (ok, output) = driver_check_in(
        replay.path(),
        &[],
        "glance-replay",
        &["--recording", recording.to_str().unwrap()],
        60_000,
    );
    assert!(ok, "{output}");
    passes_every_check(&output);
}

#[test]
fn the_simulator_on_its_own_clock_keeps_the_contract_at_its_declared_rate() {
    let settings = concat!(env!("CARGO_MANIFEST_DIR"), "/../configs/sim-realtime.toml");
    let dir = tempfile::tempdir().unwrap();
    let (ok, output) = driver_check_in(
        dir.path(),
        &["--rate-hz", "1000"],
        "glance-sim",
        &["--config", settings],
        60_000,
    );
    assert!(ok, "{output}");
    let mut grasp = GRASP;
    grasp[1] = "tactile frames at the declared rate";
    passes(&output, &grasp);

    // The same driver is not lock-step at another declared rate.
    let (ok, output) = driver_check_in(
        dir.path().join("slow").as_path(),
        &["--rate-hz", "250"],
        "glance-sim",
        &["--config", settings],
        60_000,
    );
    assert!(!ok, "{output}");
    assert!(
        failed(&output, "tactile frames at the declared rate"),
        "{output}"
    );
}

/// The output of the check of the fixture's driver broken by `fault`, which must fail.
fn broken_driver(fault: &str) -> String {
    let (ok, output) = driver_check(
        "glance-fixture",
        &["broken-driver", "--fault", fault],
        2_000,
    );
    assert!(!ok, "{output}");
    output
}

#[test]
fn a_driver_that_never_answers_fails_the_reply_check() {
    let output = broken_driver("mute");
    assert!(
        passed(&output, "ready") && passed(&output, "camera cloud"),
        "{output}"
    );
    assert!(failed(&output, "reply to close-guarded"), "{output}");
    assert!(passed(&output, "clean stop on SIGTERM"), "{output}");
}

#[test]
fn a_driver_that_publishes_nan_fails_the_cloud_and_validation_checks() {
    let output = broken_driver("nan");
    assert!(failed(&output, "camera cloud"), "{output}");
    assert!(failed(&output, "valid payloads"), "{output}");
    assert!(output.contains("is not a finite number"), "{output}");
}

#[test]
fn the_readmes_minimal_driver_keeps_the_rules_a_driver_without_a_hand_can() {
    let (ok, output) = driver_check("glance-minimal-driver", &[], 5_000);
    // It refuses every pose, so no close completes; every rule it can keep, it keeps.
    assert!(!ok, "{output}");
    assert!(failed(&output, "reply to close-guarded"), "{output}");
    for check in RULES {
        assert!(passed(&output, check), "{check}:\n{output}");
    }
}
