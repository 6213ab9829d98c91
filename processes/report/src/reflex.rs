//! The reflex's reactions (`reflex.jsonl`): how long after the frame that showed a touch each
//! finger stopped, and how far it travelled meanwhile.

use std::collections::BTreeMap;

use glance_runtime::RunFolder;
use glance_runtime::json_lines::JsonLinesError;
use glance_runtime::reflex_log::{ReflexLine, ReflexLog};

/// The reactions of a run, summarised.
#[derive(Debug, Clone, PartialEq)]
pub struct ReflexSummary {
    /// Fingers stopped by their reflex.
    pub reactions: usize,
    /// Reactions on contacts older than the previous step's frame.
    pub late: usize,
    /// Delay from the touching frame to the stop, milliseconds: p50, p99, max.
    pub delay_ms: [f64; 3],
    /// Fingertip travel in that time, millimetres: p50, p99, max.
    pub overshoot_mm: [f64; 3],
}

fn percentiles(mut values: Vec<f64>) -> [f64; 3] {
    values.sort_by(f64::total_cmp);
    let at = |p: f64| values[((values.len() - 1) as f64 * p).round() as usize];
    [at(0.5), at(0.99), at(1.0)]
}

/// The summary of `lines`, one reaction per finger and command (a restarted driver may have
/// written a command's twice); None without reactions.
pub fn summarise(lines: &[ReflexLine]) -> Option<ReflexSummary> {
    let unique: BTreeMap<_, _> = lines
        .iter()
        .map(|l| ((l.trial, l.attempt, l.step, l.finger), l))
        .collect();
    if unique.is_empty() {
        return None;
    }
    Some(ReflexSummary {
        reactions: unique.len(),
        late: unique
            .values()
            .filter(|l| l.stopped > l.touched + 1)
            .count(),
        delay_ms: percentiles(unique.values().map(|l| l.delay_ms).collect()),
        overshoot_mm: percentiles(unique.values().map(|l| l.overshoot_mm).collect()),
    })
}

/// The summary of a run folder's `reflex.jsonl`; None when the driver wrote none.
pub fn read(folder: &RunFolder) -> Result<Option<ReflexSummary>, JsonLinesError> {
    let path = folder.reflex();
    if !path.exists() {
        return Ok(None);
    }
    Ok(summarise(&ReflexLog::read(&path)?))
}

/// The report's section on the reflex.
pub fn markdown(s: &ReflexSummary) -> String {
    format!(
        "\n## The reflex\n\n\
         Each finger stops when the contacts it acts on show its touch ([reflex.jsonl](reflex.jsonl)). \
         In lock-step they are its own step's; with `[closing] clock = \"realtime\"` they are the \
         newest that have arrived, and the finger moves on meanwhile. A reaction is late when \
         its contacts are older than the previous step's frame.\n\n\
         | reactions | late | delay p50 / p99 / max (ms) | overshoot p50 / p99 / max (mm) |\n\
         |---:|---:|---:|---:|\n\
         | {} | {} | {:.1} / {:.1} / {:.1} | {:.2} / {:.2} / {:.2} |\n",
        s.reactions,
        s.late,
        s.delay_ms[0],
        s.delay_ms[1],
        s.delay_ms[2],
        s.overshoot_mm[0],
        s.overshoot_mm[1],
        s.overshoot_mm[2],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(
        attempt: u32,
        finger: u32,
        touched: u32,
        stopped: u32,
        overshoot_mm: f64,
    ) -> ReflexLine {
        ReflexLine {
            trial: 1,
            attempt,
            step: 1,
            finger,
            touched,
            stopped,
            delay_ms: f64::from(stopped - touched),
            overshoot_mm,
        }
    }

    #[test]
    fn a_repeated_reaction_counts_once_and_a_late_one_is_older_than_the_step_before() {
        let lines = [
            line(1, 0, 100, 101, 0.1),
            line(1, 0, 100, 101, 0.1),
            line(1, 1, 200, 204, 0.8),
            line(2, 2, 50, 50, 0.0),
        ];
        let s = summarise(&lines).unwrap();
        assert_eq!(s.reactions, 3);
        assert_eq!(s.late, 1);
        assert_eq!(s.delay_ms, [1.0, 4.0, 4.0]);
        assert_eq!(s.overshoot_mm[2], 0.8);
        assert!(summarise(&[]).is_none());
        assert!(markdown(&s).contains("| 3 | 1 |"));
    }
}
