//! The MCAP file of a run: every payload byte for byte on its topic's raw channel, its
//! Foxglove views beside it, the run's description as metadata, and what was recorded (counts,
//! frames missing) at the end.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use glance_kinematics::HandModel;
use serde::{Deserialize, Serialize};
use shared_types::{LAYOUT_VERSION, TactileFrame, Topic};

use crate::error::RecordError;
use crate::raw;
use crate::visual::{Scene, Views, Visualize, latency};

/// How the MCAP chunks are compressed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Compression {
    /// Uncompressed chunks.
    None,
    /// LZ4: the fastest.
    Lz4,
    /// Zstandard: the smallest (the default).
    #[default]
    Zstd,
}

/// What a recording holds and how it is written: the `[record]` table of a pipeline config.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, clap::Args)]
#[serde(deny_unknown_fields)]
pub struct RecorderSettings {
    /// Chunk compression.
    #[serde(default)]
    #[arg(long, value_enum, default_value_t = Compression::Zstd)]
    pub compression: Compression,
    /// Cells per axis of the grid the shape model's surface is drawn on (`/gpis/surface`).
    #[serde(default = "default_mesh_grid")]
    #[arg(long, default_value_t = default_mesh_grid())]
    pub mesh_grid: usize,
}

fn default_mesh_grid() -> usize {
    24
}

impl Default for RecorderSettings {
    fn default() -> Self {
        Self {
            compression: Compression::default(),
            mesh_grid: default_mesh_grid(),
        }
    }
}

impl RecorderSettings {
    /// Refuses a grid too coarse to draw a surface or too fine to draw one per update.
    pub fn check(&self) -> Result<(), String> {
        if !(4..=64).contains(&self.mesh_grid) {
            return Err(format!("mesh_grid {} is outside 4..=64", self.mesh_grid));
        }
        Ok(())
    }

    /// The recorder's command-line arguments for these settings.
    pub fn args(&self) -> Vec<String> {
        let compression = match self.compression {
            Compression::None => "none",
            Compression::Lz4 => "lz4",
            Compression::Zstd => "zstd",
        };
        vec![
            "--compression".into(),
            compression.into(),
            "--mesh-grid".into(),
            self.mesh_grid.to_string(),
        ]
    }
}

/// The metadata record a recording is described by.
pub const ABOUT: &str = "glance";
/// The metadata record written at the end: messages per topic, tactile frames missing.
pub const TOTALS: &str = "glance.totals";

/// The attachment that holds the true surface of `object`.
pub fn truth_attachment(object: &str) -> String {
    format!("truth/{object}.obj")
}

/// What a finished recording holds.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Totals {
    /// Payloads recorded per topic.
    pub messages: BTreeMap<String, u64>,
    /// Tactile frames of a close that never reached the recorder (a gap in the frame numbers:
    /// the recorder fell a whole buffer behind).
    pub frames_missing: u64,
}

/// Writes one run's recording.
pub struct RecordWriter {
    path: PathBuf,
    mcap: mcap::Writer<BufWriter<File>>,
    channels: HashMap<&'static str, u16>,
    sequence: u32,
    scene: Scene,
    totals: Totals,
    /// The last tactile frame seen: (trial, attempt, frame number).
    last_frame: Option<(u32, u32, u32)>,
}

impl RecordWriter {
    /// Creates the recording at `path` (refusing to overwrite one), described by `about`
    /// (run, configs, versions) beside the writer's own version and clock; the shape model's
    /// surfaces carry its variance when `gpis_settings` (the run folder's) appears.
    pub fn create(
        path: &Path,
        settings: &RecorderSettings,
        hand: HandModel,
        gpis_settings: Option<PathBuf>,
        about: BTreeMap<String, String>,
    ) -> Result<Self, RecordError> {
        let io = |source| RecordError::Io {
            path: path.to_owned(),
            source,
        };
        let file = File::create_new(path).map_err(io)?;
        let compression = match settings.compression {
            Compression::None => None,
            Compression::Lz4 => Some(mcap::Compression::Lz4),
            Compression::Zstd => Some(mcap::Compression::Zstd),
        };
        let mcap = mcap::WriteOptions::new()
            .compression(compression)
            .profile("")
            .library(format!("glance-recorder {}", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .map_err(|source| RecordError::Mcap {
                path: path.to_owned(),
                source,
            })?;
        let mut writer = Self {
            path: path.to_owned(),
            mcap,
            channels: HashMap::new(),
            sequence: 0,
            scene: Scene::new(hand, settings.mesh_grid, gpis_settings),
            totals: Totals::default(),
            last_frame: None,
        };
        let mut metadata = about;
        metadata.insert("glance_version".into(), env!("CARGO_PKG_VERSION").into());
        metadata.insert("layout_version".into(), LAYOUT_VERSION.to_string());
        metadata.insert(
            "clock".into(),
            "log and publish times are CLOCK_MONOTONIC nanoseconds".into(),
        );
        writer.metadata(ABOUT, metadata)?;
        Ok(writer)
    }

    fn mcap_error(&self) -> impl Fn(mcap::McapError) -> RecordError + '_ {
        |source| RecordError::Mcap {
            path: self.path.clone(),
            source,
        }
    }

    fn metadata(
        &mut self,
        name: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<(), RecordError> {
        let record = mcap::records::Metadata {
            name: name.to_owned(),
            metadata,
        };
        self.mcap.write_metadata(&record).map_err(self.mcap_error())
    }

    /// The channel `name`, added on first use.
    fn channel(
        &mut self,
        name: &'static str,
        schema: Option<&foxglove::Schema>,
        encoding: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<u16, RecordError> {
        if let Some(&id) = self.channels.get(name) {
            return Ok(id);
        }
        let schema_id = match schema {
            Some(s) => self
                .mcap
                .add_schema(&s.name, &s.encoding, &s.data)
                .map_err(self.mcap_error())?,
            None => 0,
        };
        let id = self
            .mcap
            .add_channel(schema_id, name, encoding, &metadata)
            .map_err(self.mcap_error())?;
        self.channels.insert(name, id);
        Ok(id)
    }

    fn write(
        &mut self,
        channel: u16,
        log_time: u64,
        publish_time: u64,
        data: &[u8],
    ) -> Result<(), RecordError> {
        self.sequence = self.sequence.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.sequence,
            log_time,
            publish_time,
        };
        self.mcap
            .write_to_known_channel(&header, data)
            .map_err(self.mcap_error())
    }

    /// Records `payload` of `topic`, taken at `log_time` (CLOCK_MONOTONIC ns): its bytes, its
    /// views and its stamps.
    pub fn record<T: Visualize>(
        &mut self,
        topic: &Topic<T>,
        payload: &T,
        log_time: u64,
    ) -> Result<(), RecordError> {
        let published = payload
            .header()
            .stamps()
            .first()
            .map_or(log_time, |s| s.t_ns);
        let raw = self.channel(topic.name, None, raw::ENCODING, raw::metadata::<T>())?;
        self.write(raw, log_time, published, bytemuck::bytes_of(payload))?;
        *self
            .totals
            .messages
            .entry(topic.name.to_owned())
            .or_default() += 1;

        let mut views = Views::default();
        payload
            .views(&mut self.scene, log_time, &mut views)
            .map_err(|message| RecordError::Encode {
                path: self.path.clone(),
                channel: topic.name.to_owned(),
                message,
            })?;
        let stamps = latency(topic.name, payload, log_time);
        views
            .json("/latency", &stamps)
            .map_err(|message| RecordError::Encode {
                path: self.path.clone(),
                channel: "/latency".to_owned(),
                message,
            })?;
        for view in views.0 {
            let id = self.channel(
                view.channel,
                view.schema.as_ref(),
                &view.encoding,
                BTreeMap::new(),
            )?;
            self.write(id, log_time, published, &view.data)?;
        }
        Ok(())
    }

    /// Counts the frames a close skipped since the last one (frame numbers run from 1 within
    /// a command; a resent frame repeats its number).
    pub fn note_frame(&mut self, frame: &TactileFrame) {
        let h = frame.header;
        let number = (h.seq & u64::from(u32::MAX)) as u32;
        let missing = match self.last_frame {
            Some((trial, attempt, last)) if (trial, attempt) == (h.trial, h.attempt) => {
                match number.cmp(&last) {
                    std::cmp::Ordering::Equal => 0,
                    std::cmp::Ordering::Greater => number - last - 1,
                    std::cmp::Ordering::Less => number.saturating_sub(1),
                }
            }
            _ => number.saturating_sub(1),
        };
        self.totals.frames_missing += u64::from(missing);
        self.last_frame = Some((h.trial, h.attempt, number));
    }

    /// Attaches the true surface of `object` (OBJ, world frame) the driver wrote, so that a
    /// replay's report has the Hausdorff distance the recorded run's had.
    pub fn attach_truth(&mut self, object: &str, obj: &[u8]) -> Result<(), RecordError> {
        let attachment = mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: truth_attachment(object),
            media_type: "model/obj".to_owned(),
            data: obj.into(),
        };
        self.mcap.attach(&attachment).map_err(self.mcap_error())
    }

    /// Ends the recording: the totals, then MCAP's summary and footer.
    pub fn finish(mut self) -> Result<Totals, RecordError> {
        let totals = self.totals.clone();
        let mut metadata: BTreeMap<String, String> = totals
            .messages
            .iter()
            .map(|(topic, n)| (format!("messages/{topic}"), n.to_string()))
            .collect();
        metadata.insert("frames_missing".into(), totals.frames_missing.to_string());
        self.metadata(TOTALS, metadata)?;
        self.mcap.finish().map_err(self.mcap_error())?;
        Ok(totals)
    }
}
