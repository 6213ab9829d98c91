//! Errors of the process runtime.

use std::path::PathBuf;

/// What went wrong while setting up or running a process's plumbing.
#[derive(Debug, thiserror::Error)]
pub enum RuntimeError {
    #[error("invalid instance name '{name}': {why}")]
    InvalidInstance { name: String, why: &'static str },
    #[error("invalid name '{name}' for {what}: {why}")]
    InvalidName {
        what: &'static str,
        name: String,
        why: String,
    },
    #[error(
        "service '{service}' exists with another payload layout: this build needs {attribute}={version}. \
         A process from another Glance build is running under the same instance; stop it or use another instance"
    )]
    LayoutMismatch {
        service: String,
        attribute: &'static str,
        version: u32,
    },
    #[error("service '{service}' exists with another payload type or size than {payload}")]
    TypeMismatch {
        service: String,
        payload: &'static str,
    },
    #[error("iceoryx2 failed to {action} '{target}': {detail}")]
    Ipc {
        action: &'static str,
        target: String,
        detail: String,
    },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{path}: {detail}")]
    MetricsFormat { path: PathBuf, detail: String },
    #[error("{}: {detail}", path.display())]
    Settings { path: PathBuf, detail: String },
    #[error(transparent)]
    JsonLines(#[from] crate::json_lines::JsonLinesError),
    #[error(
        "a {stage} process may not {port} '{topic}': the topic graph (shared_types::topics::ROUTES) does not give its role that port"
    )]
    NotRouted {
        stage: shared_types::Stage,
        topic: &'static str,
        port: &'static str,
    },
}

impl RuntimeError {
    /// Wraps an iceoryx2 error with what was being done to which resource.
    pub fn ipc(action: &'static str, target: impl Into<String>, err: impl std::fmt::Debug) -> Self {
        RuntimeError::Ipc {
            action,
            target: target.into(),
            detail: format!("{err:?}"),
        }
    }

    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        RuntimeError::Io {
            path: path.into(),
            source,
        }
    }
}
