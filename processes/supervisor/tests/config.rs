//! The pipeline config of processes: dependency order, and every bad key, name, number and
//! reference refused with the file and the key.

use std::path::Path;

use glance_supervisor::config::{
    ConfigError, Pipeline, PipelineSection, ProcessEntry, Restart, RestartPolicy, parse_toml,
};
use serde::Deserialize;
/// A config file of processes only.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigFile {
    pipeline: PipelineSection,
    #[serde(default)]
    process: Vec<ProcessEntry>,
}

fn parse(text: &str) -> Result<Pipeline, ConfigError> {
    let source = Path::new("test.toml");
    let file: ConfigFile = parse_toml(text, source)?;
    Pipeline::from_sections(file.pipeline, &file.process, source, Path::new("/"))
}

const HEAD: &str = "[pipeline]\nname = \"t\"\n";

fn process(name: &str, extra: &str) -> String {
    format!("[[process]]\nname = \"{name}\"\nexec = \"/bin/sh\"\n{extra}\n")
}

#[test]
fn orders_by_dependencies() {
    let text = format!(
        "{HEAD}{}{}{}",
        process("c", "after = [\"b\"]"),
        process("a", ""),
        process("b", "after = [\"a\"]")
    );
    let p = parse(&text).unwrap();
    let names: Vec<_> = p
        .start_order
        .iter()
        .map(|&i| p.processes[i].name.as_str())
        .collect();
    assert_eq!(names, ["a", "b", "c"]);
}

fn error_of(text: &str) -> String {
    parse(text).unwrap_err().to_string()
}

#[test]
fn unknown_key_names_file_and_key() {
    let e = error_of(&format!("{HEAD}{}", process("a", "colour = \"red\"")));
    assert!(e.starts_with("test.toml:"), "{e}");
    assert!(e.contains("unknown field `colour`"), "{e}");
}

#[test]
fn missing_executable_is_named() {
    let e = error_of(&format!(
        "{HEAD}[[process]]\nname = \"a\"\nexec = \"/nonexistent/glance-x\"\n"
    ));
    assert!(e.contains("process[0] 'a'.exec"), "{e}");
    assert!(e.contains("/nonexistent/glance-x"), "{e}");
}

#[test]
fn cycle_is_reported_with_its_members() {
    let text = format!(
        "{HEAD}{}{}{}",
        process("a", "after = [\"c\"]"),
        process("b", "after = [\"a\"]"),
        process("c", "after = [\"b\"]")
    );
    let e = error_of(&text);
    assert!(e.contains("dependency cycle"), "{e}");
    assert!(e.contains("a") && e.contains("b") && e.contains("c"), "{e}");
}

#[test]
fn bad_numbers_and_references_are_refused() {
    for (extra, key) in [
        ("ready_timeout_ms = 0", "ready_timeout_ms"),
        (
            "[process.restart]\nbackoff_ms = 500\nbackoff_max_ms = 100",
            "restart.backoff_max_ms",
        ),
        ("[process.restart]\nbackoff_ms = 0", "restart.backoff_ms"),
        ("after = [\"ghost\"]", "after"),
        ("slice_us = 50", "slice_us"),
        ("slice_us = 200000", "slice_us"),
        (
            "slice_us = 100\nenv = { GLANCE_SLICE_US = \"300\" }",
            "'a'.env",
        ),
        ("after = [\"a\"]", "after"),
    ] {
        let e = error_of(&format!("{HEAD}{}", process("a", extra)));
        assert!(e.contains(key), "{extra:?} should name {key}: {e}");
    }
    let e = error_of(&format!(
        "{HEAD}{}",
        process("a", "[process.restart]\nmax_restarts = -1")
    ));
    assert!(e.contains("max_restarts"), "{e}");
    let e = error_of(
        "[pipeline]\nname = \"t\"\nstop_timeout_ms = 0\n[[process]]\nname = \"a\"\nexec = \"/bin/sh\"\n",
    );
    assert!(e.contains("pipeline.stop_timeout_ms"), "{e}");
}

#[test]
fn a_slice_reaches_the_process_through_its_environment() {
    let p = parse(&format!(
        "{HEAD}{}{}",
        process("a", "slice_us = 100"),
        process("b", "")
    ))
    .unwrap();
    let slice = |i: usize| {
        p.processes[i]
            .env
            .get(glance_runtime::sched::SLICE_US)
            .cloned()
    };
    assert_eq!(slice(0).as_deref(), Some("100"));
    assert_eq!(slice(1), None);
}

#[test]
fn duplicate_and_bad_names_are_refused() {
    let e = error_of(&format!("{HEAD}{}{}", process("a", ""), process("a", "")));
    assert!(e.contains("used twice"), "{e}");
    let e = error_of(&format!("{HEAD}{}", process("a b", "")));
    assert!(e.contains("process[0].name"), "{e}");
    let e = error_of(HEAD);
    assert!(e.contains("no [[process]]"), "{e}");
}

#[test]
fn backoff_doubles_up_to_the_cap() {
    let r = Restart {
        policy: RestartPolicy::OnFailure,
        max_restarts: 5,
        window_ms: 60_000,
        backoff_ms: 100,
        backoff_max_ms: 350,
    };
    let ms: Vec<_> = (1..=4).map(|n| r.backoff(n).as_millis()).collect();
    assert_eq!(ms, [100, 200, 350, 350]);
}
