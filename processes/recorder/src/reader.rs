//! A recording read back: its channels, metadata and messages, and each topic's payloads
//! checked against this build's layout and validated as a subscriber validates them.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use shared_types::{Payload, Topic};

use crate::error::RecordError;
use crate::raw;
use crate::writer::{ABOUT, TOTALS};

/// One channel of a recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelInfo {
    /// The schema's name (e.g. `foxglove.PointCloud`), None on raw and JSON channels.
    pub schema: Option<String>,
    /// The schema's encoding (`protobuf`), None without a schema.
    pub schema_encoding: Option<String>,
    /// The message encoding (`glance-pod`, `protobuf`, `json`).
    pub encoding: String,
    /// The channel's metadata (a raw channel's payload, layout version and size).
    pub metadata: BTreeMap<String, String>,
}

/// A recording loaded into memory.
#[derive(Debug)]
pub struct Recording {
    path: PathBuf,
    channels: BTreeMap<String, ChannelInfo>,
    messages: BTreeMap<String, Vec<Vec<u8>>>,
    log_times: BTreeMap<String, Vec<u64>>,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
    attachments: BTreeMap<String, Vec<u8>>,
}

impl Recording {
    /// Reads the recording at `path`, refusing a file that no Glance recorder wrote.
    pub fn open(path: &Path) -> Result<Self, RecordError> {
        let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
            path: path.to_owned(),
            source,
        })?;
        let mcap = |source| RecordError::Mcap {
            path: path.to_owned(),
            source,
        };
        let mut metadata = BTreeMap::new();
        let mut attachments = BTreeMap::new();
        for record in mcap::read::LinearReader::new(&bytes).map_err(mcap)? {
            match record.map_err(mcap)? {
                mcap::records::Record::Metadata(m) => {
                    metadata.insert(m.name, m.metadata);
                }
                mcap::records::Record::Attachment { header, data, .. } => {
                    attachments.insert(header.name, data.into_owned());
                }
                _ => {}
            }
        }
        let mut channels = BTreeMap::new();
        let mut messages: BTreeMap<String, Vec<Vec<u8>>> = BTreeMap::new();
        let mut log_times: BTreeMap<String, Vec<u64>> = BTreeMap::new();
        for message in mcap::MessageStream::new(&bytes).map_err(mcap)? {
            let message = message.map_err(mcap)?;
            let c = &message.channel;
            channels
                .entry(c.topic.clone())
                .or_insert_with(|| ChannelInfo {
                    schema: c.schema.as_ref().map(|s| s.name.clone()),
                    schema_encoding: c.schema.as_ref().map(|s| s.encoding.clone()),
                    encoding: c.message_encoding.clone(),
                    metadata: c.metadata.clone(),
                });
            log_times
                .entry(c.topic.clone())
                .or_default()
                .push(message.log_time);
            messages
                .entry(c.topic.clone())
                .or_default()
                .push(message.data.into_owned());
        }
        if !metadata.contains_key(ABOUT) {
            return Err(RecordError::Incompatible {
                path: path.to_owned(),
                problem: format!("no '{ABOUT}' metadata: not a recording of glance-recorder"),
            });
        }
        Ok(Self {
            path: path.to_owned(),
            channels,
            messages,
            log_times,
            metadata,
            attachments,
        })
    }

    /// The file read.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Every channel with at least one message, by topic.
    pub fn channels(&self) -> &BTreeMap<String, ChannelInfo> {
        &self.channels
    }

    /// The messages of `channel`, in the order written.
    pub fn messages(&self, channel: &str) -> &[Vec<u8>] {
        self.messages.get(channel).map_or(&[], Vec::as_slice)
    }

    /// When each message of `channel` was taken (CLOCK_MONOTONIC ns), in the order written.
    pub fn log_times(&self, channel: &str) -> &[u64] {
        self.log_times.get(channel).map_or(&[], Vec::as_slice)
    }

    /// The metadata record `name` (`glance`: the run; `glance.totals`: what was recorded).
    pub fn metadata(&self, name: &str) -> Option<&BTreeMap<String, String>> {
        self.metadata.get(name)
    }

    /// The true surface of `object` (OBJ) the recorded driver wrote, if it wrote one.
    pub fn truth_mesh(&self, object: &str) -> Option<&[u8]> {
        self.attachments
            .get(&crate::writer::truth_attachment(object))
            .map(Vec::as_slice)
    }

    /// Whether the recorder finished the file (wrote its totals).
    pub fn finished(&self) -> bool {
        self.metadata.contains_key(TOTALS)
    }

    /// The payloads recorded on `topic`, in the order recorded: each checked to be of this
    /// build's layout and size, and validated.
    pub fn payloads<T: Payload>(&self, topic: &Topic<T>) -> Result<Vec<T>, RecordError> {
        let Some(channel) = self.channels.get(topic.name) else {
            return Ok(Vec::new());
        };
        let error = |index, problem| RecordError::Payload {
            path: self.path.clone(),
            topic: topic.name.to_owned(),
            index,
            problem,
        };
        if let Some(problem) = raw::mismatch::<T>(&channel.metadata) {
            return Err(RecordError::Incompatible {
                path: self.path.clone(),
                problem: format!("{}: {problem}", topic.name),
            });
        }
        self.messages(topic.name)
            .iter()
            .enumerate()
            .map(|(i, bytes)| {
                if bytes.len() != size_of::<T>() {
                    return Err(error(
                        i,
                        format!(
                            "{} bytes, a {} has {}",
                            bytes.len(),
                            T::NAME,
                            size_of::<T>()
                        ),
                    ));
                }
                let payload: T = bytemuck::pod_read_unaligned(bytes);
                payload.validate().map_err(|e| error(i, e.to_string()))?;
                Ok(payload)
            })
            .collect()
    }
}
