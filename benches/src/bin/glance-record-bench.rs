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

/// Records every payload of `topic` from `source` into `writer`, timing each.
fn record_all<T: Visualize>(
    source: &Recording,
    topic: &'static Topic<T>,
    writer: &mut RecordWriter,
) -> Result<Costs> {
    let mut ns = Vec::new();
    for (i, payload) in source.payloads(topic)?.iter().enumerate() {
        let started = Instant::now();
        writer.record(topic, payload, i as u64)?;
        ns.push(started.elapsed().as_nanos() as u64);
    }
    Ok(Costs {
        topic: topic.name,
        ns,
    })
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    let source = Recording::open(&cli.recording)?;
    let frames = source.messages(topics::TACTILE_FRAME.name).len().max(1);
    let dir = tempfile::tempdir()?;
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
        let mut writer =
            RecordWriter::create(&path, &settings, HandModel::sdh2()?, Default::default())?;
        // The trial starts first: a result's JSON names its trial's object and seed.
        let costs = [
            record_all(&source, &topics::TRIAL_CONTROL, &mut writer)?,
            record_all(&source, &topics::CAMERA_CLOUD, &mut writer)?,
            record_all(&source, &topics::HAND_COMMAND, &mut writer)?,
            record_all(&source, &topics::TACTILE_FRAME, &mut writer)?,
            record_all(&source, &topics::TACTILE_CONTACTS, &mut writer)?,
            record_all(&source, &topics::HAND_STATE, &mut writer)?,
            record_all(&source, &topics::GPIS_MODEL, &mut writer)?,
            record_all(&source, &topics::TRIAL_RESULT, &mut writer)?,
        ];
        writer.finish()?;
        for c in costs.iter().filter(|c| !c.ns.is_empty()) {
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
