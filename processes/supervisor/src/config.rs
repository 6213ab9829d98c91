//! The pipeline config: which processes make up the pipeline, how to start, check, restart and
//! stop them. Parsed strictly (unknown keys are refused) and checked as a whole (names,
//! dependencies, executables, numbers) before anything starts.

use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::exec::resolve_executable;

/// A config problem, naming the file and the key.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("{path}: cannot read: {source}")]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Parse { path: PathBuf, message: String },
    #[error("{path}: {key}: {problem}")]
    Invalid {
        path: PathBuf,
        key: String,
        problem: String,
    },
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
}

fn default_stop_timeout_ms() -> u64 {
    3000
}

/// When a process counts as ready.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Readiness {
    /// As soon as it has been spawned.
    Started,
    /// When it creates the file named by `GLANCE_READY_FILE` (after opening all its ports).
    Notify,
}

/// What a process is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Role {
    /// Runs as long as the pipeline does.
    Service,
    /// Finishes: when every job has exited successfully, the run is complete.
    Job,
}

/// When a process that exited is started again.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RestartPolicy {
    Never,
    /// After a non-zero exit or a death by signal.
    OnFailure,
    /// After any exit (a job's successful exit still completes it).
    Always,
}

/// The `[process.restart]` table.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Restart {
    #[serde(default = "default_policy")]
    pub policy: RestartPolicy,
    /// Restarts allowed within `window_ms`; one more failure within it is final (systemd's
    /// StartLimitBurst). Older restarts are forgotten, so a long run does not die of faults
    /// long past.
    #[serde(default = "default_max_restarts")]
    pub max_restarts: u32,
    /// The window of `max_restarts`, milliseconds (systemd's StartLimitIntervalSec).
    #[serde(default = "default_window_ms")]
    pub window_ms: u64,
    /// Wait before the first restart, milliseconds; doubled after each restart.
    #[serde(default = "default_backoff_ms")]
    pub backoff_ms: u64,
    /// Longest wait between restarts, milliseconds.
    #[serde(default = "default_backoff_max_ms")]
    pub backoff_max_ms: u64,
}

fn default_policy() -> RestartPolicy {
    RestartPolicy::OnFailure
}
fn default_max_restarts() -> u32 {
    3
}
fn default_window_ms() -> u64 {
    60_000
}
fn default_backoff_ms() -> u64 {
    100
}
fn default_backoff_max_ms() -> u64 {
    5000
}

impl Default for Restart {
    fn default() -> Self {
        Self {
            policy: default_policy(),
            max_restarts: default_max_restarts(),
            window_ms: default_window_ms(),
            backoff_ms: default_backoff_ms(),
            backoff_max_ms: default_backoff_max_ms(),
        }
    }
}

impl Restart {
    /// Back-off before restart number `n` (1-based): doubling from `backoff_ms`, capped.
    pub fn backoff(&self, n: u32) -> std::time::Duration {
        let factor = 1u64 << n.saturating_sub(1).min(20);
        std::time::Duration::from_millis(
            self.backoff_ms
                .saturating_mul(factor)
                .min(self.backoff_max_ms),
        )
    }
}

/// One `[[process]]` entry as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProcessEntry {
    name: String,
    exec: String,
    #[serde(default)]
    args: Vec<String>,
    #[serde(default)]
    env: BTreeMap<String, String>,
    #[serde(default)]
    after: Vec<String>,
    #[serde(default = "default_readiness")]
    ready: Readiness,
    #[serde(default = "default_ready_timeout_ms")]
    ready_timeout_ms: u64,
    #[serde(default = "default_role")]
    role: Role,
    #[serde(default = "default_required")]
    required: bool,
    #[serde(default)]
    restart: Restart,
}

fn default_readiness() -> Readiness {
    Readiness::Notify
}
fn default_ready_timeout_ms() -> u64 {
    10_000
}
fn default_role() -> Role {
    Role::Service
}
fn default_required() -> bool {
    true
}

/// The `[trials]` table: the exploration trials the supervisor runs on the pipeline, every
/// object with every method, `trials` times each.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrialsSection {
    pub objects: Vec<String>,
    /// "bo" and/or "baseline".
    #[serde(default = "default_methods")]
    pub methods: Vec<String>,
    /// Trials per object and method.
    #[serde(default = "default_trials")]
    pub trials: u32,
    /// N_STOP: attempts of the method per trial (BO's pre-exploration comes on top).
    #[serde(default = "default_attempts")]
    pub attempts: u32,
    /// Seed of the first trial; trial k uses seed + k.
    #[serde(default)]
    pub seed: u64,
}

fn default_methods() -> Vec<String> {
    vec!["bo".into()]
}
fn default_trials() -> u32 {
    1
}
fn default_attempts() -> u32 {
    60
}

/// The `[experiment]` table: how `glance experiment` runs the trials (DESIGN section 6).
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
/// `pfc`, over `runs` trials per method of at most `cap` attempts each.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TenGraspsSection {
    pub object: String,
    #[serde(default = "default_runs")]
    pub runs: u32,
    #[serde(default = "default_cap")]
    pub cap: u32,
    #[serde(default = "default_grasps")]
    pub grasps: u32,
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
    pub fn check(&self) -> Result<(), (String, String)> {
        if !(1..=MAX_LANES).contains(&self.lanes) {
            return Err((
                "experiment.lanes".into(),
                format!("{} must be within 1..={MAX_LANES}", self.lanes),
            ));
        }
        if let Some(t) = &self.ten_grasps {
            check_object("experiment.ten_grasps.object".into(), &t.object)?;
            if t.runs == 0 || t.cap == 0 || t.grasps == 0 {
                return Err((
                    "experiment.ten_grasps".into(),
                    "runs, cap and grasps must be at least 1".into(),
                ));
            }
            if !(t.pfc > 0.0 && t.pfc < 1.0) {
                return Err((
                    "experiment.ten_grasps.pfc".into(),
                    format!("{} must be within (0, 1)", t.pfc),
                ));
            }
        }
        Ok(())
    }
}

fn check_object(key: String, name: &str) -> Result<(), (String, String)> {
    if name.is_empty() || name.len() > shared_types::text::NAME_CAPACITY {
        return Err((
            key,
            format!(
                "'{name}' must have 1 to {} bytes",
                shared_types::text::NAME_CAPACITY
            ),
        ));
    }
    Ok(())
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConfigFile {
    pipeline: PipelineSection,
    #[serde(default)]
    process: Vec<ProcessEntry>,
    trials: Option<TrialsSection>,
    experiment: Option<ExperimentSection>,
}

/// A process ready to be spawned: executable resolved, dependencies as indices.
#[derive(Debug, Clone)]
pub struct ProcessSpec {
    pub name: String,
    pub exec: PathBuf,
    pub args: Vec<String>,
    pub env: BTreeMap<String, String>,
    /// Indices of the processes that must be ready first.
    pub after: Vec<usize>,
    pub ready: Readiness,
    pub ready_timeout: std::time::Duration,
    pub role: Role,
    pub required: bool,
    pub restart: Restart,
}

/// A checked pipeline.
#[derive(Debug, Clone)]
pub struct Pipeline {
    pub source: PathBuf,
    /// The config's folder (absolute): relative executables resolve against it, and every
    /// process runs in it, so a relative path in its `args` means what it means beside the
    /// config.
    pub base: PathBuf,
    pub section: PipelineSection,
    pub processes: Vec<ProcessSpec>,
    /// Indices in an order where every process comes after its dependencies.
    pub start_order: Vec<usize>,
    /// The trials to run, if the pipeline explores.
    pub trials: Option<TrialsSection>,
    /// How `glance experiment` runs them, if the config says.
    pub experiment: Option<ExperimentSection>,
}

impl Pipeline {
    /// Reads and checks a config file.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.to_owned(),
            source,
        })?;
        let base = path.parent().unwrap_or(Path::new("."));
        Self::parse(&text, path, base)
    }

    /// Parses and checks config text; `source` names it in errors, relative executables with
    /// a `/` resolve against `base`.
    pub fn parse(text: &str, source: &Path, base: &Path) -> Result<Self, ConfigError> {
        let base = &std::path::absolute(base).map_err(|source| ConfigError::Read {
            path: base.to_owned(),
            source,
        })?;
        let file: ConfigFile = toml::from_str(text).map_err(|e| ConfigError::Parse {
            path: source.to_owned(),
            message: e.to_string().trim_end().to_owned(),
        })?;
        let invalid = |key: String, problem: String| ConfigError::Invalid {
            path: source.to_owned(),
            key,
            problem,
        };
        check_name(&file.pipeline.name).map_err(|p| invalid("pipeline.name".into(), p))?;
        if let Some(instance) = &file.pipeline.instance {
            glance_runtime::Instance::new(instance)
                .map_err(|e| invalid("pipeline.instance".into(), e.to_string()))?;
        }
        if file.pipeline.stop_timeout_ms == 0 {
            return Err(invalid(
                "pipeline.stop_timeout_ms".into(),
                "must be at least 1".into(),
            ));
        }
        if file.process.is_empty() {
            return Err(invalid(
                "process".into(),
                "the pipeline has no [[process]] entries".into(),
            ));
        }

        let mut index = HashMap::new();
        for (i, p) in file.process.iter().enumerate() {
            check_name(&p.name)
                .map_err(|problem| invalid(format!("process[{i}].name"), problem))?;
            if index.insert(p.name.as_str(), i).is_some() {
                return Err(invalid(
                    format!("process[{i}].name"),
                    format!("'{}' is used twice", p.name),
                ));
            }
        }

        let mut processes = Vec::with_capacity(file.process.len());
        for (i, p) in file.process.iter().enumerate() {
            let key = |field: &str| format!("process[{i}] '{}'.{field}", p.name);
            let exec = resolve_executable(&p.exec, base)
                .map_err(|problem| invalid(key("exec"), problem))?;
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
            processes.push(ProcessSpec {
                name: p.name.clone(),
                exec,
                args: p.args.clone(),
                env: p.env.clone(),
                after,
                ready: p.ready,
                ready_timeout: std::time::Duration::from_millis(p.ready_timeout_ms),
                role: p.role,
                required: p.required,
                restart: r,
            });
        }
        if let Some(t) = &file.trials {
            if t.objects.is_empty() {
                return Err(invalid("trials.objects".into(), "names no object".into()));
            }
            if t.methods.is_empty() {
                return Err(invalid("trials.methods".into(), "names no method".into()));
            }
            for (i, m) in t.methods.iter().enumerate() {
                if shared_types::Method::from_label(m).is_none() {
                    return Err(invalid(
                        format!("trials.methods[{i}]"),
                        format!("unknown method '{m}': use \"bo\" or \"baseline\""),
                    ));
                }
            }
            for (i, o) in t.objects.iter().enumerate() {
                check_object(format!("trials.objects[{i}]"), o)
                    .map_err(|(key, problem)| invalid(key, problem))?;
            }
            if t.trials == 0 || t.attempts == 0 {
                return Err(invalid(
                    "trials".into(),
                    "trials and attempts must be at least 1".into(),
                ));
            }
        }
        if let Some(e) = &file.experiment {
            if file.trials.is_none() {
                return Err(invalid(
                    "experiment".into(),
                    "an experiment needs a [trials] table".into(),
                ));
            }
            e.check().map_err(|(key, problem)| invalid(key, problem))?;
        }
        let mut file = file;
        if let Some(urdf) = &mut file.pipeline.hand_urdf {
            *urdf = base.join(&*urdf);
            if !urdf.is_file() {
                return Err(invalid(
                    "pipeline.hand_urdf".into(),
                    format!("'{}' is not a file", urdf.display()),
                ));
            }
            // Every process that models the hand reads it from the environment.
            for p in &mut processes {
                p.env
                    .entry(glance_runtime::env::HAND_URDF.to_owned())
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
            section: file.pipeline,
            processes,
            start_order,
            trials: file.trials,
            experiment: file.experiment,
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

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Pipeline, ConfigError> {
        Pipeline::parse(text, Path::new("test.toml"), Path::new("/"))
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

    #[test]
    fn trials_are_checked_and_planned_for_every_object_and_method() {
        let text = format!(
            "{HEAD}{}[trials]\nobjects = [\"softball\", \"book\"]\nmethods = [\"bo\", \"baseline\"]\ntrials = 2\nattempts = 15\nseed = 10\n",
            process("a", "")
        );
        let p = parse(&text).unwrap();
        let plan = crate::trials::plan(p.trials.as_ref().unwrap());
        assert_eq!(plan.len(), 8);
        assert_eq!((plan[0].trial, plan[0].seed, plan[0].attempts), (1, 11, 15));
        assert_eq!(
            (plan[7].object.as_str(), plan[7].method.as_str()),
            ("book", "baseline")
        );
        let bad = |trials: &str| {
            parse(&format!("{HEAD}{}[trials]\n{trials}\n", process("a", "")))
                .unwrap_err()
                .to_string()
        };
        let e = bad("objects = [\"softball\"]\nmethods = [\"bayes\"]");
        assert!(
            e.contains("trials.methods[0]") && e.contains("bayes"),
            "{e}"
        );
        let e = bad("objects = []");
        assert!(e.contains("trials.objects"), "{e}");
        let e = bad("objects = [\"a\"]\nattempts = 0");
        assert!(e.contains("attempts"), "{e}");
        let e = bad("objects = [\"a\"]\nattempt = 3");
        assert!(e.contains("attempt"), "{e}");
    }
}
