//! The run folder's layout: every file a process, the supervisor or the report leaves in a run
//! folder (`$GLANCE_RUN_DIR`) is named here, so writer and reader agree on it.

use std::path::{Path, PathBuf};

/// A run folder: one run of a pipeline, or several sessions of one resumed run.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunFolder {
    dir: PathBuf,
}

impl RunFolder {
    /// The run folder at `dir`.
    pub fn new(dir: impl Into<PathBuf>) -> Self {
        Self { dir: dir.into() }
    }

    /// The run folder named by `GLANCE_RUN_DIR`, when the supervisor set one.
    pub fn from_env() -> Option<Self> {
        std::env::var_os(crate::env::RUN_DIR).map(Self::new)
    }

    /// The folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Every attempt, hold test, summary and failure, one JSON line each, as it came.
    pub fn results(&self) -> PathBuf {
        self.dir.join("results.jsonl")
    }

    /// The trials of the run with their GPIS evolution.
    pub fn summary(&self) -> PathBuf {
        self.dir.join("summary.json")
    }

    /// The run itself: pipeline, config, instance, times, ending, topics.
    pub fn record(&self) -> PathBuf {
        self.dir.join("run.json")
    }

    /// The recording of the run (MCAP), when it records; `k` > 0 names the file a restarted
    /// recorder goes on in.
    pub fn recording(&self, k: usize) -> PathBuf {
        if k == 0 {
            self.dir.join("recording.mcap")
        } else {
            self.dir.join(format!("recording.{k}.mcap"))
        }
    }

    /// The live state of every process, rewritten when it changes.
    pub fn processes(&self) -> PathBuf {
        self.dir.join("processes.json")
    }

    /// The per-stage latency table, as CSV and as JSON.
    pub fn latency_csv(&self) -> PathBuf {
        self.dir.join("latency.csv")
    }

    /// The per-stage latency as JSON.
    pub fn latency_json(&self) -> PathBuf {
        self.dir.join("latency.json")
    }

    /// The transport comparison of `glance bench`, as markdown and as JSON.
    pub fn bench_md(&self) -> PathBuf {
        self.dir.join("bench.md")
    }

    /// The transport comparison as JSON.
    pub fn bench_json(&self) -> PathBuf {
        self.dir.join("bench.json")
    }

    /// The report that links everything else.
    pub fn report(&self) -> PathBuf {
        self.dir.join("report.md")
    }

    /// One log file per process (every start appends).
    pub fn logs(&self) -> PathBuf {
        self.dir.join("logs")
    }

    /// The log of process `process`.
    pub fn log(&self, process: &str) -> PathBuf {
        self.logs().join(format!("{process}.log"))
    }

    /// Where processes say they are ready (`<name>.<start>`).
    pub fn ready(&self) -> PathBuf {
        self.dir.join(".ready")
    }

    /// The latency histograms, one folder per session (`session-<k>`).
    pub fn metrics(&self) -> PathBuf {
        self.dir.join("metrics")
    }

    /// The metrics of session `k` (from 1).
    pub fn metrics_session(&self, k: usize) -> PathBuf {
        self.metrics().join(format!("session-{k}"))
    }

    /// The planner's journals (`trial-<n>.jsonl`).
    pub fn planner(&self) -> PathBuf {
        self.dir.join("planner")
    }

    /// The shape model's folder: its trial logs and the settings it ran with.
    pub fn gpis(&self) -> PathBuf {
        self.dir.join("gpis")
    }

    /// The settings the shape model ran with (TOML), so a report rebuilds exactly its models.
    pub fn gpis_settings(&self) -> PathBuf {
        self.gpis().join("settings.toml")
    }

    /// The true surface of `object` in the world frame (OBJ, metres), when the driver knows
    /// it (a simulator does; a hardware driver may not).
    pub fn truth_mesh(&self, object: &str) -> PathBuf {
        self.truths().join(format!("{object}.obj"))
    }

    /// How each finger's reflex met its contact in each close (`reflex_log::ReflexLine`).
    pub fn reflex(&self) -> PathBuf {
        self.dir.join("reflex.jsonl")
    }

    /// Every command the driver refused, with its cause (`refusal_log::RefusalLine`).
    pub fn refusals(&self) -> PathBuf {
        self.dir.join("refusals.jsonl")
    }

    /// The folder of the true surfaces (`<object>.obj`).
    pub fn truths(&self) -> PathBuf {
        self.dir.join("truth")
    }

    /// The report's plots, GPIS meshes (PLY) and pictures, relative to the run folder (the
    /// report links them so).
    pub fn plots() -> &'static Path {
        Path::new("plots")
    }

    /// The GPIS meshes (PLY).
    pub fn meshes() -> &'static Path {
        Path::new("meshes")
    }

    /// The pictures of the models (PNG).
    pub fn pictures() -> &'static Path {
        Path::new("pictures")
    }
}
