//! The pipeline config: which processes make up the pipeline, how to start, check, restart and
//! stop them. Parsed strictly (unknown keys are refused) and checked as a whole (names,
//! dependencies, executables, numbers) before anything starts.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use serde::Deserialize;

use crate::exec::resolve_executable;

mod process;

pub use process::{ProcessEntry, Readiness, Restart, RestartPolicy, Role};

/// A config problem, naming the file and the key.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The config file cannot be read.
    #[error("{path}: cannot read: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The config is not valid TOML for its tables.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// toml's message, with the line and column.
        message: String,
    },
    /// A value is out of range or refers to nothing.
    #[error("{path}: {key}: {problem}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The key.
        key: String,
        /// What is wrong.
        problem: String,
    },
}

/// The key and the problem of a bad value, before the file is known.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Invalid {
    /// The key, e.g. `process[2] 'gpis'.after`.
    pub key: String,
    /// What is wrong with its value.
    pub problem: String,
}

impl Invalid {
    /// The problem `problem` of `key`.
    pub fn new(key: impl Into<String>, problem: impl Into<String>) -> Self {
        Self {
            key: key.into(),
            problem: problem.into(),
        }
    }

    /// The error naming the file `path` too.
    pub fn in_file(self, path: &Path) -> ConfigError {
        ConfigError::Invalid {
            path: path.to_owned(),
            key: self.key,
            problem: self.problem,
        }
    }
}

/// The `[pipeline]` table.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipelineSection {
    /// Name used for the run folder.
    pub name: String,
    /// iceoryx2 instance (prefix); the `--instance` flag and `GLANCE_INSTANCE` override it.
    #[serde(default)]
    pub instance: Option<String>,
    /// Grace between the stop signal and SIGKILL, milliseconds.
    #[serde(default = "default_stop_timeout_ms")]
    pub stop_timeout_ms: u64,
    /// The hand's URDF (relative: to the config's folder) for every process that models the
    /// hand; default the shipped `configs/sdh2.urdf`.
    #[serde(default)]
    pub hand_urdf: Option<PathBuf>,
    /// The URDF of the arm the hand is mounted on (relative: to the config's folder) for
    /// every process that models it (a simulator with `mount = "iiwa"`, a planner that keeps
    /// to the arm's reach); default the shipped `configs/iiwa7.urdf`.
    #[serde(default)]
    pub arm_urdf: Option<PathBuf>,
}

fn default_stop_timeout_ms() -> u64 {
    3000
}

/// Parses TOML text strictly into `T`, naming `source` (and toml's line and column) in the
/// error.
pub fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    source: &Path,
) -> Result<T, ConfigError> {
    toml::from_str(text).map_err(|e| ConfigError::Parse {
        path: source.to_owned(),
        message: e.to_string().trim_end().to_owned(),
    })
}

/// Reads a config file's text, naming it in the error.
pub fn read_config(path: &Path) -> Result<String, ConfigError> {
    std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
        path: path.to_owned(),
        source,
    })
}

/// The folder a config's relative paths mean something in: its parent, `.` for a bare file
/// name.
pub fn config_folder(path: &Path) -> &Path {
    match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent,
        _ => Path::new("."),
    }
}

/// A process ready to be spawned: executable resolved, dependencies as indices.
#[derive(Debug, Clone)]
pub struct ProcessSpec {
    /// The process's name (unique in the pipeline).
    pub name: String,
    /// Its executable, resolved.
    pub exec: PathBuf,
    /// Its arguments.
    pub args: Vec<String>,
    /// Variables added to its environment.
    pub env: BTreeMap<String, String>,
    /// Indices of the processes that must be ready first.
    pub after: Vec<usize>,
    /// When it counts as ready.
    pub ready: Readiness,
    /// How long it may take to be ready.
    pub ready_timeout: std::time::Duration,
    /// Service or job.
    pub role: Role,
    /// Whether its failure for good fails the run.
    pub required: bool,
    /// How it is restarted.
    pub restart: Restart,
}

/// A checked pipeline.
#[derive(Debug, Clone)]
pub struct Pipeline {
    /// The config file (or the built-in config's name).
    pub source: PathBuf,
    /// The config's folder (absolute): relative executables resolve against it, and every
    /// process runs in it, so a relative path in its `args` means what it means beside the
    /// config.
    pub base: PathBuf,
    /// The `[pipeline]` table.
    pub section: PipelineSection,
    /// The processes, in config order.
    pub processes: Vec<ProcessSpec>,
    /// Indices in an order where every process comes after its dependencies.
    pub start_order: Vec<usize>,
}

impl Pipeline {
    /// Checks the `[pipeline]` table and the `[[process]]` entries of the config `source`
    /// (the crate that owns the whole file parses it, with [`parse_toml`]); relative
    /// executables with a `/` resolve against `base`.
    pub fn from_sections(
        pipeline: PipelineSection,
        entries: &[ProcessEntry],
        source: &Path,
        base: &Path,
    ) -> Result<Self, ConfigError> {
        let base = &std::path::absolute(base).map_err(|source| ConfigError::Read {
            path: base.to_owned(),
            source,
        })?;
        let mut section = pipeline;
        let invalid = |key: String, problem: String| ConfigError::Invalid {
            path: source.to_owned(),
            key,
            problem,
        };
        check_name(&section.name).map_err(|p| invalid("pipeline.name".into(), p))?;
        if let Some(instance) = &section.instance {
            glance_runtime::Instance::new(instance)
                .map_err(|e| invalid("pipeline.instance".into(), e.to_string()))?;
        }
        if section.stop_timeout_ms == 0 {
            return Err(invalid(
                "pipeline.stop_timeout_ms".into(),
                "must be at least 1".into(),
            ));
        }
        if entries.is_empty() {
            return Err(invalid(
                "process".into(),
                "the pipeline has no [[process]] entries".into(),
            ));
        }

        let mut index = HashMap::new();
        for (i, p) in entries.iter().enumerate() {
            check_name(&p.name)
                .map_err(|problem| invalid(format!("process[{i}].name"), problem))?;
            if index.insert(p.name.as_str(), i).is_some() {
                return Err(invalid(
                    format!("process[{i}].name"),
                    format!("'{}' is used twice", p.name),
                ));
            }
        }

        let mut processes = Vec::with_capacity(entries.len());
        for (i, p) in entries.iter().enumerate() {
            let key = |field: &str| format!("process[{i}] '{}'.{field}", p.name);
            let exec = resolve_executable(&p.exec, base)
                .map_err(|problem| invalid(key("exec"), problem.to_string()))?;
            let mut after = Vec::with_capacity(p.after.len());
            for dep in &p.after {
                match index.get(dep.as_str()) {
                    Some(&j) if j == i => {
                        return Err(invalid(
                            key("after"),
                            "a process cannot wait for itself".into(),
                        ));
                    }
                    Some(&j) => after.push(j),
                    None => return Err(invalid(key("after"), format!("unknown process '{dep}'"))),
                }
            }
            if p.ready_timeout_ms == 0 {
                return Err(invalid(
                    key("ready_timeout_ms"),
                    "must be at least 1".into(),
                ));
            }
            let r = p.restart;
            if r.window_ms == 0 {
                return Err(invalid(
                    key("restart.window_ms"),
                    "must be at least 1".into(),
                ));
            }
            if r.backoff_ms == 0 {
                return Err(invalid(
                    key("restart.backoff_ms"),
                    "must be at least 1".into(),
                ));
            }
            if r.backoff_max_ms < r.backoff_ms {
                return Err(invalid(
                    key("restart.backoff_max_ms"),
                    format!(
                        "{} is below backoff_ms ({})",
                        r.backoff_max_ms, r.backoff_ms
                    ),
                ));
            }
            for name in p.env.keys() {
                if name.is_empty() || name.contains('=') || name.contains('\0') {
                    return Err(invalid(
                        key("env"),
                        format!("'{name}' is not a valid variable name"),
                    ));
                }
            }
            let mut env = p.env.clone();
            if let Some(slice) = p.slice_us {
                if !glance_runtime::sched::SLICES_US.contains(&slice) {
                    return Err(invalid(
                        key("slice_us"),
                        format!("{slice} is outside the kernel's 100..=100000 microseconds"),
                    ));
                }
                if env
                    .insert(
                        glance_runtime::sched::SLICE_US.to_owned(),
                        slice.to_string(),
                    )
                    .is_some()
                {
                    return Err(invalid(
                        key("env"),
                        format!(
                            "sets {} as well as slice_us: give one",
                            glance_runtime::sched::SLICE_US
                        ),
                    ));
                }
            }
            processes.push(ProcessSpec {
                name: p.name.clone(),
                exec,
                args: p.args.clone(),
                env,
                after,
                ready: p.ready,
                ready_timeout: std::time::Duration::from_millis(p.ready_timeout_ms),
                role: p.role,
                required: p.required,
                restart: r,
            });
        }
        for (urdf, key, var) in [
            (
                &mut section.hand_urdf,
                "pipeline.hand_urdf",
                glance_runtime::env::HAND_URDF,
            ),
            (
                &mut section.arm_urdf,
                "pipeline.arm_urdf",
                glance_runtime::env::ARM_URDF,
            ),
        ] {
            let Some(urdf) = urdf else { continue };
            *urdf = base.join(&*urdf);
            if !urdf.is_file() {
                return Err(invalid(
                    key.into(),
                    format!("'{}' is not a file", urdf.display()),
                ));
            }
            // Every process that models the hand (or the arm) reads it from the environment.
            for p in &mut processes {
                p.env
                    .entry(var.to_owned())
                    .or_insert_with(|| urdf.display().to_string());
            }
        }
        let start_order = topological_order(&processes).map_err(|cycle| {
            invalid(
                "process.after".into(),
                format!("dependency cycle: {}", cycle.join(" -> ")),
            )
        })?;
        Ok(Self {
            source: source.to_owned(),
            base: base.to_owned(),
            section,
            processes,
            start_order,
        })
    }
}

fn check_name(name: &str) -> Result<(), String> {
    if name.is_empty() || name.len() > 48 {
        return Err(format!("'{name}' must be 1-48 characters long"));
    }
    if !name
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
    {
        return Err(format!(
            "'{name}' may only hold letters, digits, '_' and '-'"
        ));
    }
    Ok(())
}

/// Kahn's algorithm, keeping config order among independent processes; on a cycle, returns
/// the names along it.
fn topological_order(processes: &[ProcessSpec]) -> Result<Vec<usize>, Vec<String>> {
    let n = processes.len();
    let mut placed = vec![false; n];
    let mut order = Vec::with_capacity(n);
    while order.len() < n {
        let next = (0..n).find(|&i| !placed[i] && processes[i].after.iter().all(|&d| placed[d]));
        match next {
            Some(i) => {
                placed[i] = true;
                order.push(i);
            }
            None => {
                // Walk unplaced dependencies until a process repeats: that is the cycle.
                let mut path = vec![
                    (0..n)
                        .find(|&i| !placed[i])
                        .expect("some process is unplaced"),
                ];
                loop {
                    let last = *path.last().expect("path is never empty");
                    let dep = *processes[last]
                        .after
                        .iter()
                        .find(|&&d| !placed[d])
                        .expect("an unplaced process waits for an unplaced one");
                    if let Some(pos) = path.iter().position(|&p| p == dep) {
                        let mut names: Vec<String> = path[pos..]
                            .iter()
                            .map(|&i| processes[i].name.clone())
                            .collect();
                        names.push(processes[dep].name.clone());
                        return Err(names);
                    }
                    path.push(dep);
                }
            }
        }
    }
    Ok(order)
}
