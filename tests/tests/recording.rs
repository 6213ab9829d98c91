//! Recording and replay over real processes: a run with a `[record]` table writes
//! `recording.mcap` (every topic byte for byte, and Foxglove's views of it); `glance run
//! --replay` plays it back with `glance-replay` in the simulator's place, for a live tactile
//! process, shape model and planner, and writes the same `results.jsonl` byte for byte; a
//! pipeline that asks what the recording does not have fails its trial, saying where.

use std::path::{Path, PathBuf};
use std::process::Output;

use foxglove::Decode;
use glance_recorder::Recording;
use glance_tests::{binary, exploration_config, shipped_exploration_config, unique_instance};
use shared_types::topics;

const TRIALS: &str = "objects = [\"softball\"]\nmethods = [\"bo\"]\nattempts = 15\nseed = 3";

/// `glance run CONFIG ARGS --out DIR/NAME --instance ...`, which must exit as `success` says.
fn glance_run(dir: &Path, config: &str, name: &str, args: &[&str], success: bool) -> PathBuf {
    let instance = unique_instance(name);
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, format!("[pipeline]\nname = \"{name}\"\n{config}")).unwrap();
    let out = dir.join(name);
    let Output {
        status,
        stdout,
        stderr,
    } = std::process::Command::new(binary("glance"))
        .arg("run")
        .arg(&path)
        .args(args)
        .arg("--out")
        .arg(&out)
        .arg("--instance")
        .arg(&*instance)
        .output()
        .unwrap();
    assert_eq!(
        status.success(),
        success,
        "glance run {name} ended with {status}\nstdout:\n{}\nstderr:\n{}",
        String::from_utf8_lossy(&stdout),
        String::from_utf8_lossy(&stderr)
    );
    out
}

fn results(run: &Path) -> String {
    std::fs::read_to_string(run.join("results.jsonl")).unwrap()
}

#[test]
fn a_recorded_run_replays_to_the_same_results_and_foxglove_can_read_it() {
    let dir = tempfile::tempdir().unwrap();
    let config = shipped_exploration_config(TRIALS);
    let recorded = glance_run(
        dir.path(),
        &format!("{config}\n[record]\ncompression = \"lz4\"\n"),
        "record",
        &[],
        true,
    );
    let file = recorded.join("recording.mcap");
    let replayed = glance_run(
        dir.path(),
        &config,
        "replay",
        &["--replay", file.to_str().unwrap()],
        true,
    );
    let lines = results(&recorded);
    assert_eq!(
        lines
            .lines()
            .filter(|l| l.contains("\"kind\":\"attempt\""))
            .count(),
        15
    );
    assert!(
        lines == results(&replayed),
        "the replay's results.jsonl differs from the recorded run's"
    );
    // The recorded true surface comes back too: the same report figures, Hausdorff included.
    let summary = |run: &Path| std::fs::read_to_string(run.join("summary.json")).unwrap();
    assert!(summary(&recorded).contains("hausdorff"));
    assert_eq!(summary(&recorded), summary(&replayed));

    // Read back: the totals, the raw channels, the views and their schemas.
    let recording = Recording::open(&file).unwrap();
    assert!(recording.finished());
    let totals = recording.metadata("glance.totals").unwrap();
    assert_eq!(totals["frames_missing"], "0");
    let about = recording.metadata("glance").unwrap();
    assert!(about["pipeline_config_text"].contains("[record]"));
    let channels = recording.channels();
    for topic in [
        topics::TRIAL_CONTROL.name,
        topics::CAMERA_CLOUD.name,
        topics::HAND_COMMAND.name,
        topics::HAND_STATE.name,
        topics::TACTILE_FRAME.name,
        topics::TACTILE_CONTACTS.name,
        topics::GPIS_MODEL.name,
        topics::TRIAL_RESULT.name,
    ] {
        let c = &channels[topic];
        assert_eq!(c.encoding, "glance-pod", "{topic}");
        assert_eq!(
            totals[&format!("messages/{topic}")],
            recording.messages(topic).len().to_string(),
            "{topic}"
        );
    }
    for (channel, schema) in [
        ("/camera/cloud", "foxglove.PointCloud"),
        ("/gpis/support", "foxglove.PointCloud"),
        ("/gpis/surface", "foxglove.SceneUpdate"),
        ("/gpis/uncertain", "foxglove.SceneUpdate"),
        ("/hand/contacts", "foxglove.SceneUpdate"),
        ("/tf", "foxglove.FrameTransforms"),
        ("/tactile/pads", "foxglove.RawImage"),
    ] {
        let c = &channels[channel];
        assert_eq!(c.schema.as_deref(), Some(schema), "{channel}");
        assert_eq!(c.schema_encoding.as_deref(), Some("protobuf"), "{channel}");
        assert_eq!(c.encoding, "protobuf", "{channel}");
    }
    for channel in ["/trial/result", "/latency"] {
        assert_eq!(channels[channel].encoding, "json", "{channel}");
    }

    // One view per payload, and the views say what the payloads say.
    let frames = recording.payloads(&topics::TACTILE_FRAME).unwrap();
    assert_eq!(recording.messages("/tactile/pads").len(), frames.len());
    let states = recording.payloads(&topics::HAND_STATE).unwrap();
    assert_eq!(recording.messages("/tf").len(), states.len());
    let models = recording.payloads(&topics::GPIS_MODEL).unwrap();
    assert_eq!(recording.messages("/gpis/surface").len(), models.len());
    let clouds = recording.payloads(&topics::CAMERA_CLOUD).unwrap();
    let cloud = foxglove::messages::PointCloud::decode(&recording.messages("/camera/cloud")[0][..])
        .unwrap();
    assert_eq!(cloud.data.len(), 12 * clouds[0].count as usize);
    let surface =
        foxglove::messages::SceneUpdate::decode(&recording.messages("/gpis/surface")[0][..])
            .unwrap();
    let triangles = &surface.entities[0].triangles[0];
    assert!(!triangles.points.is_empty() && triangles.points.len() % 3 == 0);
    // Every surface but at most a few (the topics come in their own order) is coloured by
    // the variance of the model rebuilt beside the recording.
    let coloured = recording
        .messages("/gpis/surface")
        .iter()
        .filter(|m| {
            let update = foxglove::messages::SceneUpdate::decode(&m[..]).unwrap();
            let t = &update.entities[0].triangles[0];
            !t.colors.is_empty() && t.colors.len() == t.points.len()
        })
        .count();
    assert!(
        coloured + 2 >= models.len(),
        "{coloured} of {} surfaces coloured",
        models.len()
    );
    let tf =
        foxglove::messages::FrameTransforms::decode(&recording.messages("/tf")[0][..]).unwrap();
    assert_eq!(tf.transforms.len(), 7, "the palm and two links per finger");
    let image =
        foxglove::messages::RawImage::decode(&recording.messages("/tactile/pads")[0][..]).unwrap();
    assert_eq!(image.data.len(), (image.step * image.height) as usize);
    let result_lines = recording.messages("/trial/result");
    assert_eq!(result_lines.len(), lines.lines().count());
    assert_eq!(
        std::str::from_utf8(&result_lines[0]).unwrap(),
        lines.lines().next().unwrap(),
        "the JSON of a result is its results.jsonl line"
    );
}

#[test]
fn a_replay_that_leaves_the_recording_fails_its_trial_saying_where() {
    let dir = tempfile::tempdir().unwrap();
    let trials = "objects = [\"softball\"]\nmethods = [\"bo\"]\nattempts = 6\nseed = 5";
    let recorded = glance_run(
        dir.path(),
        &shipped_exploration_config(trials),
        "record",
        &["--record"],
        true,
    );
    let file = recorded.join("recording.mcap");
    let replay = ["--replay", file.to_str().unwrap()];

    // Another seed: the trial is not the recorded one.
    let other_seed = glance_run(
        dir.path(),
        &shipped_exploration_config(&trials.replace("seed = 5", "seed = 6")),
        "other-seed",
        &replay,
        false,
    );
    let failed = results(&other_seed);
    assert!(
        failed.contains("\"kind\":\"failed\"")
            && failed.contains("trial 1: the pipeline starts softball with bo, seed 7")
            && failed.contains("the recording has softball with bo, seed 6"),
        "{failed}"
    );

    // Another planner (fewer prior grasps): its first query of its own is not recorded.
    let other_planner = glance_run(
        dir.path(),
        &exploration_config(dir.path(), trials),
        "other-planner",
        &replay,
        false,
    );
    let failed = results(&other_planner);
    let reason = failed
        .lines()
        .find(|l| l.contains("\"kind\":\"failed\""))
        .unwrap_or_else(|| panic!("no failed line in {failed}"));
    assert!(
        reason.contains("replay: trial 1, attempt ")
            && reason.contains("the command differs from the recorded one in "),
        "{reason}"
    );
}
