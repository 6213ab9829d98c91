//! The must-show run: BO explores the softball for 30 attempts (its pre-exploration included)
//! over the real processes with the shipped settings; the
//! best PFC is above 0, the shape model comes closer to the true surface, and the run folder
//! holds every file of the report, each linked from `report.md`.

use std::path::Path;
use std::time::Duration;

use glance_tests::{Pipeline, binary, shipped_exploration_config, unique_instance};
use serde_json::Value;

const TIMEOUT: Duration = Duration::from_secs(300);

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn files_in(dir: &Path, ext: &str) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n.ends_with(ext))
        .collect();
    names.sort();
    names
}

#[test]
fn a_short_exploration_finds_a_grasp_improves_the_shape_and_reports_it_all() {
    let instance = unique_instance("report");
    let config = shipped_exploration_config(
        "objects = [\"softball\"]\nmethods = [\"bo\"]\nattempts = 30\nseed = 1",
    );
    let mut pipeline = Pipeline::start(&instance, "report", &config, &["sim", "gpis", "planner"]);
    let status = pipeline.wait_exit(TIMEOUT);
    assert!(status.success(), "glance run ended with {status}");
    let run = pipeline.run_dir();

    let summary: Value = serde_json::from_str(&read(&run.join("summary.json"))).unwrap();
    let trial = &summary["trials"][0];
    assert!(trial["best_pfc"].as_f64().unwrap() > 0.0, "{trial}");
    let shape = &trial["shape"];
    let (first, last) = (
        shape["hausdorff_first_m"].as_f64().unwrap(),
        shape["hausdorff_last_m"].as_f64().unwrap(),
    );
    assert!(last < first, "Hausdorff went from {first} m to {last} m");
    assert!(shape["mean_variance_last"].as_f64().unwrap() > 0.0);

    for file in [
        "results.jsonl",
        "summary.json",
        "latency.csv",
        "latency.json",
        "run.json",
        "truth/softball.obj",
        "gpis/settings.toml",
    ] {
        assert!(run.join(file).is_file(), "{file} is missing");
    }
    assert!(read(&run.join("plots/trial-1.svg")).contains("<svg"));
    let png = std::fs::read(run.join("plots/trial-1.png")).unwrap();
    assert_eq!(&png[..4], b"\x89PNG");
    // First, middle and last attempt: three meshes and their three pictures.
    let meshes = files_in(&run.join("meshes"), ".ply");
    let pictures = files_in(&run.join("pictures"), ".png");
    assert_eq!(meshes.len(), 3, "{meshes:?}");
    assert_eq!(
        pictures,
        meshes
            .iter()
            .map(|m| m.replace(".ply", ".png"))
            .collect::<Vec<_>>()
    );
    for m in &meshes {
        let text = read(&run.join("meshes").join(m));
        assert!(text.starts_with("ply\n") && text.contains("property float quality"));
    }
    let report = read(&run.join("report.md"));
    let links: Vec<&str> = report
        .split("](")
        .skip(1)
        .map(|rest| &rest[..rest.find(')').unwrap()])
        .collect();
    for m in meshes.iter().map(|m| format!("meshes/{m}")) {
        assert!(links.contains(&m.as_str()), "report.md does not link {m}");
    }
    for link in &links {
        assert!(run.join(link).exists(), "report.md links a missing {link}");
    }

    // The report is made again from the run folder alone, to the same summary.
    let again = std::process::Command::new(binary("glance"))
        .arg("report")
        .arg(&run)
        .output()
        .unwrap();
    assert!(again.status.success(), "{again:?}");
    let rewritten: Value = serde_json::from_str(&read(&run.join("summary.json"))).unwrap();
    assert_eq!(rewritten, summary);
}
