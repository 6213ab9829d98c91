//! Metrics dumps written on a thread of their own. Writing a dump syncs it to disk (0.3 ms
//! typically, several milliseconds at times), and a process's event loop that did this on its
//! tick held up whatever message arrived meanwhile: a frame of a close, an attempt's hand state.

use std::path::PathBuf;
use std::sync::mpsc::{self, Receiver, Sender};
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;

use crate::error::RuntimeError;
use crate::metrics::DumpFile;

/// Writes the dumps it is given into one directory, newest first: a dump that is superseded
/// before its turn is skipped, as it would be overwritten at once.
#[derive(Debug)]
pub struct DumpWriter {
    dir: PathBuf,
    queue: Option<Sender<DumpFile>>,
    thread: Option<JoinHandle<()>>,
    failure: Arc<Mutex<Option<RuntimeError>>>,
}

impl DumpWriter {
    /// A writer into `dir`; its thread starts here.
    pub fn new(dir: PathBuf) -> Result<Self, RuntimeError> {
        let (queue, dumps) = mpsc::channel();
        let failure = Arc::new(Mutex::new(None));
        let thread = std::thread::Builder::new()
            .name("metrics-dump".into())
            .spawn({
                let (dir, failure) = (dir.clone(), Arc::clone(&failure));
                move || write_all(&dir, &dumps, &failure)
            })
            .map_err(|e| RuntimeError::io(&dir, e))?;
        Ok(Self {
            dir,
            queue: Some(queue),
            thread: Some(thread),
            failure,
        })
    }

    /// Hands `dump` to the thread. A write that failed since the last call is returned here.
    pub fn submit(&self, dump: DumpFile) -> Result<(), RuntimeError> {
        self.take_failure()?;
        let queue = self.queue.as_ref().expect("the queue lives until finish");
        // The thread only ends when the queue closes, so a send cannot fail before finish.
        queue.send(dump).map_err(|_| {
            RuntimeError::io(
                &self.dir,
                std::io::Error::other("the dump thread has ended"),
            )
        })
    }

    /// Writes what is queued, ends the thread and returns the first failure since the last
    /// call, if any.
    pub fn finish(&mut self) -> Result<(), RuntimeError> {
        drop(self.queue.take());
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
        self.take_failure()
    }

    fn take_failure(&self) -> Result<(), RuntimeError> {
        let failure = self
            .failure
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        failure.map_or(Ok(()), Err)
    }
}

impl Drop for DumpWriter {
    fn drop(&mut self) {
        if let Err(e) = self.finish() {
            tracing::warn!("metrics dump failed: {e}");
        }
    }
}

/// The thread: waits for a dump, skips to the newest queued and writes it, until the queue
/// closes. The first failure is kept for the owner; later ones are logged.
fn write_all(
    dir: &std::path::Path,
    dumps: &Receiver<DumpFile>,
    failure: &Mutex<Option<RuntimeError>>,
) {
    while let Ok(mut dump) = dumps.recv() {
        while let Ok(newer) = dumps.try_recv() {
            dump = newer;
        }
        if let Err(e) = dump.write_in(dir) {
            let mut slot = failure.lock().unwrap_or_else(PoisonError::into_inner);
            match *slot {
                None => *slot = Some(e),
                Some(_) => tracing::warn!("metrics dump failed: {e}"),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::{Metrics, MetricsDump};

    #[test]
    fn the_last_dump_is_on_disk_when_finish_returns() {
        let dir = tempfile::tempdir().unwrap();
        let mut metrics = Metrics::new("writer");
        let mut writer = DumpWriter::new(dir.path().to_owned()).unwrap();
        for ns in 1..=50 {
            metrics.record("stage/test", ns * 1000);
            writer.submit(metrics.encode()).unwrap();
        }
        writer.finish().unwrap();
        let dumps = MetricsDump::load_dir(dir.path()).unwrap();
        assert_eq!(dumps.len(), 1);
        let h = dumps[0].histogram("stage/test").unwrap().unwrap();
        assert_eq!(h.len(), 50, "the newest dump is the one left");
    }

    #[test]
    fn a_failed_write_is_returned_naming_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let gone = dir.path().join("removed");
        let mut writer = DumpWriter::new(gone.clone()).unwrap();
        writer.submit(Metrics::new("writer").encode()).unwrap();
        let err = writer.finish().unwrap_err().to_string();
        assert!(
            err.contains(&gone.display().to_string()),
            "the error names the file: {err}"
        );
    }
}
