//! The transport comparison of `glance bench`: per scenario, each transport's latency and CPU
//! per message, and its ratios against the copying Unix-socket reference, from one run.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use glance_runtime::metrics::parse_bench_stage;

use crate::latency::{Latency, us};

/// The transport every other is compared with.
pub const REFERENCE: &str = "uds";

/// One transport in one scenario.
#[derive(Debug, Clone, serde::Serialize)]
pub struct BenchRow {
    /// The scenario (a cloud hop, a tactile round trip).
    pub scenario: String,
    /// The transport.
    pub transport: String,
    /// Messages measured.
    pub count: u64,
    /// Median latency, nanoseconds.
    pub p50_ns: u64,
    /// 99th percentile, nanoseconds.
    pub p99_ns: u64,
    /// 99.9th percentile, nanoseconds.
    pub p999_ns: u64,
    /// Largest, nanoseconds.
    pub max_ns: u64,
    /// CPU time per message, when measured.
    pub cpu_ns_per_msg: Option<f64>,
    /// p50 of this transport / p50 of the reference (below 1: faster).
    pub p50_ratio: Option<f64>,
    /// p99 of this transport / p99 of the reference.
    pub p99_ratio: Option<f64>,
    /// CPU per message of this transport / the reference's.
    pub cpu_ratio: Option<f64>,
}

/// Builds the comparison rows from the merged metrics.
pub fn rows(latency: &Latency) -> Vec<BenchRow> {
    let mut by_scenario: BTreeMap<&str, Vec<(&str, &str)>> = BTreeMap::new();
    for name in latency.histograms.keys() {
        if let Some((scenario, transport)) = parse_bench_stage(name) {
            by_scenario
                .entry(scenario)
                .or_default()
                .push((transport, name));
        }
    }
    let mut rows = Vec::new();
    for (scenario, transports) in by_scenario {
        let reference = transports
            .iter()
            .find(|(t, _)| *t == REFERENCE)
            .map(|(_, name)| (&latency.histograms[*name], latency.cpu_per_message(name)));
        for (transport, name) in transports {
            let h = &latency.histograms[name];
            let cpu = latency.cpu_per_message(name);
            let ratio = |a: f64, b: f64| (b > 0.0).then(|| a / b);
            rows.push(BenchRow {
                scenario: scenario.to_owned(),
                transport: transport.to_owned(),
                count: h.len(),
                p50_ns: h.value_at_quantile(0.5),
                p99_ns: h.value_at_quantile(0.99),
                p999_ns: h.value_at_quantile(0.999),
                max_ns: h.max(),
                cpu_ns_per_msg: cpu,
                p50_ratio: reference.and_then(|(r, _)| {
                    ratio(
                        h.value_at_quantile(0.5) as f64,
                        r.value_at_quantile(0.5) as f64,
                    )
                }),
                p99_ratio: reference.and_then(|(r, _)| {
                    ratio(
                        h.value_at_quantile(0.99) as f64,
                        r.value_at_quantile(0.99) as f64,
                    )
                }),
                cpu_ratio: reference.and_then(|(_, rc)| ratio(cpu?, rc?)),
            });
        }
    }
    rows
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map(|v| format!("{v:.digits$}"))
        .unwrap_or_else(|| "-".into())
}

/// The comparison as a Markdown table (readable in a terminal too).
pub fn format_markdown(rows: &[BenchRow]) -> String {
    let mut out = String::from(
        "| scenario | transport | count | p50 us | p99 us | p99.9 us | max us | CPU us/msg | p50 / uds | p99 / uds | CPU / uds |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            r.scenario,
            r.transport,
            r.count,
            us(r.p50_ns),
            us(r.p99_ns),
            us(r.p999_ns),
            us(r.max_ns),
            opt(r.cpu_ns_per_msg.map(|c| c / 1000.0), 1),
            opt(r.p50_ratio, 2),
            opt(r.p99_ratio, 2),
            opt(r.cpu_ratio, 2),
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use glance_runtime::CpuUsage;
    use glance_runtime::metrics::{bench_stage, new_histogram};

    #[test]
    fn ratios_are_against_the_socket() {
        let mut latency = Latency::default();
        for (transport, ns, cpu) in [("uds", 40_000, 8_000), ("iceoryx2-event", 10_000, 4_000)] {
            let mut h = new_histogram();
            for _ in 0..100 {
                h.record(ns).unwrap();
            }
            let name = bench_stage("tactile-rtt", transport);
            latency.histograms.insert(name.clone(), h);
            latency.cpu.insert(
                name,
                vec![CpuUsage {
                    cpu_ns: cpu * 100,
                    messages: 100,
                }],
            );
        }
        let rows = rows(&latency);
        let ice = rows
            .iter()
            .find(|r| r.transport == "iceoryx2-event")
            .unwrap();
        assert!((ice.p50_ratio.unwrap() - 0.25).abs() < 0.01);
        assert!((ice.cpu_ratio.unwrap() - 0.5).abs() < 1e-9);
        let uds = rows.iter().find(|r| r.transport == "uds").unwrap();
        assert_eq!(uds.p50_ratio, Some(1.0));
        assert!(format_markdown(&rows).contains("| tactile-rtt | iceoryx2-event | 100 |"));
    }
}
