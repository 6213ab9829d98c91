//! The GPIS's record of one trial's inputs, appended and flushed as they arrive, so a restarted
//! `glance-gpis` replays it and rebuilds exactly the model it had.

use std::path::{Path, PathBuf};

use glance_runtime::json_lines::{self, JsonLines, JsonLinesError};
use serde::{Deserialize, Serialize};

/// One line of the log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum Entry {
    /// The camera cloud the model was built from.
    Camera {
        /// Its points, world frame, metres.
        points: Vec<[f64; 3]>,
    },
    /// The touches of one attempt: surface contacts and free-space fingertips.
    Attempt {
        /// The attempt.
        attempt: u32,
        /// Points on the surface (fingers that touched).
        contacts: Vec<[f64; 3]>,
        /// Points in free space (fingertips that closed without touching).
        free_space: Vec<[f64; 3]>,
    },
}

/// Problems reading or writing the log, with the file and line.
pub type LogError = JsonLinesError;

/// An append-only log file of one trial.
pub type TrialLog = JsonLines<Entry>;

/// The log of `trial` in `dir`.
pub fn path_for(dir: &Path, trial: u32) -> PathBuf {
    json_lines::trial_file(dir, trial)
}

/// The attempts a log's `entries` hold, in order.
pub fn logged_attempts(entries: &[Entry]) -> Vec<u32> {
    entries
        .iter()
        .filter_map(|e| match e {
            Entry::Attempt { attempt, .. } => Some(*attempt),
            Entry::Camera { .. } => None,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn entries_read_back_as_written() {
        let dir = tempfile::tempdir().unwrap();
        let path = path_for(dir.path(), 3);
        assert!(path.ends_with("trial-3.jsonl"));
        let mut log = TrialLog::open(&path).unwrap();
        let a = Entry::Camera {
            points: vec![[0.0, 1.0, 2.0]],
        };
        let b = Entry::Attempt {
            attempt: 1,
            contacts: vec![[0.1, 0.0, 0.0]],
            free_space: vec![],
        };
        log.append(&a).unwrap();
        log.append(&b).unwrap();
        assert_eq!(TrialLog::read(&path).unwrap(), vec![a, b]);
    }
}
