//! `glance soak`: the same exploring pipeline run over and over while random processes are
//! killed with SIGKILL at random moments (the supervisor included: the run is then started
//! again into the same folder and resumes), each run's `results.jsonl` held against an
//! unfaulted reference. It measures the claim that faults change nothing.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use glance_runtime::RunFolder;
use glance_trials::results;

use crate::config::Config;

/// What the soak found.
#[derive(Debug, Default)]
pub struct SoakReport {
    /// Runs with kills.
    pub runs: u32,
    /// Kills by process name ("supervisor" for `glance` itself).
    pub kills: BTreeMap<String, u32>,
    /// Runs whose results.jsonl is the reference's, byte for byte.
    pub identical: u32,
    /// The folders of the runs that differ.
    pub different: Vec<PathBuf>,
}

impl std::fmt::Display for SoakReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let total: u32 = self.kills.values().sum();
        let by: Vec<String> = self.kills.iter().map(|(k, n)| format!("{k} {n}")).collect();
        writeln!(f, "runs: {}", self.runs)?;
        writeln!(f, "kills: {total} ({})", by.join(", "))?;
        writeln!(f, "identical to the unfaulted run: {}", self.identical)?;
        write!(f, "different: {}", self.different.len())?;
        for d in &self.different {
            write!(f, "\n  {}", d.display())?;
        }
        Ok(())
    }
}

/// How a soak runs.
#[derive(Debug, Clone)]
pub struct SoakOptions {
    /// Runs with kills.
    pub runs: u32,
    /// Seeds the choice of victims and moments (the pipeline's own seeds stay its config's).
    pub seed: u64,
    /// Kills per run at most.
    pub kills: u32,
    /// The soak folder (the reference run and one folder per run).
    pub out: PathBuf,
    /// The instance the runs use.
    pub instance: String,
    /// How long one run may take, restarts included.
    pub timeout: Duration,
}

/// A `glance run` of the config into `dir`.
fn start(config: &Path, dir: &Path, instance: &str) -> Result<Child> {
    Command::new(std::env::current_exe()?)
        .arg("run")
        .arg(config)
        .args(["--instance", instance, "--out"])
        .arg(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .context("starting glance run")
}

/// Attempt and hold-test records written so far: the moments kills are placed at.
fn records_in(dir: &Path) -> usize {
    results::read(&RunFolder::new(dir))
        .map(|lines| lines.iter().filter(|l| !l.is_summary()).count())
        .unwrap_or(0)
}

fn pid_of(dir: &Path, name: &str) -> Option<i32> {
    let text = std::fs::read_to_string(RunFolder::new(dir).processes()).ok()?;
    let all: serde_json::Value = serde_json::from_str(&text).ok()?;
    let p = all.as_array()?.iter().find(|p| p["name"] == name)?;
    (p["state"] == "running").then(|| p["pid"].as_i64().map(|p| p as i32))?
}

/// Runs the config into `dir` to its end, SIGKILLing `victims` (name, after how many
/// records) on the way; a killed supervisor is started again into the same folder.
fn run_with_kills(
    config: &Path,
    dir: &Path,
    options: &SoakOptions,
    mut victims: Vec<(String, usize)>,
    report: &mut SoakReport,
) -> Result<()> {
    let deadline = Instant::now() + options.timeout;
    let mut glance = start(config, dir, &options.instance)?;
    victims.sort_by_key(|v| v.1);
    let mut victims = victims.into_iter().peekable();
    loop {
        if Instant::now() > deadline {
            let _ = glance.kill();
            bail!(
                "{}: the run did not finish in {:?}",
                dir.display(),
                options.timeout
            );
        }
        if let Some(status) = glance.try_wait()? {
            if status.success() {
                return Ok(());
            }
            bail!("{}: glance run ended with {status}", dir.display());
        }
        let due = victims.peek().is_some_and(|(_, at)| records_in(dir) >= *at);
        if due {
            let (name, _) = victims.next().expect("peeked");
            let pid = if name == "supervisor" {
                Some(glance.id() as i32)
            } else {
                pid_of(dir, &name)
            };
            if let Some(pid) = pid {
                kill(Pid::from_raw(pid), Signal::SIGKILL)?;
                *report.kills.entry(name.clone()).or_default() += 1;
                if name == "supervisor" {
                    glance.wait()?;
                    glance = start(config, dir, &options.instance)?;
                }
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Runs the soak: one unfaulted reference run, then `runs` runs with kills.
pub fn soak(config: &Path, options: &SoakOptions) -> Result<SoakReport> {
    let loaded = Config::load(config)?;
    if loaded.trials.is_none() {
        bail!(
            "{}: a soak needs an exploring pipeline ([trials])",
            config.display()
        );
    }
    let names: Vec<String> = loaded
        .pipeline
        .processes
        .iter()
        .map(|p| p.name.clone())
        .chain(["supervisor".to_owned()])
        .collect();
    std::fs::create_dir_all(&options.out)?;
    let reference_dir = options.out.join("reference");
    let mut report = SoakReport::default();
    run_with_kills(config, &reference_dir, options, Vec::new(), &mut report)?;
    let reference = std::fs::read(RunFolder::new(&reference_dir).results())?;
    // Kills fall anywhere in the trial: pre-exploration, search and hold tests.
    let records = records_in(&reference_dir).max(2);
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    for run in 1..=options.runs {
        let dir = options.out.join(format!("run-{run}"));
        let victims = (0..rng.random_range(1..=options.kills.max(1)))
            .map(|_| {
                let name = names[rng.random_range(0..names.len())].clone();
                (name, rng.random_range(1..records))
            })
            .collect();
        run_with_kills(config, &dir, options, victims, &mut report)?;
        report.runs += 1;
        if std::fs::read(RunFolder::new(&dir).results())? == reference {
            report.identical += 1;
        } else {
            report.different.push(dir);
        }
        eprintln!("soak: run {run} of {} done", options.runs);
    }
    Ok(report)
}
