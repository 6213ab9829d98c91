//! `glance-record-bench`: what recording costs. It reads the payloads of a recording (a run
//! with `--record`), writes them again with the recorder's writer under each compression, and
//! prints per topic the cost of one `record` call (the raw bytes, the Foxglove views, the
//! stamps' JSON, MCAP's chunking and compression) as p50 / p99 / p99.9, and the file's size.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Parser;
use glance_kinematics::HandModel;
use glance_recorder::visual::Visualize;
use glance_recorder::{Compression, RecordWriter, RecorderSettings, Recording};
use shared_types::{Topic, topics};

#[derive(Parser)]
#[command(
    about = "The recorder's cost per payload and the recording's size, per compression",
    long_about = "Reads the payloads of RECORDING (written by `glance run --record`), writes \
        them again with glance-recorder's writer under each compression (none, lz4, zstd) and \
        prints, per topic, the cost of recording one payload (p50, p99, p99.9 microseconds) \
        and the size of each file, in bytes per tactile frame too."
)]
struct Cli {
    /// A recording to take the payloads from.
    recording: PathBuf,
}

/// The cost of each `record` call of one topic, nanoseconds.
struct Costs {
    topic: &'static str,
    ns: Vec<u64>,
}

impl Costs {
    fn percentile(&self, p: f64) -> f64 {
        let mut sorted = self.ns.clone();
        sorted.sort_unstable();
        let i = ((sorted.len() as f64 - 1.0) * p).round() as usize;
        sorted.get(i).map_or(0.0, |&v| v as f64 / 1e3)
    }
}

/// Recording one payload again.
type Job<'a> = Box<dyn Fn(&mut RecordWriter) -> Result<(), glance_recorder::RecordError> + 'a>;

/// The payloads of `topic` in `source` as jobs, each with its log time.
fn jobs_of<'a, T: Visualize>(
    source: &Recording,
    topic: &'static Topic<T>,
    into: &mut Vec<(u64, &'static str, Job<'a>)>,
) -> Result<()> {
    let times = source.log_times(topic.name);
    for (payload, &at) in source.payloads(topic)?.into_iter().zip(times) {
        into.push((
            at,
            topic.name,
            Box::new(move |w| w.record(topic, &payload, at)),
        ));
    }
    Ok(())
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    let source = Recording::open(&cli.recording)?;
    let frames = source.messages(topics::TACTILE_FRAME.name).len().max(1);
    let dir = tempfile::tempdir()?;
    // The shape model's settings beside the recording (its run folder's), for the variance.
    let gpis_settings = cli
        .recording
        .parent()
        .map(|run| glance_runtime::RunFolder::new(run).gpis_settings())
        .filter(|p| p.exists());
    println!("{}: {} tactile frames\n", cli.recording.display(), frames);
    println!(
        "| compression | topic | payloads | p50 us | p99 us | p99.9 us |\n|---|---|---:|---:|---:|---:|"
    );
    let mut sizes = Vec::new();
    for compression in [Compression::None, Compression::Lz4, Compression::Zstd] {
        let settings = RecorderSettings {
            compression,
            ..RecorderSettings::default()
        };
        let path = dir.path().join(format!("{compression:?}.mcap"));
        let mut writer = RecordWriter::create(
            &path,
            &settings,
            HandModel::sdh2()?,
            gpis_settings.clone(),
            Default::default(),
        )?;
        // In the order recorded, so the rebuilt shape model follows the run as it did.
        let mut jobs = Vec::new();
        jobs_of(&source, &topics::TRIAL_CONTROL, &mut jobs)?;
        jobs_of(&source, &topics::CAMERA_CLOUD, &mut jobs)?;
        jobs_of(&source, &topics::HAND_COMMAND, &mut jobs)?;
        jobs_of(&source, &topics::TACTILE_FRAME, &mut jobs)?;
        jobs_of(&source, &topics::TACTILE_CONTACTS, &mut jobs)?;
        jobs_of(&source, &topics::HAND_STATE, &mut jobs)?;
        jobs_of(&source, &topics::GPIS_MODEL, &mut jobs)?;
        jobs_of(&source, &topics::TRIAL_RESULT, &mut jobs)?;
        jobs.sort_by_key(|(at, _, _)| *at);
        let mut costs: Vec<Costs> = Vec::new();
        for (_, topic, job) in &jobs {
            let started = Instant::now();
            job(&mut writer)?;
            let ns = started.elapsed().as_nanos() as u64;
            match costs.iter_mut().find(|c| c.topic == *topic) {
                Some(c) => c.ns.push(ns),
                None => costs.push(Costs {
                    topic,
                    ns: vec![ns],
                }),
            }
        }
        writer.finish()?;
        for c in &costs {
            println!(
                "| {compression:?} | {} | {} | {:.1} | {:.1} | {:.1} |",
                c.topic,
                c.ns.len(),
                c.percentile(0.5),
                c.percentile(0.99),
                c.percentile(0.999)
            );
        }
        let size = std::fs::metadata(&path)
            .with_context(|| format!("{}", path.display()))?
            .len();
        sizes.push((compression, size));
    }
    println!("\n| compression | file MB | bytes per tactile frame |\n|---|---:|---:|");
    for (compression, size) in sizes {
        println!(
            "| {compression:?} | {:.2} | {:.0} |",
            size as f64 / 1e6,
            size as f64 / frames as f64
        );
    }
    Ok(())
}
