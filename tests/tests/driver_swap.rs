//! Swapping the driver: the README's minimal driver, in the driver role of a real pipeline,
//! runs a trial to its summary; the README quotes that very file.

use std::time::Duration;

use glance_tests::{Pipeline, binary, unique_instance};

#[test]
fn the_readmes_minimal_driver_runs_a_trial_to_its_summary() {
    let process = |name: &str, bin: &str, after: &str| {
        format!(
            "[[process]]\nname = \"{name}\"\nexec = \"{}\"\nafter = [{after}]\n",
            binary(bin).display()
        )
    };
    let config = [
        process("driver", "glance-minimal-driver", ""),
        process("gpis", "glance-gpis", ""),
        process("planner", "glance-planner", "\"driver\", \"gpis\""),
        "[trials]\nobjects = [\"ball\"]\nmethods = [\"baseline\"]\nattempts = 2\nseed = 1\n".into(),
    ]
    .concat();
    let mut pipeline = Pipeline::start(
        &unique_instance("minimal-driver"),
        "minimal-driver",
        &config,
        &["driver", "planner"],
    );
    let status = pipeline.wait_exit(Duration::from_secs(120));
    assert!(status.success(), "{}", pipeline.stderr());
    let results = std::fs::read_to_string(pipeline.run_dir().join("results.jsonl")).unwrap();
    let kinds: Vec<String> = results
        .lines()
        .map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            v["kind"].as_str().unwrap().to_owned()
        })
        .collect();
    assert_eq!(kinds, ["attempt", "attempt", "summary"], "{results}");
}

#[test]
fn the_readme_quotes_the_minimal_driver_as_it_is() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let readme = std::fs::read_to_string(format!("{root}/README.md")).unwrap();
    let driver =
        std::fs::read_to_string(format!("{root}/tests/src/bin/glance-minimal-driver.rs")).unwrap();
    assert!(
        readme.contains(&format!("```rust\n{driver}```")),
        "README.md must quote tests/src/bin/glance-minimal-driver.rs whole"
    );
}
