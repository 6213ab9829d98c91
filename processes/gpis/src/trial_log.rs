//! The GPIS's record of one trial's inputs, appended and flushed as they arrive, so a restarted
//! `glance-gpis` replays it and rebuilds exactly the model it had.

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// One line of the log.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum Entry {
    /// The camera cloud the model was built from.
    Camera { points: Vec<[f64; 3]> },
    /// The touches of one attempt: surface contacts and free-space fingertips.
    Attempt {
        attempt: u32,
        contacts: Vec<[f64; 3]>,
        free_space: Vec<[f64; 3]>,
    },
}

/// Problems reading or writing the log, with the file and line.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}:{line}: {detail}")]
    Format {
        path: PathBuf,
        line: usize,
        detail: String,
    },
}

/// An append-only log file of one trial.
#[derive(Debug)]
pub struct TrialLog {
    path: PathBuf,
    file: File,
}

impl TrialLog {
    /// The log of `trial` in `dir`.
    pub fn path_for(dir: &Path, trial: u32) -> PathBuf {
        dir.join(format!("trial-{trial}.jsonl"))
    }

    /// Opens (creating if needed) the log for appending.
    pub fn open(path: &Path) -> Result<Self, LogError> {
        let io = |source| LogError::Io {
            path: path.to_owned(),
            source,
        };
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(io)?;
        Ok(Self {
            path: path.to_owned(),
            file,
        })
    }

    /// Appends one entry and flushes it to the file.
    pub fn append(&mut self, entry: &Entry) -> Result<(), LogError> {
        let mut line = serde_json::to_string(entry).expect("entries always serialise");
        line.push('\n');
        self.file
            .write_all(line.as_bytes())
            .and_then(|_| self.file.sync_data())
            .map_err(|source| LogError::Io {
                path: self.path.clone(),
                source,
            })
    }

    /// Every complete entry of the log at `path` (a torn last line from a crash is skipped).
    pub fn read(path: &Path) -> Result<Vec<Entry>, LogError> {
        let file = match File::open(path) {
            Ok(f) => f,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
            Err(source) => {
                return Err(LogError::Io {
                    path: path.to_owned(),
                    source,
                });
            }
        };
        let lines: Vec<String> = BufReader::new(file)
            .lines()
            .collect::<Result<_, _>>()
            .map_err(|source| LogError::Io {
                path: path.to_owned(),
                source,
            })?;
        let mut entries = Vec::with_capacity(lines.len());
        for (i, text) in lines.iter().enumerate() {
            match serde_json::from_str(text) {
                Ok(e) => entries.push(e),
                Err(_) if i + 1 == lines.len() => {
                    tracing::warn!("{}:{}: skipping a torn last line", path.display(), i + 1);
                }
                Err(e) => {
                    return Err(LogError::Format {
                        path: path.to_owned(),
                        line: i + 1,
                        detail: e.to_string(),
                    });
                }
            }
        }
        Ok(entries)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn appends_and_reads_back_skipping_a_torn_tail() {
        let dir = tempfile::tempdir().unwrap();
        let path = TrialLog::path_for(dir.path(), 3);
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
        std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap()
            .write_all(b"{\"attempt\":{\"att")
            .unwrap();
        assert_eq!(TrialLog::read(&path).unwrap(), vec![a, b]);
        std::fs::write(&path, "nonsense\n{}\n").unwrap();
        let e = TrialLog::read(&path).unwrap_err().to_string();
        assert!(e.contains("trial-3.jsonl:1"), "{e}");
    }
}
