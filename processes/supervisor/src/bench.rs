//! The transport comparison of `glance bench`: per scenario, each transport's latency and CPU
//! per message, its ratios against the copying Unix-socket reference, and Glance's path
//! against iceoryx2's own API waiting the same way (`iceoryx2-<mode>` / `raw-<mode>`), from one
//! run.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use glance_runtime::metrics::parse_bench_stage;

use crate::latency::{Latency, us};

/// The transport every other is compared with.
pub const REFERENCE: &str = "uds";

/// Glance's iceoryx2 transports are named `iceoryx2-<mode>`, iceoryx2's own API `raw-<mode>`.
fn raw_of(transport: &str) -> Option<String> {
    transport
        .strip_prefix("iceoryx2-")
        .map(|mode| format!("raw-{mode}"))
}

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
    /// For Glance's path: p50 / p50 of raw iceoryx2 in the same mode.
    pub raw_p50_ratio: Option<f64>,
    /// For Glance's path: p99 / p99 of raw iceoryx2 in the same mode.
    pub raw_p99_ratio: Option<f64>,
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
        let stage_of = |transport: &str| {
            transports
                .iter()
                .find(|(t, _)| *t == transport)
                .map(|(_, name)| *name)
        };
        let quantile_ratio = |name: &str, other: Option<&str>, q: f64| {
            let (a, b) = (&latency.histograms[name], &latency.histograms[other?]);
            let b = b.value_at_quantile(q) as f64;
            (b > 0.0).then(|| a.value_at_quantile(q) as f64 / b)
        };
        let reference = stage_of(REFERENCE);
        for &(transport, name) in &transports {
            let h = &latency.histograms[name];
            let cpu = latency.cpu_per_message(name);
            let raw = raw_of(transport).and_then(|r| stage_of(&r));
            rows.push(BenchRow {
                scenario: scenario.to_owned(),
                transport: transport.to_owned(),
                count: h.len(),
                p50_ns: h.value_at_quantile(0.5),
                p99_ns: h.value_at_quantile(0.99),
                p999_ns: h.value_at_quantile(0.999),
                max_ns: h.max(),
                cpu_ns_per_msg: cpu,
                p50_ratio: quantile_ratio(name, reference, 0.5),
                p99_ratio: quantile_ratio(name, reference, 0.99),
                cpu_ratio: reference
                    .and_then(|r| latency.cpu_per_message(r))
                    .zip(cpu)
                    .and_then(|(rc, c)| (rc > 0.0).then(|| c / rc)),
                raw_p50_ratio: quantile_ratio(name, raw, 0.5),
                raw_p99_ratio: quantile_ratio(name, raw, 0.99),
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
        "| scenario | transport | count | p50 us | p99 us | p99.9 us | max us | CPU us/msg | p50 / uds | p99 / uds | CPU / uds | p50 / raw | p99 / raw |\n\
         |---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in rows {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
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
            opt(r.raw_p50_ratio, 2),
            opt(r.raw_p99_ratio, 2),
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
    fn ratios_are_against_the_socket_and_glance_against_raw_iceoryx2_in_its_mode() {
        let mut latency = Latency::default();
        for (transport, ns, cpu) in [
            ("uds", 40_000, 8_000),
            ("iceoryx2-event", 10_000, 4_000),
            ("raw-event", 8_000, 3_000),
            ("raw-poll", 2_000, 3_000),
        ] {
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
        assert!((ice.raw_p50_ratio.unwrap() - 1.25).abs() < 0.01, "{ice:?}");
        let uds = rows.iter().find(|r| r.transport == "uds").unwrap();
        assert_eq!(uds.p50_ratio, Some(1.0));
        assert_eq!(uds.raw_p50_ratio, None);
        assert!(format_markdown(&rows).contains("| tactile-rtt | iceoryx2-event | 100 |"));
    }
}
