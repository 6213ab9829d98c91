//! Latency histograms, CPU accounting and rejection counters of one process, and the dump file
//! through which the supervisor collects them. Dumps are written atomically (temp + sync +
//! rename), so a reader never sees half a file and a crash keeps the last complete dump.

use std::collections::BTreeMap;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use base64::Engine;
use base64::engine::general_purpose::STANDARD as BASE64;
use hdrhistogram::Histogram;
use hdrhistogram::serialization::{Deserializer, Serializer, V2Serializer};
use serde::{Deserialize, Serialize};

use crate::error::RuntimeError;

/// Largest latency a histogram holds (60 s); longer values saturate.
const MAX_TRACKABLE_NS: u64 = 60_000_000_000;
/// Significant decimal digits kept by every histogram.
const SIGNIFICANT_DIGITS: u8 = 3;

/// A new histogram with the range and precision every Glance stage uses.
pub fn new_histogram() -> Histogram<u64> {
    Histogram::new_with_bounds(1, MAX_TRACKABLE_NS, SIGNIFICANT_DIGITS)
        .expect("constant histogram bounds are valid")
}

/// CPU time spent on a number of messages.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CpuUsage {
    /// CPU nanoseconds spent.
    pub cpu_ns: u64,
    /// Messages handled with it.
    pub messages: u64,
}

impl CpuUsage {
    /// CPU nanoseconds per message, or None with no messages.
    pub fn per_message(&self) -> Option<f64> {
        (self.messages > 0).then(|| self.cpu_ns as f64 / self.messages as f64)
    }
}

/// Everything a process measures about itself.
#[derive(Debug)]
pub struct Metrics {
    process: String,
    histograms: BTreeMap<String, Histogram<u64>>,
    cpu: BTreeMap<String, CpuUsage>,
    rejected: BTreeMap<String, u64>,
}

impl Metrics {
    /// Empty metrics of the process `process`.
    pub fn new(process: &str) -> Self {
        Self {
            process: process.to_owned(),
            histograms: BTreeMap::new(),
            cpu: BTreeMap::new(),
            rejected: BTreeMap::new(),
        }
    }

    /// Records one latency sample, nanoseconds, under `name`.
    pub fn record(&mut self, name: &str, ns: u64) {
        match self.histograms.get_mut(name) {
            Some(h) => h.saturating_record(ns.max(1)),
            None => {
                let mut h = new_histogram();
                h.saturating_record(ns.max(1));
                self.histograms.insert(name.to_owned(), h);
            }
        }
    }

    /// Sets the CPU usage measured for `name` (replacing an earlier value).
    pub fn set_cpu(&mut self, name: &str, usage: CpuUsage) {
        self.cpu.insert(name.to_owned(), usage);
    }

    /// Counts one payload received on `topic` that failed validation.
    pub fn count_rejected(&mut self, topic: &str) {
        *self.rejected.entry(topic.to_owned()).or_default() += 1;
    }

    /// The histogram of stage `name`, if recorded.
    pub fn histogram(&self, name: &str) -> Option<&Histogram<u64>> {
        self.histograms.get(name)
    }

    /// Payloads rejected on `topic`.
    pub fn rejected(&self, topic: &str) -> u64 {
        self.rejected.get(topic).copied().unwrap_or(0)
    }

    /// The serialisable form of the current state.
    pub fn snapshot(&self) -> MetricsDump {
        let mut serializer = V2Serializer::new();
        let histograms = self
            .histograms
            .iter()
            .map(|(name, h)| {
                let mut bytes = Vec::new();
                serializer
                    .serialize(h, &mut bytes)
                    .expect("serialising into a Vec cannot fail");
                (name.clone(), BASE64.encode(bytes))
            })
            .collect();
        MetricsDump {
            process: self.process.clone(),
            pid: std::process::id(),
            histograms,
            cpu: self.cpu.clone(),
            rejected: self.rejected.clone(),
        }
    }

    /// The dump as it goes to disk: its file name in the metrics directory and its bytes.
    pub fn encode(&self) -> DumpFile {
        let snapshot = self.snapshot();
        DumpFile {
            name: format!("{}-{}.json", snapshot.process, snapshot.pid),
            bytes: serde_json::to_vec_pretty(&snapshot).expect("a dump always serialises"),
        }
    }
}

/// An encoded dump, ready to be written.
#[derive(Debug, Clone)]
pub struct DumpFile {
    /// File name within the metrics directory (`<process>-<pid>.json`).
    pub name: String,
    /// The JSON text.
    pub bytes: Vec<u8>,
}

impl DumpFile {
    /// Writes the dump into `dir`, atomically; returns its path.
    pub fn write_in(&self, dir: &Path) -> Result<PathBuf, RuntimeError> {
        let path = dir.join(&self.name);
        let tmp = path.with_extension("json.tmp");
        let write = || -> std::io::Result<()> {
            let mut f = fs::File::create(&tmp)?;
            f.write_all(&self.bytes)?;
            f.sync_data()?;
            fs::rename(&tmp, &path)
        };
        write().map_err(|e| RuntimeError::io(&path, e))?;
        Ok(path)
    }
}

/// A process's metrics as written to disk: histograms as base64 V2 (the HdrHistogram
/// interchange encoding, readable by other HdrHistogram tools; V2-deflate reads too).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetricsDump {
    /// The process that wrote the dump.
    pub process: String,
    /// Its pid.
    pub pid: u32,
    /// Histograms by stage, serialised (hdrhistogram V2, base64).
    pub histograms: BTreeMap<String, String>,
    /// CPU use by stage.
    pub cpu: BTreeMap<String, CpuUsage>,
    /// Rejected payloads by topic.
    pub rejected: BTreeMap<String, u64>,
}

impl MetricsDump {
    /// Reads the dump at `path`.
    pub fn load(path: &Path) -> Result<Self, RuntimeError> {
        let text = fs::read(path).map_err(|e| RuntimeError::io(path, e))?;
        serde_json::from_slice(&text).map_err(|e| RuntimeError::MetricsFormat {
            path: path.to_owned(),
            detail: e.to_string(),
        })
    }

    /// Every dump (`*.json`) in `dir`, oldest process first within a name.
    pub fn load_dir(dir: &Path) -> Result<Vec<Self>, RuntimeError> {
        let mut dumps = Vec::new();
        let entries = match fs::read_dir(dir) {
            Ok(entries) => entries,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(dumps),
            Err(e) => return Err(RuntimeError::io(dir, e)),
        };
        for entry in entries {
            let path = entry.map_err(|e| RuntimeError::io(dir, e))?.path();
            if path.extension().is_some_and(|x| x == "json") {
                dumps.push(Self::load(&path)?);
            }
        }
        dumps.sort_by(|a, b| (&a.process, a.pid).cmp(&(&b.process, b.pid)));
        Ok(dumps)
    }

    /// Decodes the histogram stored under `name`.
    pub fn histogram(&self, name: &str) -> Result<Option<Histogram<u64>>, HistogramError> {
        let Some(text) = self.histograms.get(name) else {
            return Ok(None);
        };
        let bad = |detail: String| HistogramError {
            name: name.to_owned(),
            process: self.process.clone(),
            detail,
        };
        let bytes = BASE64.decode(text).map_err(|e| bad(e.to_string()))?;
        Deserializer::new()
            .deserialize(&mut bytes.as_slice())
            .map(Some)
            .map_err(|e| bad(format!("{e:?}")))
    }
}

/// A histogram of a dump that does not decode.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("histogram '{name}' of {process}: {detail}")]
pub struct HistogramError {
    /// The stage.
    pub name: String,
    /// The process that recorded it.
    pub process: String,
    /// Why it does not decode.
    pub detail: String,
}

/// Stage-name prefix of the transport benchmark's measurements.
pub const BENCH_PREFIX: &str = "bench";

/// The stage name under which the transport benchmark records `scenario` over `transport`.
pub fn bench_stage(scenario: &str, transport: &str) -> String {
    format!("{BENCH_PREFIX}/{scenario}/{transport}")
}

/// Splits a name made by [`bench_stage`] into (scenario, transport).
pub fn parse_bench_stage(name: &str) -> Option<(&str, &str)> {
    let rest = name.strip_prefix(BENCH_PREFIX)?.strip_prefix('/')?;
    rest.split_once('/')
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dump_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let mut m = Metrics::new("probe");
        for v in [1_000, 2_000, 3_000, 1_000_000] {
            m.record("hop/x", v);
        }
        m.count_rejected("x");
        m.set_cpu(
            "hop/x",
            CpuUsage {
                cpu_ns: 40,
                messages: 4,
            },
        );
        let path = m.encode().write_in(dir.path()).unwrap();
        let back = MetricsDump::load(&path).unwrap();
        let h = back.histogram("hop/x").unwrap().unwrap();
        assert_eq!(h.len(), 4);
        assert_eq!(h.max(), m.histogram("hop/x").unwrap().max());
        assert_eq!(back.rejected["x"], 1);
        assert_eq!(back.cpu["hop/x"].per_message(), Some(10.0));
        assert_eq!(MetricsDump::load_dir(dir.path()).unwrap().len(), 1);
    }

    #[test]
    fn bench_names_round_trip() {
        let name = bench_stage("tactile-rtt", "uds");
        assert_eq!(parse_bench_stage(&name), Some(("tactile-rtt", "uds")));
        assert_eq!(parse_bench_stage("hop/camera/cloud"), None);
    }
}
