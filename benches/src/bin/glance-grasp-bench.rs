//! The grasp-physics bench: canonical grasps (a two-finger pinch of a box, a tripod on a
//! cylinder) over masses, friction coefficients and holding forces, each closed, squeezed,
//! lifted and shaken in the simulator, next to what Coulomb friction predicts; then the
//! simulator's speed. `replay` runs the hold tests of a run folder again with the
//! measurements of every finger, to see why a grasp failed.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use glance_kinematics::HandModel;
use glance_sim::bench::{CaseOutcome, Verdict, cases};
use glance_sim::{ObjectModel, ReflexAnswer, SimConfig, SimWorld};
use glance_tactile::{Extractor, TactileConfig};
use shared_types::{HoldLoads, TactileFrame};

#[derive(Parser)]
#[command(
    about = "Canonical grasps with Coulomb's answer, and hold tests replayed with the \
                   fingers' measurements"
)]
struct Cli {
    /// Simulator settings (default: the built-in ones, configs/sim.toml).
    #[arg(long)]
    sim_config: Option<PathBuf>,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Every canonical case at the holding force (the default command).
    Cases {
        /// Holding force per finger, newtons (default: the simulator's).
        #[arg(long)]
        force: Option<f64>,
    },
    /// The hold tests of a run folder's results.jsonl, made again with diagnostics.
    Replay {
        /// The run folder (with results.jsonl).
        run: PathBuf,
    },
}

fn reflex(ex: &Extractor) -> impl FnMut(&TactileFrame) -> Option<ReflexAnswer> + '_ {
    let mut seq = 0;
    move |frame| {
        seq += 1;
        Some(ReflexAnswer {
            seq,
            contacts: ex.extract(frame),
            missed: 0,
        })
    }
}

fn loads_line(name: &str, loads: &HoldLoads) -> String {
    let fingers: Vec<String> = loads
        .fingers
        .iter()
        .map(|f| {
            format!(
                "{:4.1}/{:4.1} N (peak {:5.1} N, {:3.2}/{:3.2} N m) {:3.0}% slid {:5.1} mm pen {:3.1} mm",
                f.normal_force,
                f.tangential_force,
                f.peak_normal_force,
                f.joint_torques[0],
                f.joint_torques[1],
                f.contact_time * 100.0,
                f.slip_distance * 1e3,
                f.penetration * 1e3
            )
        })
        .collect();
    format!(
        "  {name:<7} capacity {:5.1} N / weight {:5.1} N | {}",
        loads.friction_capacity,
        loads.weight,
        fingers.join(" | ")
    )
}

fn run_cases(config: &SimConfig, force: f64) -> Result<()> {
    let model = HandModel::sdh2()?;
    let ex = Extractor::new(TactileConfig::default(), &model);
    println!(
        "| grip | mass kg | friction | capacity/weight | Coulomb | lift mm | shake mm | sim | agrees |"
    );
    println!("|---|---:|---:|---:|---|---:|---:|---|---|");
    let (mut agree, mut claims, mut steps) = (0, 0, 0u64);
    let mut close_times = Vec::new();
    let started = Instant::now();
    for case in cases(force) {
        let mut answer = reflex(&ex);
        let t = Instant::now();
        let out: CaseOutcome = case.run(config, model.clone(), &mut answer)?;
        let held = out.held();
        let verdict = case.verdict();
        let agrees = match verdict {
            Verdict::Holds => Some(held),
            Verdict::Slips => Some(!held),
            Verdict::Marginal => None,
        };
        if let Some(a) = agrees {
            claims += 1;
            agree += usize::from(a);
        }
        steps += u64::from(out.steps);
        close_times.push(out.close_wall.as_secs_f64() * 1e3);
        println!(
            "| {} | {:.1} | {:.1} | {:.2} | {:?} | {:.1} | {:.1} | {} | {} |",
            case.grip.name(),
            case.mass_kg,
            case.friction,
            case.capacity() / case.weight(),
            verdict,
            out.lift.displacement * 1e3,
            out.shake.displacement * 1e3,
            if held { "holds" } else { "drops" },
            agrees.map_or("-", |a| if a { "yes" } else { "NO" }),
        );
        eprintln!(
            "{} {:.0} ms",
            case.grip.name(),
            t.elapsed().as_secs_f64() * 1e3
        );
        for (name, loads) in [
            ("squeeze", &out.squeeze),
            ("lift", &out.lift.loads),
            ("shake", &out.shake.loads),
        ] {
            eprintln!("{}", loads_line(name, loads));
        }
    }
    close_times.sort_by(f64::total_cmp);
    let wall = started.elapsed().as_secs_f64();
    println!();
    println!("Coulomb's answer matched in {agree} of {claims} cases that it decides.");
    println!(
        "Simulator speed: {:.0} physics steps/s over {} steps; guarded close median {:.1} ms.",
        steps as f64 / wall,
        steps,
        close_times[close_times.len() / 2]
    );
    Ok(())
}

fn replay(config: &SimConfig, run: &std::path::Path) -> Result<()> {
    let model = HandModel::sdh2()?;
    let ex = Extractor::new(TactileConfig::default(), &model);
    let path = run.join("results.jsonl");
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    for (n, line) in text.lines().enumerate() {
        let value: serde_json::Value = serde_json::from_str(line)
            .with_context(|| format!("{} line {}", path.display(), n + 1))?;
        if value["kind"] != "hold" {
            continue;
        }
        let object = value["object"].as_str().unwrap_or_default();
        let query: Vec<f64> = serde_json::from_value(value["query"].clone())
            .with_context(|| format!("{} line {}: query", path.display(), n + 1))?;
        let Ok(query) = <[f64; shared_types::QUERY_DIM]>::try_from(query) else {
            bail!(
                "{} line {}: the query is not 12 numbers",
                path.display(),
                n + 1
            );
        };
        let object_model = ObjectModel::named(object, config)?;
        let mut world = SimWorld::new(config.clone(), model.clone(), object_model, 1)?;
        let target = model.target_for(&query);
        let mut frame: Box<TactileFrame> = bytemuck::zeroed_box();
        let mut answer = reflex(&ex);
        let close = world.close_guarded(
            &target.wrist,
            &target.solution.joints,
            &mut frame,
            &mut answer,
        );
        let Ok(close) = close else {
            println!("{object} attempt {}: infeasible", value["attempt"]);
            continue;
        };
        let force = world.config.hold.holding_force;
        let squeeze = world.squeeze(force);
        let lift = world.lift();
        let shake = world.shake();
        println!(
            "{object} attempt {} pfc {}: first contacts {:?}, lift {:.1} mm {}, shake {:.1} mm {}",
            value["attempt"],
            value["pfc"],
            close.first_contact,
            lift.displacement * 1e3,
            if lift.held { "held" } else { "dropped" },
            shake.displacement * 1e3,
            if shake.held { "held" } else { "dropped" },
        );
        for (name, loads) in [
            ("squeeze", &squeeze),
            ("lift", &lift.loads),
            ("shake", &shake.loads),
        ] {
            println!("{}", loads_line(name, loads));
        }
    }
    Ok(())
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    let config: SimConfig = glance_runtime::load_settings(cli.sim_config.as_deref())?;
    match cli.command.unwrap_or(Command::Cases { force: None }) {
        Command::Cases { force } => run_cases(&config, force.unwrap_or(config.hold.holding_force)),
        Command::Replay { run } => replay(&config, &run),
    }
}
