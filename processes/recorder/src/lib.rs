//! Recording a Glance run to MCAP, and reading it back.
//!
//! Every topic of the run is written twice: once as its fixed-layout payload, byte for byte
//! (`raw` channels named like the topic, e.g. `hand/state`), so `glance-replay` can play the
//! driver's side again; and once as what Foxglove draws (`/camera/cloud`, `/gpis/surface`,
//! `/hand/contacts`, `/tf`, `/tactile/pads`, `/trial/result`, ...), with Foxglove's own schemas.

#![warn(missing_docs)]

pub mod error;
pub mod raw;
pub mod reader;
pub mod scene;
pub mod visual;
pub mod writer;

pub use error::RecordError;
pub use reader::Recording;
pub use writer::{Compression, RecordWriter, RecorderSettings};
