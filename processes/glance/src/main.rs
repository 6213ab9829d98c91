//! `glance`: start, supervise and stop a Glance pipeline, and report its latency.

mod cli;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::Parser;
use cli::{Cli, Command, ExperimentCommand};
use glance_experiment::soak::{SoakOptions, soak};
use glance_experiment::{
    Config, ExperimentOutcome, ExperimentPlan, Overrides, RunOptions, Shard, Shrink,
    merge_experiments, rewrite_report, run_experiment,
};
use glance_report::markdown::trials_table;
use glance_runtime::RunFolder;
use glance_supervisor::bench;
use glance_supervisor::budget::Budget;
use glance_supervisor::check::{Verdict, check_processes};
use glance_supervisor::latency::{Latency, table};
use glance_supervisor::supervise::Ending;
use glance_trials::{TrialFlags, TrialSummary};

/// The latency pipeline used by `glance bench` when no config is given.
const LATENCY_CONFIG: &str = include_str!("../../../configs/latency.toml");
/// The exploration pipeline used by `glance run` when no config is given.
const EXPLORE_CONFIG: &str = include_str!("../../../configs/explore.toml");

fn main() -> ExitCode {
    glance_runtime::logging::init();
    match dispatch(Cli::parse().command) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// The config at `path`, or the built-in `text` (a copy of `name`) without one, changed by
/// `overrides`.
fn load_or_builtin(
    path: Option<PathBuf>,
    text: &str,
    name: &str,
    overrides: &Overrides,
) -> Result<Config> {
    Ok(match path {
        Some(path) => Config::load_with(&path, overrides)?,
        None => Config::parse_with(
            text,
            Path::new(&format!("<built-in {name}>")),
            Path::new("."),
            overrides,
        )?,
    })
}

fn dispatch(command: Command) -> Result<ExitCode> {
    match command {
        Command::Run {
            config,
            options,
            trials,
            recording,
        } => {
            let mut config = load_or_builtin(
                config,
                EXPLORE_CONFIG,
                "configs/explore.toml",
                &recording.overrides(),
            )?;
            if trials != TrialFlags::default() {
                let section = config
                    .trials
                    .as_ref()
                    .context("--objects, --methods, --trials, --attempts and --seed change the [trials] table, and this config has none")?;
                let changed = trials
                    .apply(section)
                    .map_err(|e| anyhow::anyhow!("{}: {}", e.key, e.problem))?;
                config.trials = Some(changed);
            }
            supervise(&config, options.into(), false)
        }
        Command::DriverCheck {
            exec,
            args,
            object,
            seed,
            timeout_ms,
            out,
            instance,
            rate_hz,
            record,
        } => {
            if let Some(rate) = rate_hz
                && !(rate.is_finite() && rate > 0.0)
            {
                anyhow::bail!("--rate-hz {rate}: give the driver's frame rate in hertz, above 0");
            }
            let settings = glance_conformance::CheckSettings {
                object,
                seed,
                reply_timeout: Duration::from_millis(timeout_ms),
                rate_hz,
                record,
                ..Default::default()
            };
            let instance =
                instance.unwrap_or_else(|| format!("driver-check-{}", std::process::id()));
            let out = out.unwrap_or_else(|| std::env::temp_dir().join(&instance));
            let driver = glance_conformance::DriverUnderTest { exec, args };
            let report = glance_conformance::check_driver(&driver, &settings, &out, &instance)?;
            println!("{report}");
            let folder = RunFolder::new(out);
            println!("driver log: {}", folder.log("driver").display());
            if record {
                println!("recording: {}", folder.recording(0).display());
            }
            Ok(if report.passed() {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            })
        }
        Command::Bench { config, options } => {
            let config = load_or_builtin(
                config,
                LATENCY_CONFIG,
                "configs/latency.toml",
                &Overrides::default(),
            )?;
            supervise(&config, options.into(), true)
        }
        Command::Experiment {
            merge: Some(ExperimentCommand::Merge { out, dirs }),
            ..
        } => {
            let outcome = merge_experiments(&out, &dirs)?;
            Ok(print_experiment(&outcome, None))
        }
        Command::Experiment {
            config,
            shrink,
            shard,
            out,
            instance,
            merge: None,
        } => {
            let config = config.context("an experiment needs its CONFIG")?;
            experiment(&config, &shrink, shard, out, instance.as_deref())
        }
        Command::Report { run_dir } => {
            let (path, trials) = rewrite_report(&run_dir)?;
            print_trials(&trials);
            println!("\nreport: {}", path.display());
            Ok(ExitCode::SUCCESS)
        }
        Command::Check { config } => {
            let loaded = Config::load(&config)?;
            let pipeline = &loaded.pipeline;
            println!("{}: ok. Start order:", config.display());
            for &i in &pipeline.start_order {
                let p = &pipeline.processes[i];
                let after: Vec<_> = p
                    .after
                    .iter()
                    .map(|&d| pipeline.processes[d].name.as_str())
                    .collect();
                println!(
                    "  {:<16} {:?} {}{}",
                    p.name,
                    p.role,
                    p.exec.display(),
                    if after.is_empty() {
                        String::new()
                    } else {
                        format!(" (after {})", after.join(", "))
                    }
                );
            }
            println!(
                "Topics (each process plays one role; it may open only its role's ports):\n{}",
                glance_supervisor::topics::table(&glance_supervisor::topics::graph()).aligned()
            );
            let mut refused = 0;
            println!("Settings, checked by each process (--check-config):");
            let objects = loaded
                .trials
                .as_ref()
                .map(|t| t.objects.clone())
                .unwrap_or_default();
            for c in check_processes(pipeline, &objects) {
                match c.verdict {
                    Verdict::Ok(said) => {
                        println!("  {:<16} ok  {}", c.name, said.replace('\n', "; "))
                    }
                    Verdict::Unchecked => {
                        println!("  {:<16} not checked (it takes no --check-config)", c.name)
                    }
                    Verdict::Refused(why) => {
                        refused += 1;
                        println!("  {:<16} REFUSED: {why}", c.name);
                    }
                }
            }
            Ok(if refused == 0 {
                ExitCode::SUCCESS
            } else {
                eprintln!("error: {refused} process(es) refuse their settings or objects");
                ExitCode::FAILURE
            })
        }
        Command::Soak {
            config,
            runs,
            seed,
            kills,
            out,
            instance,
            timeout_s,
        } => {
            let out = out.unwrap_or_else(|| {
                let stamp = jiff::Zoned::now().strftime("%Y%m%d-%H%M%S").to_string();
                PathBuf::from("soaks").join(stamp)
            });
            let options = SoakOptions {
                runs,
                seed,
                kills,
                out,
                instance,
                timeout: std::time::Duration::from_secs(timeout_s),
            };
            let report = soak(&config, &options)?;
            println!("{report}");
            Ok(if report.different.is_empty() {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            })
        }
        Command::Clean { instance } => {
            let instance = match instance {
                Some(name) => glance_runtime::Instance::new(&name)?,
                None => glance_runtime::Instance::from_env()?,
            };
            // Only between runs: a running pipeline holds the instance lock.
            let _lock = glance_runtime::InstanceLock::acquire(&instance, "glance clean")?;
            let done = glance_runtime::remove_stale_resources(&instance)?;
            if done.alive.is_empty() && done.failed == 0 {
                glance_runtime::remove_instance_files(&instance)?;
            }
            println!(
                "instance '{}': removed {} dead node(s), {} could not be removed; alive: {}",
                instance.name(),
                done.removed,
                done.failed,
                if done.alive.is_empty() {
                    "none".to_owned()
                } else {
                    done.alive.join(", ")
                }
            );
            Ok(if done.failed == 0 {
                ExitCode::SUCCESS
            } else {
                ExitCode::FAILURE
            })
        }
    }
}

fn experiment(
    config: &Path,
    shrink: &Shrink,
    shard: Option<Shard>,
    out: Option<PathBuf>,
    instance: Option<&str>,
) -> Result<ExitCode> {
    let loaded = Config::load(config)?;
    let plan = ExperimentPlan::new(
        &loaded.pipeline.section.name,
        loaded.trials.as_ref(),
        loaded.experiment.as_ref(),
        shrink,
    )?
    .sharded(shard);
    let dir = out.unwrap_or_else(|| {
        let stamp = jiff::Zoned::now().strftime("%Y%m%d-%H%M%S").to_string();
        let share = shard.map_or(String::new(), |s| format!("-shard{}of{}", s.index, s.count));
        PathBuf::from("experiments").join(format!("{stamp}-{}{share}", plan.name))
    });
    let started = std::time::Instant::now();
    let outcome = run_experiment(&loaded, &plan, &dir, instance)?;
    Ok(print_experiment(&outcome, Some(started.elapsed())))
}

/// Prints an experiment's tables, failures and missing trials; the exit code says how it ended.
fn print_experiment(outcome: &ExperimentOutcome, took: Option<Duration>) -> ExitCode {
    println!("\nTable I:\n{}", outcome.table);
    if let Some(ten) = &outcome.ten_grasps {
        println!("{ten}");
    }
    for failure in &outcome.failed {
        eprintln!("error: failed: {failure} (run the same command to try it again)");
    }
    if !outcome.missing.is_empty() && outcome.stopped.is_none() {
        eprintln!(
            "warning: {} trials have not finished: {}",
            outcome.missing.len(),
            outcome.missing.join(", ")
        );
    }
    println!(
        "{} of {} trials finished{}\nexperiment folder: {}",
        outcome.finished,
        outcome.planned,
        took.map_or(String::new(), |t| format!(
            "; {:.0} s this session",
            t.as_secs_f64()
        )),
        outcome.dir.display()
    );
    match &outcome.stopped {
        None => ExitCode::SUCCESS,
        Some(Ending::Interrupted(sig)) => {
            println!("interrupted by signal {sig}: run the same command to resume");
            ExitCode::from(128u8.saturating_add(*sig as u8))
        }
        Some(other) => {
            eprintln!("error: a lane stopped: {other:?}; run the same command to resume");
            ExitCode::FAILURE
        }
    }
}

/// The trials' summary lines.
fn print_trials(trials: &[TrialSummary]) {
    if !trials.is_empty() {
        println!("\nTrials:\n{}", trials_table(trials).aligned());
    }
}

/// Prints the latency table and the rejection counts.
fn print_latency(latency: &Latency) {
    let rows = latency.rows();
    if rows.is_empty() {
        println!("no latency was recorded");
    } else {
        println!(
            "\nPer-stage latency (microseconds):\n{}",
            table(&rows).aligned()
        );
    }
    for (topic, n) in &latency.rejected {
        println!("rejected payloads on {topic}: {n}");
    }
    if let Some(budget) = Budget::of(latency) {
        println!("\nBudget of a search attempt: {}", budget.line());
    }
}

fn supervise(config: &Config, options: RunOptions, with_bench: bool) -> Result<ExitCode> {
    let outcome = glance_experiment::run(config, &options).context("the run could not start")?;
    print_latency(&outcome.latency);
    print_trials(&outcome.trials);
    if with_bench {
        let rows = bench::rows(&outcome.latency);
        let table = bench::format_markdown(&rows);
        println!(
            "\nTransport comparison (ratios against the copying Unix socket, same run):\n{table}"
        );
        let folder = RunFolder::new(&outcome.run_dir);
        let path = folder.bench_md();
        std::fs::write(&path, &table).with_context(|| format!("writing {}", path.display()))?;
        let json = serde_json::to_string_pretty(&rows)?;
        std::fs::write(folder.bench_json(), json)?;
    }
    println!("\nrun folder: {}", outcome.run_dir.display());
    for failure in &outcome.failures {
        eprintln!("error: {failure}");
    }
    Ok(match outcome.ending {
        Ending::Completed if outcome.failures.is_empty() => ExitCode::SUCCESS,
        Ending::Completed => ExitCode::FAILURE,
        Ending::Interrupted(sig) => {
            println!("interrupted by signal {sig}");
            ExitCode::from(128u8.saturating_add(sig as u8))
        }
        Ending::Failed { process, reason } => {
            eprintln!("error: required process '{process}' failed: {reason}");
            ExitCode::FAILURE
        }
    })
}
