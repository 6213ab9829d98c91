//! The budget of one search attempt, from a run's latency histograms: the mean wall between
//! two attempts the planner asks for, and the mean of each stage an attempt runs once (the
//! close, the shape model's update, the planner's scoring, optimiser update and ask). What is
//! left is hops and waits between the processes.

use crate::latency::Latency;

/// The wall between two asked attempts (the planner's clock).
pub const WALL: &str = "stage/planner/attempt-wall";
/// One ask per attempt: its count is the attempts'.
pub const ASK: &str = "stage/planner/ask";

/// The stages of an attempt, with the names the budget prints.
pub const PARTS: [(&str, &str); 5] = [
    ("stage/sim/close-guarded", "close"),
    ("stage/gpis/update", "shape model"),
    ("stage/planner/score", "PFC scoring"),
    ("stage/planner/tell", "optimiser update"),
    (ASK, "ask"),
];

/// Mean milliseconds per attempt.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Budget {
    /// Attempts asked for.
    pub attempts: u64,
    /// Mean wall between two attempts, ms.
    pub wall_ms: f64,
    /// Each stage's mean, ms, in the order of [`PARTS`] (a hold test's close counts among the
    /// closes, but an attempt has one of each).
    pub parts: Vec<(&'static str, f64)>,
    /// The wall less the stages: hops, waits and wake-ups, ms.
    pub rest_ms: f64,
}

impl Budget {
    /// The budget, when the run asked for attempts.
    pub fn of(latency: &Latency) -> Option<Self> {
        let mean_ms = |stage: &str| {
            latency
                .histograms
                .get(stage)
                .map_or(0.0, |h| h.mean() / 1e6)
        };
        let wall = latency.histograms.get(WALL)?;
        let attempts = latency.histograms.get(ASK)?.len();
        if attempts == 0 || wall.is_empty() {
            return None;
        }
        let wall_ms = wall.mean() / 1e6;
        let parts: Vec<(&'static str, f64)> = PARTS
            .iter()
            .map(|&(stage, name)| (name, mean_ms(stage)))
            .collect();
        let rest_ms = wall_ms - parts.iter().map(|(_, ms)| ms).sum::<f64>();
        Some(Self {
            attempts,
            wall_ms,
            parts,
            rest_ms,
        })
    }

    /// One line: the wall, attempts per second and the parts.
    pub fn line(&self) -> String {
        let parts: Vec<String> = self
            .parts
            .iter()
            .map(|(name, ms)| format!("{name} {ms:.1}"))
            .collect();
        format!(
            "{} attempts, {:.1} ms each ({:.2} attempts/s) = {} + hops and waits {:.1} (means, ms)",
            self.attempts,
            self.wall_ms,
            1e3 / self.wall_ms,
            parts.join(" + "),
            self.rest_ms
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glance_runtime::metrics::new_histogram;

    #[test]
    fn the_stages_share_the_wall_and_the_rest_is_what_is_left() {
        let mut latency = Latency::default();
        let mut put = |stage: &str, values: &[u64]| {
            let mut h = new_histogram();
            for &v in values {
                h.record(v).unwrap();
            }
            latency.histograms.insert(stage.to_owned(), h);
        };
        put(WALL, &[100_000_000; 3]);
        put(ASK, &[5_000_000; 4]);
        // 5 closes: one is a hold test's.
        put("stage/sim/close-guarded", &[60_000_000; 5]);
        let b = Budget::of(&latency).unwrap();
        assert_eq!(b.attempts, 4);
        let ms = |name| b.parts.iter().find(|(n, _)| *n == name).unwrap().1;
        assert!((b.wall_ms - 100.0).abs() < 0.2, "{b:?}");
        assert!(
            (ms("close") - 60.0).abs() < 0.2 && (ms("ask") - 5.0).abs() < 0.1,
            "{b:?}"
        );
        assert!((b.rest_ms - 35.0).abs() < 0.4, "{b:?}");
        assert!(b.line().starts_with("4 attempts, 100."), "{}", b.line());
        assert_eq!(Budget::of(&Latency::default()), None);
    }
}
