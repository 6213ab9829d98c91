//! The GPIS's record of one trial's inputs, appended and flushed as they arrive, so a restarted
//! `glance-gpis` replays it and rebuilds exactly the model it had.

use std::path::{Path, PathBuf};

use glance_runtime::json_lines::{self, JsonLines, JsonLinesError};
use serde::{Deserialize, Serialize};

use crate::support::CameraView;

/// One line of the log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum Entry {
    /// The camera cloud the model was built from, as the driver sent it (the support is
    /// found in it and the object segmented from it on every replay).
    Camera {
        /// Its points, world frame, metres.
        points: Vec<[f64; 3]>,
        /// Where the camera looked from (absent in logs from before it: no free space).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        camera: Option<CameraView>,
    },
    /// The touches of one attempt: surface contacts and free-space fingertips.
    Attempt {
        /// The attempt.
        attempt: u32,
        /// Points on the surface (fingers that touched the object).
        contacts: Vec<[f64; 3]>,
        /// The outward surface normal at each contact, in the same order (absent in logs from
        /// before it: the contacts come without normals).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        normals: Vec<[f64; 3]>,
        /// Points in free space (fingertips that closed without touching the object).
        free_space: Vec<[f64; 3]>,
        /// Touches of the support, kept out of the model: their fingertips are in
        /// `free_space` (absent in logs from before it).
        #[serde(default, skip_serializing_if = "Vec::is_empty")]
        support: Vec<[f64; 3]>,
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
            camera: Some(CameraView {
                eye: [0.5, 0.0, 0.3],
                forward: [-1.0, 0.0, 0.0],
            }),
        };
        let b = Entry::Attempt {
            attempt: 1,
            contacts: vec![[0.1, 0.0, 0.0]],
            normals: vec![[1.0, 0.0, 0.0]],
            free_space: vec![[0.0, 0.1, 0.0]],
            support: vec![[0.0, 0.1, 0.001]],
        };
        log.append(&a).unwrap();
        log.append(&b).unwrap();
        assert_eq!(TrialLog::read(&path).unwrap(), vec![a, b]);
        // A log from before the camera and the support were logged still reads.
        let old: Entry = serde_json::from_str(r#"{"camera":{"points":[[0,0,0]]}}"#).unwrap();
        assert_eq!(
            old,
            Entry::Camera {
                points: vec![[0.0; 3]],
                camera: None
            }
        );
    }
}
