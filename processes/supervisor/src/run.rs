//! One supervised run of a pipeline's processes: the instance lock, stale resources, the run
//! folder, supervision with a [`Protocol`], and the latency and `run.json` written at the end.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use glance_runtime::{Instance, InstanceLock, ProcessContext, RunFolder, StaleCleanup};
use serde::{Deserialize, Serialize};
use shared_types::Stage;
use tracing::{info, warn};

use crate::child::RunPaths;
use crate::config::Pipeline;
use crate::latency::{Latency, LatencyError};
use crate::supervise::{Ending, Protocol, Supervisor};

/// Errors that prevent a run from starting or from recording how it went.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// A node or an instance cannot be made.
    #[error(transparent)]
    Runtime(#[from] glance_runtime::RuntimeError),
    /// The instance is held by another run.
    #[error(transparent)]
    Lock(#[from] glance_runtime::LockError),
    #[error(
        "instance '{instance}' has live node(s) of a process outside any pipeline: {nodes}. \
         Stop them, or pass --instance NAME to run beside them"
    )]
    /// Nodes of the instance are alive outside any pipeline.
    InstanceBusy {
        /// The instance.
        instance: String,
        /// The live nodes, with their pids.
        nodes: String,
    },
    /// A file of the run folder cannot be written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The latency cannot be merged.
    #[error("collecting metrics: {0}")]
    Metrics(#[from] LatencyError),
}

/// The [`RunError::Io`] of `path`.
pub fn io(path: &Path) -> impl FnOnce(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.to_owned(),
        source,
    }
}

/// `run.json`: what ran, where, when, and how it ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    /// The pipeline's name.
    pub pipeline: String,
    /// Its config file.
    pub config: PathBuf,
    /// The instance it ran under.
    pub instance: String,
    /// When it started (RFC 3339).
    pub started: String,
    /// When it finished (RFC 3339).
    pub finished: String,
    /// How it ended.
    pub ending: String,
    /// Rejected payloads per topic.
    pub rejected: BTreeMap<String, u64>,
    /// Who publishes and who subscribes each topic, by role.
    #[serde(default)]
    pub topics: Vec<crate::topics::TopicLine>,
}

impl RunRecord {
    /// Reads the `run.json` of `folder`.
    pub fn read(folder: &RunFolder) -> Option<Self> {
        let text = std::fs::read_to_string(folder.record()).ok()?;
        serde_json::from_str(&text).ok()
    }
}

/// The instance a run uses: flag, then config, then environment, then the default.
pub fn choose_instance(
    pipeline: &Pipeline,
    flag: Option<&str>,
) -> Result<Instance, glance_runtime::RuntimeError> {
    match flag.or(pipeline.section.instance.as_deref()) {
        Some(name) => Instance::new(name),
        None => Instance::from_env(),
    }
}

/// `runs/<date-time>-<name>/`, numbered when it exists.
pub fn default_run_dir(name: &str) -> PathBuf {
    let stamp = jiff::Zoned::now().strftime("%Y%m%d-%H%M%S").to_string();
    let base = PathBuf::from("runs").join(format!("{stamp}-{name}"));
    let mut dir = base.clone();
    let mut n = 2;
    while dir.exists() {
        dir = PathBuf::from(format!("{}-{n}", base.display()));
        n += 1;
    }
    dir
}

/// Removes the resources of dead nodes, waiting a few seconds for live ones to end: the
/// children of a supervisor that was killed end on their parent-death signal, just after it.
fn orphans_gone(instance: &Instance) -> Result<StaleCleanup, RunError> {
    let patience = std::time::Instant::now() + std::time::Duration::from_secs(5);
    loop {
        let cleanup = glance_runtime::remove_stale_resources(instance)?;
        if cleanup.alive.is_empty() || std::time::Instant::now() > patience {
            return Ok(cleanup);
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

/// A run being prepared or supervised: it holds the instance, so nothing else runs under it.
pub struct Run<'a> {
    pipeline: &'a Pipeline,
    instance: Instance,
    paths: RunPaths,
    started: jiff::Timestamp,
    /// The first node of the instance (it makes iceoryx2's node counter, which is made
    /// owner-only before any child joins).
    anchor: ProcessContext,
    _lock: InstanceLock,
}

impl<'a> Run<'a> {
    /// Locks `instance`, cleans the resources of dead nodes and creates the run folder.
    pub fn prepare(
        pipeline: &'a Pipeline,
        instance: Instance,
        run_dir: &Path,
    ) -> Result<Self, RunError> {
        let lock = InstanceLock::acquire(
            &instance,
            &format!("glance run {}", pipeline.source.display()),
        )?;
        let cleanup = orphans_gone(&instance)?;
        if cleanup.removed > 0 {
            info!(
                instance = instance.name(),
                "removed the resources of {} dead node(s)", cleanup.removed
            );
        }
        if !cleanup.alive.is_empty() {
            return Err(RunError::InstanceBusy {
                instance: instance.name().to_owned(),
                nodes: cleanup.alive.join(", "),
            });
        }
        let paths = RunPaths::create(run_dir, instance.name()).map_err(io(run_dir))?;
        let anchor = ProcessContext::new("glance", Stage::Supervisor, instance.clone())?;
        glance_runtime::restrict_instance_files(&instance)?;
        info!(
            pipeline = %pipeline.section.name,
            instance = instance.name(),
            "run folder {}",
            run_dir.display()
        );
        Ok(Self {
            pipeline,
            instance,
            paths,
            started: jiff::Timestamp::now(),
            anchor,
            _lock: lock,
        })
    }

    /// The instance the run holds.
    pub fn instance(&self) -> &Instance {
        &self.instance
    }

    /// The run folder (absolute).
    pub fn folder(&self) -> &RunFolder {
        &self.paths.folder
    }

    /// Supervises the processes until the end, polling `protocol` on every tick. Drop the
    /// protocol's nodes before [`Run::finish`], which removes the instance's files.
    pub fn supervise<P: Protocol>(&self, protocol: &mut P) -> Result<Ending, RunError> {
        let supervisor =
            Supervisor::new(self.pipeline, &self.paths).map_err(io(self.paths.run_dir()))?;
        Ok(supervisor.run(protocol))
    }

    /// Removes the instance's files, merges the latency of this session and writes it with
    /// `run.json`.
    pub fn finish(self, ending: &Ending) -> Result<Latency, RunError> {
        drop(self.anchor);
        let instance = &self.instance;
        match glance_runtime::remove_instance_files(instance) {
            Ok(true) => {}
            Ok(false) => warn!(
                instance = instance.name(),
                "a node of the instance is still alive: its files stay (glance clean removes them)"
            ),
            Err(e) => warn!(
                instance = instance.name(),
                "cleaning the instance's files: {e}"
            ),
        }
        let folder = &self.paths.folder;
        let latency = Latency::collect(&self.paths.metrics_dir)?;
        latency.write(folder).map_err(io(folder.dir()))?;
        let record = RunRecord {
            pipeline: self.pipeline.section.name.clone(),
            config: self.pipeline.source.clone(),
            instance: instance.name().to_owned(),
            started: self.started.to_string(),
            finished: jiff::Timestamp::now().to_string(),
            ending: format!("{ending:?}"),
            rejected: latency.rejected.clone(),
            topics: crate::topics::graph(),
        };
        let path = folder.record();
        std::fs::write(
            &path,
            serde_json::to_string_pretty(&record).expect("a run record serialises"),
        )
        .map_err(io(&path))?;
        Ok(latency)
    }
}
