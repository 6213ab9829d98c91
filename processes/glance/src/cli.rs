//! The `glance` command line: its subcommands and their flags (clap), and how the flags
//! become run options.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use glance_experiment::{Overrides, Replay, RunOptions, Shard, Shrink};
use glance_recorder::RecorderSettings;
use glance_trials::TrialFlags;

#[derive(Parser)]
#[command(
    name = "glance",
    version,
    about = "Supervisor of the Glance grasp-exploration pipeline",
    long_about = "Supervisor of the Glance grasp-exploration pipeline.\n\n\
        Glance runs as independent processes (driver, tactile, GPIS, planner) that pass \
        fixed-layout buffers over iceoryx2 shared memory. `glance` starts them in dependency \
        order from a pipeline config, waits for each to report ready, restarts crashed ones, \
        forwards Ctrl-C, stops them all at the end and prints a per-stage latency table. \
        Every run writes a folder (default runs/<date-time>-<pipeline>/) with logs/, \
        latency.csv, latency.json, processes.json and run.json; an exploring run adds its \
        results, plots, GPIS meshes and pictures and report.md.",
    after_help = "Examples:\n  glance run                        explore the softball by touch (BO, 60 attempts)\n  \
        glance run --record               ... and record every topic to recording.mcap (Foxglove)\n  \
        glance run --replay runs/<run>/recording.mcap\n                                    \
        play a recording back in the driver's place\n  \
        glance bench                      compare iceoryx2 and a Unix socket\n  \
        glance run configs/latency.toml   supervise the pipeline in a config\n  \
        glance experiment configs/paper.toml --objects softball,book --trials 3 --attempts 20\n                                    \
        a shrunken run of the paper's protocol\n  \
        glance report runs/<run>          write a run folder's report again\n  \
        glance check configs/latency.toml validate a config and show the start order\n  \
        glance driver-check target/release/glance-sim   check a driver against the contract\n  \
        glance clean                      remove shared memory left by killed processes"
)]
pub(crate) struct Cli {
    #[command(subcommand)]
    pub(crate) command: Command,
}

#[derive(Subcommand)]
pub(crate) enum Command {
    /// Run the pipeline of CONFIG until its trials or jobs finish (or until Ctrl-C when it has
    /// neither). Without CONFIG: the built-in exploration (configs/explore.toml: BO, 60
    /// attempts on the softball).
    Run {
        /// Pipeline config (TOML: [pipeline], [[process]] and optional [trials] tables).
        config: Option<PathBuf>,
        #[command(flatten)]
        options: RunFlags,
        /// Objects, methods, trials, attempts and seed in place of the `[trials]` table's.
        #[command(flatten)]
        trials: TrialFlags,
        #[command(flatten)]
        recording: RecordingFlags,
    },
    /// Run the paper's protocol (docs/design.md, section 5): every object with every method, many
    /// trials, on several pipelines side by side; then Table I (Markdown and CSV), the
    /// attempts-to-10-grasps study and report.md. Run the same command with --out DIR again to
    /// resume an interrupted experiment: finished trials are not run again.
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Experiment {
        /// Experiment config: a pipeline with [trials] and [experiment] tables
        /// (configs/paper.toml has the paper's settings).
        #[arg(required = true)]
        config: Option<PathBuf>,
        #[command(flatten)]
        shrink: Shrink,
        /// Run only the K-th of N shares of the plan (every N-th trial from the K-th on), for
        /// machines that run apart; `glance experiment merge` joins the shards' folders.
        #[arg(long, value_name = "K/N")]
        shard: Option<Shard>,
        #[command(subcommand)]
        merge: Option<ExperimentCommand>,
        /// Experiment folder (default experiments/<date-time>-<name>/); an existing one is
        /// resumed.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Instance prefix of the lanes (lane k runs under <NAME>-l<k>).
        #[arg(long, value_name = "NAME")]
        instance: Option<String>,
    },
    /// Measure transport latency between real processes: a 64 KiB point-cloud hop and a
    /// tactile frame -> contacts round trip, over iceoryx2 (event-driven, and spinning before
    /// blocking) and over a copying Unix socket, with ratios against the socket.
    Bench {
        /// Benchmark pipeline config; default: the built-in one (configs/latency.toml).
        config: Option<PathBuf>,
        #[command(flatten)]
        options: RunFlags,
    },
    /// Write the report of a run folder again (plots, meshes, pictures, report.md,
    /// summary.json) from its results, shape-model logs and true meshes.
    Report {
        /// A run folder written by `glance run`.
        run_dir: PathBuf,
    },
    /// Check a pipeline config (keys, names, dependencies, executables, numbers), print the
    /// start order, and have every process check its own settings (--check-config; the
    /// driver also resolves and loads the trials' objects), without starting the pipeline.
    Check { config: PathBuf },
    /// Soak test: run an exploring config again and again while random processes (the
    /// supervisor included) are SIGKILLed at random moments, and count the runs whose
    /// results.jsonl is byte-identical to an unfaulted reference run.
    Soak {
        /// An exploring pipeline config (with [trials]); keep it short (e.g. 15 attempts).
        config: PathBuf,
        /// Faulted runs after the reference run.
        #[arg(long, default_value_t = 20)]
        runs: u32,
        /// Seed of the victims and moments.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Kills per run at most (at least one).
        #[arg(long, default_value_t = 3)]
        kills: u32,
        /// Folder of the runs (default soaks/<date-time>/).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Instance of the runs.
        #[arg(long, value_name = "NAME", default_value = "soak")]
        instance: String,
        /// Longest one run may take, seconds.
        #[arg(long, default_value_t = 600)]
        timeout_s: u64,
    },
    /// Run one driver executable alone against a scripted pipeline and check that it keeps
    /// the driver contract (docs/driver.md): readiness, the camera cloud, a reply to each
    /// command kind, tactile frames in lock-step, the recorded reply to a repeated command,
    /// `lost` for a grasp it did not make, a trial not started ignored, valid payloads, a
    /// clean stop on SIGTERM. Prints each check; exits 1 when one fails.
    DriverCheck {
        /// The driver executable (e.g. target/release/glance-sim).
        exec: PathBuf,
        /// Its arguments, after `--` (e.g. `-- --config configs/sim.toml`).
        #[arg(last = true)]
        args: Vec<String>,
        /// The object of the checked trial.
        #[arg(long, default_value = "softball")]
        object: String,
        /// The trial's seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Longest wait for a camera cloud or a reply, milliseconds.
        #[arg(long, default_value_t = 30_000)]
        timeout_ms: u64,
        /// Folder of the driver's run (logs, readiness); default a fresh temporary one.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// iceoryx2 instance of the check; default `driver-check-<pid>`.
        #[arg(long, value_name = "NAME")]
        instance: Option<String>,
        /// The driver streams tactile frames on its own clock at this rate (e.g. glance-sim with
        /// `[closing] clock = "realtime"`: 1000): the frames check measures the rate instead of
        /// lock-step.
        #[arg(long, value_name = "HZ")]
        rate_hz: Option<f64>,
        /// Record the check with glance-recorder into <out>/recording.mcap: glance-replay
        /// plays it back (`glance driver-check glance-replay -- --recording FILE`).
        #[arg(long)]
        record: bool,
    },
    /// Remove the shared memory and node records that dead processes left under an instance.
    Clean {
        /// Instance to clean; default GLANCE_INSTANCE, then `glance`.
        #[arg(long)]
        instance: Option<String>,
    },
}

#[derive(Subcommand)]
pub(crate) enum ExperimentCommand {
    /// Write Table I, the attempts-to-grasps study and report.md into OUT from the folders of
    /// an experiment's shards (`--shard K/N`), refusing folders of different plans and naming
    /// the trials that no folder has finished.
    Merge {
        /// Folder for the merged tables and report (created if missing).
        out: PathBuf,
        /// The shards' experiment folders.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
    },
}

/// Recording a run, and playing one back.
#[derive(Args)]
pub(crate) struct RecordingFlags {
    /// Record every topic of the run to <run folder>/recording.mcap (as a [record] table
    /// does; open it in Foxglove, play it back with --replay).
    #[arg(long)]
    record: bool,
    /// Play this recording back in the driver's place (glance-replay): the recorded camera
    /// clouds, tactile frames and replies for the live tactile, shape model and planner. A
    /// command that differs from the recorded one fails its trial, naming the attempt.
    #[arg(long, value_name = "RECORDING")]
    replay: Option<PathBuf>,
    /// The process --replay replaces.
    #[arg(long, value_name = "NAME", default_value = "sim", requires = "replay")]
    driver: String,
}

impl RecordingFlags {
    pub(crate) fn overrides(self) -> Overrides {
        Overrides {
            record: self.record.then(RecorderSettings::default),
            replay: self.replay.map(|recording| Replay {
                recording,
                driver: self.driver,
            }),
        }
    }
}

#[derive(Args)]
pub(crate) struct RunFlags {
    /// Run folder to write into (created if missing).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// iceoryx2 instance (shared-memory prefix); pipelines under different instances never
    /// see each other. Default: the config's, then GLANCE_INSTANCE, then `glance`.
    #[arg(long, value_name = "NAME")]
    instance: Option<String>,
}

impl From<RunFlags> for RunOptions {
    fn from(flags: RunFlags) -> Self {
        RunOptions {
            out: flags.out,
            instance: flags.instance,
            report: true,
            ..RunOptions::default()
        }
    }
}
