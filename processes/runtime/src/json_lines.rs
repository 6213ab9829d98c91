//! Append-only JSON-lines files of one record type: every record is appended and synced before
//! it counts, and reading skips a torn last line (a crash mid-write) but names any other bad
//! line. The GPIS trial logs, the planner's journals and the run's results all keep their
//! state so.

use std::fs::File;
use std::io::{BufRead, BufReader, Write};
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde::de::DeserializeOwned;

/// Problems with a JSON-lines file, naming it and the line.
#[derive(Debug, thiserror::Error)]
pub enum JsonLinesError {
    /// The file cannot be opened, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A line does not parse (or a record does not serialise).
    #[error("{path}:{line}: {detail}")]
    Format {
        /// The file.
        path: PathBuf,
        /// The line, from 1 (0: a record being written).
        line: usize,
        /// serde_json's message.
        detail: String,
    },
}

/// The append end of a JSON-lines file of `T` records.
#[derive(Debug)]
pub struct JsonLines<T> {
    path: PathBuf,
    file: File,
    _record: PhantomData<fn(&T)>,
}

/// The file of trial `trial` in `dir` (`trial-<n>.jsonl`), as the per-trial logs name it.
pub fn trial_file(dir: &Path, trial: u32) -> PathBuf {
    dir.join(format!("trial-{trial}.jsonl"))
}

impl<T: Serialize + DeserializeOwned> JsonLines<T> {
    /// Opens `path` for appending, creating it and its folder when missing.
    pub fn open(path: &Path) -> Result<Self, JsonLinesError> {
        let io = |source| JsonLinesError::Io {
            path: path.to_owned(),
            source,
        };
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(io)?;
        Ok(Self {
            path: path.to_owned(),
            file,
            _record: PhantomData,
        })
    }

    /// Opens `path` for appending and reads every record it already holds.
    pub fn open_and_read(path: &Path) -> Result<(Self, Vec<T>), JsonLinesError> {
        let records = Self::read(path)?;
        Ok((Self::open(path)?, records))
    }

    /// Appends one record and syncs it, so a crash right after loses nothing.
    pub fn append(&mut self, record: &T) -> Result<(), JsonLinesError> {
        let mut text = serde_json::to_string(record).map_err(|e| JsonLinesError::Format {
            path: self.path.clone(),
            line: 0,
            detail: format!("cannot serialise the record: {e}"),
        })?;
        text.push('\n');
        self.file
            .write_all(text.as_bytes())
            .and_then(|()| self.file.sync_data())
            .map_err(|source| JsonLinesError::Io {
                path: self.path.clone(),
                source,
            })
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Every record of `path` (none when the file is missing).
    pub fn read(path: &Path) -> Result<Vec<T>, JsonLinesError> {
        read(path)
    }
}

fn read<T: DeserializeOwned>(path: &Path) -> Result<Vec<T>, JsonLinesError> {
    let io = |source| JsonLinesError::Io {
        path: path.to_owned(),
        source,
    };
    let file = match File::open(path) {
        Ok(f) => f,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(io(e)),
    };
    let lines: Vec<String> = BufReader::new(file)
        .lines()
        .collect::<Result<_, _>>()
        .map_err(io)?;
    let mut out = Vec::with_capacity(lines.len());
    for (i, text) in lines.iter().enumerate() {
        match serde_json::from_str(text) {
            Ok(record) => out.push(record),
            Err(_) if i + 1 == lines.len() => {
                tracing::warn!("{}:{}: skipping a torn last line", path.display(), i + 1)
            }
            Err(e) => {
                return Err(JsonLinesError::Format {
                    path: path.to_owned(),
                    line: i + 1,
                    detail: e.to_string(),
                });
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn appends_and_reads_back_skipping_a_torn_tail() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sub").join("log.jsonl");
        let mut log = JsonLines::<[f64; 2]>::open(&path).unwrap();
        log.append(&[1.0, 2.0]).unwrap();
        log.append(&[3.0, 4.0]).unwrap();
        std::fs::OpenOptions::new()
            .append(true)
            .open(&path)
            .unwrap()
            .write_all(b"[5.0, ")
            .unwrap();
        assert_eq!(
            JsonLines::<[f64; 2]>::read(&path).unwrap(),
            vec![[1.0, 2.0], [3.0, 4.0]]
        );
        std::fs::write(&path, "nonsense\n[1.0, 2.0]\n").unwrap();
        let e = JsonLines::<[f64; 2]>::read(&path).unwrap_err().to_string();
        assert!(e.contains("log.jsonl:1"), "{e}");
        assert!(
            JsonLines::<[f64; 2]>::read(&dir.path().join("none"))
                .unwrap()
                .is_empty()
        );
    }
}
