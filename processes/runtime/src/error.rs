//! Errors of the process runtime.

use std::path::PathBuf;

/// What went wrong while setting up or running a process's plumbing.
#[derive(Debug, thiserror::Error)]
pub enum RuntimeError {
    /// An instance name iceoryx2 cannot take.
    #[error("invalid instance name '{name}': {why}")]
    InvalidInstance {
        /// The name.
        name: String,
        /// What is wrong with it.
        why: &'static str,
    },
    /// A node or service name iceoryx2 cannot take.
    #[error("invalid name '{name}' for {what}: {why}")]
    InvalidName {
        /// Which kind of name.
        what: &'static str,
        /// The name.
        name: String,
        /// iceoryx2's reason.
        why: String,
    },
    #[error(
        "service '{service}' exists with another payload layout: this build needs {attribute}={version}. \
         A process from another Glance build is running under the same instance; stop it or use another instance"
    )]
    /// The service exists with another layout version.
    LayoutMismatch {
        /// The service.
        service: String,
        /// The attribute that carries the version.
        attribute: &'static str,
        /// The version this build needs.
        version: u32,
    },
    /// The service exists with another payload type.
    #[error("service '{service}' exists with another payload type or size than {payload}")]
    TypeMismatch {
        /// The service.
        service: String,
        /// The payload this build sends.
        payload: &'static str,
    },
    /// An iceoryx2 call failed.
    #[error("iceoryx2 failed to {action} '{target}': {detail}")]
    Ipc {
        /// What was being done.
        action: &'static str,
        /// To which resource.
        target: String,
        /// iceoryx2's error.
        detail: String,
    },
    /// A file cannot be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// A metrics dump does not parse.
    #[error("{path}: {detail}")]
    MetricsFormat {
        /// The dump.
        path: PathBuf,
        /// Why.
        detail: String,
    },
    /// A settings file is not valid.
    #[error("{}: {detail}", path.display())]
    Settings {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        detail: String,
    },
    /// A JSON-lines file cannot be read or written.
    #[error(transparent)]
    JsonLines(#[from] crate::json_lines::JsonLinesError),
    /// The scheduler slice the environment names cannot be applied.
    #[error(transparent)]
    Slice(#[from] crate::sched::SliceError),
    #[error(
        "a {stage} process may not {port} '{topic}': the topic graph (shared_types::topics::ROUTES) does not give its role that port"
    )]
    /// A port the topic graph does not give the process's role.
    NotRouted {
        /// The role.
        stage: shared_types::Stage,
        /// The topic.
        topic: &'static str,
        /// `publish` or `subscribe`.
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

    /// The [`RuntimeError::Io`] of `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        RuntimeError::Io {
            path: path.into(),
            source,
        }
    }
}
