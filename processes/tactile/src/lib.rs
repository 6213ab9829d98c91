//! Tactile extraction for the SDH2: from one taxel frame (six pads and their poses) to one
//! contact estimate per finger. It knows the pad geometry and calibration
//! ([`glance_kinematics::pad`]) and nothing of who filled the frame, so the simulator and a
//! hardware driver feed it alike.

#![warn(missing_docs)]

pub mod config;
pub mod extract;

pub use config::{ConfigError, TactileConfig};
pub use extract::{Extractor, PadReading};
