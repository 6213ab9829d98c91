//! What can go wrong writing or reading a recording, naming the file and the message.

use std::path::PathBuf;

/// A recording that cannot be written or read.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file cannot be created, read or written.
    #[error("{path}: {source}")]
    Io {
        /// The recording.
        path: PathBuf,
        /// Why.
        #[source]
        source: std::io::Error,
    },
    /// The MCAP layer refused a record.
    #[error("{path}: MCAP: {source}")]
    Mcap {
        /// The recording.
        path: PathBuf,
        /// Why.
        #[source]
        source: mcap::McapError,
    },
    /// A Foxglove message could not be encoded.
    #[error("{path}: encoding {channel}: {message}")]
    Encode {
        /// The recording.
        path: PathBuf,
        /// The channel.
        channel: String,
        /// Why.
        message: String,
    },
    /// A recorded payload is not what its channel says.
    #[error("{path}: {topic}, message {index}: {problem}")]
    Payload {
        /// The recording.
        path: PathBuf,
        /// The topic.
        topic: String,
        /// The message's place among the topic's messages, from 0.
        index: usize,
        /// What is wrong.
        problem: String,
    },
    /// The recording was written by another layout of the payloads, or by no Glance recorder.
    #[error("{path}: {problem}")]
    Incompatible {
        /// The recording.
        path: PathBuf,
        /// What does not match.
        problem: String,
    },
}
