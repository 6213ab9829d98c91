//! One pipeline per instance: an exclusive lock on a per-instance file, taken before any node
//! is created and released by the kernel when its holder exits or dies, so two supervisors
//! started together can never both run under one instance.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, Write};
use std::os::unix::fs::{MetadataExt, OpenOptionsExt};
use std::path::{Path, PathBuf};

use crate::instance::Instance;

/// Why the instance could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    #[error(
        "instance '{instance}' is in use by {holder} (lock {}). Stop that pipeline, or pass \
         --instance NAME to run beside it",
        path.display()
    )]
    /// Another live process holds the instance.
    Busy {
        /// The instance.
        instance: String,
        /// The holder, as it described itself (pid and command).
        holder: String,
        /// The lock file.
        path: PathBuf,
    },
    /// The lock file cannot be made or locked.
    #[error("{}: {source}", path.display())]
    Io {
        /// The lock file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
}

/// The held lock of one instance; dropping it removes the lock file and releases the lock.
#[derive(Debug)]
pub struct InstanceLock {
    file: File,
    path: PathBuf,
}

/// The folder of the lock files (owner-only), under the system's temporary folder.
pub fn lock_dir() -> PathBuf {
    std::env::temp_dir().join("glance-locks")
}

impl InstanceLock {
    /// Takes the lock of `instance` for this process, recording `what` (e.g. the config
    /// path) beside the pid so that a refused second start can name the holder.
    pub fn acquire(instance: &Instance, what: &str) -> Result<Self, LockError> {
        Self::acquire_in(&lock_dir(), instance, what)
    }

    /// Like [`InstanceLock::acquire`] with the lock files in `dir`.
    pub fn acquire_in(dir: &Path, instance: &Instance, what: &str) -> Result<Self, LockError> {
        let io = |path: &Path| {
            let path = path.to_owned();
            move |source| LockError::Io { path, source }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let path = dir.join(format!("{}.lock", instance.name()));
        loop {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .mode(0o600)
                .open(&path)
                .map_err(io(&path))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(TryLockError::WouldBlock) => {
                    let holder = holder_of(&mut file);
                    return Err(LockError::Busy {
                        instance: instance.name().to_owned(),
                        holder,
                        path,
                    });
                }
                Err(TryLockError::Error(e)) => return Err(io(&path)(e)),
            }
            // The holder before us may have removed the file between our open and our lock:
            // then we hold a lock on a file nobody else can see, and must take the new one.
            let same = std::fs::metadata(&path)
                .ok()
                .zip(file.metadata().ok())
                .is_some_and(|(on_disk, ours)| on_disk.ino() == ours.ino());
            if !same {
                continue;
            }
            file.set_len(0).map_err(io(&path))?;
            file.rewind().map_err(io(&path))?;
            writeln!(file, "pid {} ({what})", std::process::id()).map_err(io(&path))?;
            return Ok(Self { file, path });
        }
    }
}

/// What the holder of a locked file wrote into it: it writes just after it locks, so a
/// moment's patience finds its pid.
fn holder_of(file: &mut File) -> String {
    for _ in 0..50 {
        let mut text = String::new();
        if file.rewind().is_ok() && file.read_to_string(&mut text).is_ok() && text.ends_with('\n') {
            return text.trim().to_owned();
        }
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    "another process (it wrote no pid)".to_owned()
}

impl Drop for InstanceLock {
    fn drop(&mut self) {
        // Removed while still locked, so a process that opens it afterwards sees a new file.
        let _ = std::fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_holder_is_refused_with_the_first_ones_pid() {
        let dir = tempfile::tempdir().unwrap();
        let instance = Instance::new("lock-test").unwrap();
        let first = InstanceLock::acquire_in(dir.path(), &instance, "config a.toml").unwrap();
        let err = InstanceLock::acquire_in(dir.path(), &instance, "b").unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains(&format!("pid {}", std::process::id())) && text.contains("a.toml"),
            "{text}"
        );
        let mode = std::fs::metadata(dir.path().join("lock-test.lock"))
            .unwrap()
            .mode();
        assert_eq!(mode & 0o777, 0o600, "owner-only");
        drop(first);
        assert!(!dir.path().join("lock-test.lock").exists());
        InstanceLock::acquire_in(dir.path(), &instance, "b").expect("free again");
    }
}
