//! The per-stage latency table: every process's histograms merged by stage name, printed and
//! written to the run folder as CSV and JSON.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

use glance_runtime::metrics::new_histogram;
use glance_runtime::{CpuUsage, MetricsDump, RunFolder};
use hdrhistogram::Histogram;
use serde::Serialize;

use crate::text_table::{Align, TextTable};

/// Why the histograms of a run could not be merged.
#[derive(Debug, thiserror::Error)]
pub enum LatencyError {
    /// The metrics folder cannot be read.
    #[error(transparent)]
    Load(#[from] glance_runtime::RuntimeError),
    /// A histogram does not decode.
    #[error(transparent)]
    Histogram(#[from] glance_runtime::metrics::HistogramError),
    /// Two processes' histograms of one stage do not merge.
    #[error("merging histogram '{name}' of {process}: {detail}")]
    Merge {
        /// The stage.
        name: String,
        /// The process.
        process: String,
        /// hdrhistogram's message.
        detail: String,
    },
}

/// One stage's latency summary, nanoseconds.
#[derive(Debug, Clone, Serialize)]
pub struct StageRow {
    /// The stage's name.
    pub stage: String,
    /// Samples.
    pub count: u64,
    /// Median, nanoseconds.
    pub p50_ns: u64,
    /// 90th percentile, nanoseconds.
    pub p90_ns: u64,
    /// 99th percentile, nanoseconds.
    pub p99_ns: u64,
    /// 99.9th percentile, nanoseconds.
    pub p999_ns: u64,
    /// Largest, nanoseconds.
    pub max_ns: u64,
    /// CPU time per message, when the stage measured it.
    pub cpu_ns_per_msg: Option<f64>,
}

/// Histograms and CPU usage of every stage, merged over processes (and restarts).
#[derive(Debug, Default)]
pub struct Latency {
    /// Latency per stage.
    pub histograms: BTreeMap<String, Histogram<u64>>,
    /// CPU use per stage, one entry per process.
    pub cpu: BTreeMap<String, Vec<CpuUsage>>,
    /// Rejected payloads per topic.
    pub rejected: BTreeMap<String, u64>,
}

impl Latency {
    /// Merges every dump in `metrics_dir`.
    pub fn collect(metrics_dir: &Path) -> Result<Self, LatencyError> {
        let dumps = MetricsDump::load_dir(metrics_dir)?;
        let mut out = Self::default();
        for dump in &dumps {
            for name in dump.histograms.keys() {
                let h = dump.histogram(name)?.expect("key taken from the dump");
                out.histograms
                    .entry(name.clone())
                    .or_insert_with(new_histogram)
                    .add(&h)
                    .map_err(|e| LatencyError::Merge {
                        name: name.clone(),
                        process: dump.process.clone(),
                        detail: format!("{e:?}"),
                    })?;
            }
            for (name, usage) in &dump.cpu {
                out.cpu.entry(name.clone()).or_default().push(*usage);
            }
            for (topic, n) in &dump.rejected {
                *out.rejected.entry(topic.clone()).or_default() += n;
            }
        }
        Ok(out)
    }

    /// CPU nanoseconds per message of `stage`, summed over the processes that took part.
    pub fn cpu_per_message(&self, stage: &str) -> Option<f64> {
        let usages = self.cpu.get(stage)?;
        let per: Vec<f64> = usages.iter().filter_map(CpuUsage::per_message).collect();
        (!per.is_empty()).then(|| per.iter().sum())
    }

    /// One row per stage, by name.
    pub fn rows(&self) -> Vec<StageRow> {
        self.histograms
            .iter()
            .map(|(stage, h)| StageRow {
                stage: stage.clone(),
                count: h.len(),
                p50_ns: h.value_at_quantile(0.50),
                p90_ns: h.value_at_quantile(0.90),
                p99_ns: h.value_at_quantile(0.99),
                p999_ns: h.value_at_quantile(0.999),
                max_ns: h.max(),
                cpu_ns_per_msg: self.cpu_per_message(stage),
            })
            .collect()
    }

    /// Writes `latency.csv` and `latency.json` into the run folder.
    pub fn write(&self, folder: &RunFolder) -> std::io::Result<()> {
        let rows = self.rows();
        let mut csv =
            String::from("stage,count,p50_ns,p90_ns,p99_ns,p99.9_ns,max_ns,cpu_ns_per_msg\n");
        for r in &rows {
            let cpu = r
                .cpu_ns_per_msg
                .map(|c| format!("{c:.0}"))
                .unwrap_or_default();
            let _ = writeln!(
                csv,
                "{},{},{},{},{},{},{},{}",
                r.stage, r.count, r.p50_ns, r.p90_ns, r.p99_ns, r.p999_ns, r.max_ns, cpu
            );
        }
        std::fs::write(folder.latency_csv(), csv)?;
        let json = serde_json::json!({ "stages": rows, "rejected": self.rejected });
        std::fs::write(
            folder.latency_json(),
            serde_json::to_string_pretty(&json).expect("rows serialise"),
        )
    }
}

/// Microseconds with one decimal.
pub fn us(ns: u64) -> String {
    format!("{:.1}", ns as f64 / 1000.0)
}

/// The table of `rows`, latencies in microseconds.
pub fn table(rows: &[StageRow]) -> TextTable {
    let mut t = TextTable::new(&[
        ("stage", Align::Left),
        ("count", Align::Right),
        ("p50 us", Align::Right),
        ("p90 us", Align::Right),
        ("p99 us", Align::Right),
        ("p99.9 us", Align::Right),
        ("max us", Align::Right),
    ]);
    for r in rows {
        t.row(vec![
            r.stage.clone(),
            r.count.to_string(),
            us(r.p50_ns),
            us(r.p90_ns),
            us(r.p99_ns),
            us(r.p999_ns),
            us(r.max_ns),
        ]);
    }
    t
}
