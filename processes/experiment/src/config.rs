//! A whole Glance config: the pipeline's processes (`glance-supervisor`), its trials
//! (`glance-trials`) and how `glance experiment` runs them, parsed strictly in one pass so an
//! error names the file, the line and the key.

use std::path::{Path, PathBuf};

use glance_recorder::RecorderSettings;
use glance_supervisor::config::{
    ConfigError, Invalid, Pipeline, PipelineSection, ProcessEntry, config_folder, parse_toml,
    read_config,
};
use glance_trials::{TrialsSection, check_object};
use serde::{Deserialize, Serialize};
use shared_types::Method;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigFile {
    pipeline: PipelineSection,
    #[serde(default)]
    process: Vec<ProcessEntry>,
    trials: Option<TrialsSection>,
    experiment: Option<ExperimentSection>,
    record: Option<RecorderSettings>,
}

/// The process the `[record]` table (or `--record`) adds to a pipeline.
pub const RECORDER: &str = "recorder";

/// Changes to a config's pipeline from the command line.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    /// Record the run (as a `[record]` table with these settings would).
    pub record: Option<RecorderSettings>,
    /// Play this recording back in the driver's place.
    pub replay: Option<Replay>,
}

/// `glance-replay` in place of a pipeline's driver.
#[derive(Debug, Clone, PartialEq)]
pub struct Replay {
    /// The recording (an MCAP file written by `glance-recorder`).
    pub recording: PathBuf,
    /// The process it replaces (the pipeline's driver).
    pub driver: String,
}

/// A checked config.
#[derive(Debug, Clone)]
pub struct Config {
    /// The processes and how to run them.
    pub pipeline: Pipeline,
    /// The trials to run, if the pipeline explores.
    pub trials: Option<TrialsSection>,
    /// How `glance experiment` runs them, if the config says.
    pub experiment: Option<ExperimentSection>,
}

impl Config {
    /// Reads and checks a config file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        Self::load_with(path, &Overrides::default())
    }

    /// Reads and checks a config file, changed by `overrides`.
    pub fn load_with(path: &Path, overrides: &Overrides) -> Result<Self, ConfigError> {
        Self::parse_with(&read_config(path)?, path, config_folder(path), overrides)
    }

    /// Parses and checks config text; `source` names it in errors, relative paths resolve
    /// against `base`.
    pub fn parse(text: &str, source: &Path, base: &Path) -> Result<Self, ConfigError> {
        Self::parse_with(text, source, base, &Overrides::default())
    }

    /// As [`Config::parse`], changed by `overrides`.
    pub fn parse_with(
        text: &str,
        source: &Path,
        base: &Path,
        overrides: &Overrides,
    ) -> Result<Self, ConfigError> {
        let file: ConfigFile = parse_toml(text, source)?;
        let mut entries = file.process.clone();
        if let Some(replay) = &overrides.replay {
            replay_in(&mut entries, replay).map_err(|e| e.in_file(source))?;
        }
        if let Some(record) = overrides.record.as_ref().or(file.record.as_ref()) {
            record
                .check()
                .map_err(|p| Invalid::new("record.mesh_grid", p).in_file(source))?;
            let mut args = record.args();
            if source.is_file() {
                let path = std::path::absolute(source).map_err(|e| {
                    Invalid::new("record", format!("cannot resolve the config's path: {e}"))
                        .in_file(source)
                })?;
                args.extend(["--pipeline-config".to_owned(), path.display().to_string()]);
            }
            if entries.iter().any(|p| p.name() == RECORDER) {
                return Err(Invalid::new(
                    "record",
                    format!("the pipeline has a process named '{RECORDER}' already"),
                )
                .in_file(source));
            }
            entries.push(ProcessEntry::new(RECORDER, "glance-recorder", args));
        }
        let pipeline = Pipeline::from_sections(file.pipeline, &entries, source, base)?;
        if let Some(t) = &file.trials {
            t.check().map_err(|e| e.in_file(source))?;
        }
        if let Some(e) = &file.experiment {
            if file.trials.is_none() {
                return Err(
                    Invalid::new("experiment", "an experiment needs a [trials] table")
                        .in_file(source),
                );
            }
            e.check().map_err(|e| e.in_file(source))?;
        }
        Ok(Self {
            pipeline,
            trials: file.trials,
            experiment: file.experiment,
        })
    }
}

/// Puts `glance-replay` with `replay`'s recording in the place of `replay.driver`.
fn replay_in(entries: &mut [ProcessEntry], replay: &Replay) -> Result<(), Invalid> {
    let names: Vec<&str> = entries.iter().map(ProcessEntry::name).collect();
    let problem = format!(
        "the pipeline has no process '{}' to replace (its processes: {}); name the driver with --driver",
        replay.driver,
        names.join(", ")
    );
    let driver = entries
        .iter_mut()
        .find(|p| p.name() == replay.driver)
        .ok_or_else(|| Invalid::new("--driver", problem))?;
    let recording = std::path::absolute(&replay.recording)
        .map_err(|e| Invalid::new("--replay", e.to_string()))?;
    driver.run_instead(
        "glance-replay",
        vec!["--recording".to_owned(), recording.display().to_string()],
    );
    Ok(())
}

/// The `[experiment]` table: how `glance experiment` runs the trials (docs/design.md, section 5).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSection {
    /// Pipelines side by side, each under its own instance, taking trials from one queue.
    #[serde(default = "default_lanes")]
    pub lanes: u32,
    /// The attempts-to-N-grasps study, if any.
    pub ten_grasps: Option<TenGraspsSection>,
}

/// The `[experiment.ten_grasps]` table: attempts needed to find `grasps` grasps with PFC above
/// `pfc`, over `runs` trials per object and method of at most `cap` attempts each.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TenGraspsSection {
    /// The objects of the study (the paper's: chips can, pitcher, book).
    pub objects: Vec<String>,
    /// The methods it compares (default: the `[trials]` methods).
    #[serde(default)]
    pub methods: Option<Vec<Method>>,
    /// Runs per method.
    #[serde(default = "default_runs")]
    pub runs: u32,
    /// Attempts each run has at most.
    #[serde(default = "default_cap")]
    pub cap: u32,
    /// N, the grasps to find.
    #[serde(default = "default_grasps")]
    pub grasps: u32,
    /// A grasp counts when its PFC is above this.
    #[serde(default = "default_grasp_pfc")]
    pub pfc: f64,
}

fn default_lanes() -> u32 {
    1
}
fn default_runs() -> u32 {
    5
}
fn default_cap() -> u32 {
    300
}
fn default_grasps() -> u32 {
    10
}
fn default_grasp_pfc() -> f64 {
    0.8
}

/// Most pipelines an experiment runs side by side.
pub const MAX_LANES: u32 = 16;

impl ExperimentSection {
    /// The key and the problem of the first bad value.
    pub fn check(&self) -> Result<(), Invalid> {
        if !(1..=MAX_LANES).contains(&self.lanes) {
            return Err(Invalid::new(
                "experiment.lanes",
                format!("{} must be within 1..={MAX_LANES}", self.lanes),
            ));
        }
        if let Some(t) = &self.ten_grasps {
            if t.objects.is_empty() {
                return Err(Invalid::new(
                    "experiment.ten_grasps.objects",
                    "name at least one object",
                ));
            }
            for (i, object) in t.objects.iter().enumerate() {
                check_object(format!("experiment.ten_grasps.objects[{i}]"), object)?;
            }
            if t.methods.as_ref().is_some_and(Vec::is_empty) {
                return Err(Invalid::new(
                    "experiment.ten_grasps.methods",
                    "name at least one method (or leave it out for the [trials] methods)",
                ));
            }
            if t.runs == 0 || t.cap == 0 || t.grasps == 0 {
                return Err(Invalid::new(
                    "experiment.ten_grasps",
                    "runs, cap and grasps must be at least 1",
                ));
            }
            if !(t.pfc > 0.0 && t.pfc < 1.0) {
                return Err(Invalid::new(
                    "experiment.ten_grasps.pfc",
                    format!("{} must be within (0, 1)", t.pfc),
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const HEAD: &str = "[pipeline]\nname = \"t\"\n[[process]]\nname = \"a\"\nexec = \"/bin/sh\"\n";

    fn parse(text: &str) -> Result<Config, ConfigError> {
        Config::parse(text, Path::new("test.toml"), Path::new("/"))
    }

    #[test]
    fn trials_are_checked_and_planned_for_every_object_and_method() {
        let text = format!(
            "{HEAD}[trials]\nobjects = [\"softball\", \"book\"]\nmethods = [\"bo\", \"baseline\"]\ntrials = 2\nattempts = 15\nseed = 10\n"
        );
        let c = parse(&text).unwrap();
        let plan = glance_trials::plan(c.trials.as_ref().unwrap());
        assert_eq!(plan.len(), 8);
        assert_eq!((plan[0].trial, plan[0].seed, plan[0].attempts), (1, 11, 15));
        assert_eq!(
            (plan[7].object.as_str(), plan[7].method),
            ("book", Method::Baseline)
        );
        let bad = |trials: &str| {
            parse(&format!("{HEAD}[trials]\n{trials}\n"))
                .unwrap_err()
                .to_string()
        };
        let e = bad("objects = [\"softball\"]\nmethods = [\"bayes\"]");
        assert!(
            e.starts_with("test.toml:")
                && e.contains("methods")
                && e.contains("unknown method 'bayes': use \"bo\" or \"baseline\""),
            "{e}"
        );
        let e = bad("objects = []");
        assert!(e.contains("trials.objects"), "{e}");
        let e = bad("objects = [\"a\"]\nattempts = 0");
        assert!(e.contains("attempts"), "{e}");
        let e = bad("objects = [\"a\"]\nattempt = 3");
        assert!(e.contains("attempt"), "{e}");
    }

    #[test]
    fn unknown_tables_and_experiments_without_trials_are_refused() {
        let e = parse(&format!("{HEAD}[trial]\nobjects = [\"a\"]\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown field `trial`"), "{e}");
        let e = parse(&format!("{HEAD}[experiment]\nlanes = 2\n"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("needs a [trials] table"), "{e}");
        let e = parse(&format!(
            "{HEAD}[trials]\nobjects = [\"a\"]\n[experiment]\nlanes = 99\n"
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("experiment.lanes"), "{e}");
    }

    #[test]
    fn a_bare_file_name_resolves_against_the_current_folder() {
        assert_eq!(config_folder(Path::new("bo.toml")), Path::new("."));
        assert_eq!(
            config_folder(Path::new("configs/bo.toml")),
            Path::new("configs")
        );
    }
}
