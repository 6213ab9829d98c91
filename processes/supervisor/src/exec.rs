//! Finding a process's executable: absolute paths as given, paths with a `/` relative to the
//! config's folder, bare names next to the running `glance` binary first, then on `PATH`.

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};

fn is_executable(path: &Path) -> bool {
    path.metadata()
        .map(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
        .unwrap_or(false)
}

/// Why an executable could not be resolved.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ExecError {
    /// The exec key is empty.
    #[error("is empty")]
    Empty,
    /// A path that is not an executable file.
    #[error("'{}' does not exist or is not executable", .0.display())]
    NotExecutable(PathBuf),
    #[error(
        "'{exec}' was not found next to glance or on PATH (searched {searched}); build it with \
         `cargo build --release --workspace`"
    )]
    /// A bare name found nowhere.
    NotFound {
        /// The name.
        exec: String,
        /// The folders searched.
        searched: String,
    },
}

/// Resolves `exec`, or says where it looked.
pub fn resolve_executable(exec: &str, config_dir: &Path) -> Result<PathBuf, ExecError> {
    if exec.is_empty() {
        return Err(ExecError::Empty);
    }
    if exec.contains('/') {
        let path = if Path::new(exec).is_absolute() {
            PathBuf::from(exec)
        } else {
            config_dir.join(exec)
        };
        return if is_executable(&path) {
            Ok(path)
        } else {
            Err(ExecError::NotExecutable(path))
        };
    }
    let own_dir = std::env::current_exe()
        .ok()
        .and_then(|p| p.parent().map(Path::to_owned));
    let path_dirs = std::env::var_os("PATH")
        .map(|p| std::env::split_paths(&p).collect::<Vec<_>>())
        .unwrap_or_default();
    let mut searched = Vec::new();
    for dir in own_dir.into_iter().chain(path_dirs) {
        let candidate = dir.join(exec);
        if is_executable(&candidate) {
            return Ok(candidate);
        }
        searched.push(dir.display().to_string());
    }
    Err(ExecError::NotFound {
        exec: exec.to_owned(),
        searched: searched.join(", "),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_absolute_relative_and_path_executables() {
        assert_eq!(
            resolve_executable("/bin/sh", Path::new("/")).unwrap(),
            PathBuf::from("/bin/sh")
        );
        assert_eq!(
            resolve_executable("bin/sh", Path::new("/")).unwrap(),
            PathBuf::from("/bin/sh")
        );
        assert!(resolve_executable("sh", Path::new("/nowhere")).is_ok());
        let e = resolve_executable("glance-no-such-binary", Path::new("/"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("glance-no-such-binary"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        let plain = dir.path().join("plain");
        std::fs::write(&plain, "").unwrap();
        std::fs::set_permissions(&plain, std::fs::Permissions::from_mode(0o644)).unwrap();
        let e = resolve_executable(plain.to_str().unwrap(), Path::new("/")).unwrap_err();
        assert_eq!(e, ExecError::NotExecutable(plain));
    }
}
