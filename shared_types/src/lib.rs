//! Fixed-layout payloads that Glance processes exchange over iceoryx2 shared memory.
//!
//! Every payload is `#[repr(C)]`, has no implicit padding (so it is [`bytemuck::Pod`] and can be
//! zero-initialised in place or copied as bytes), starts with a [`Header`], and has a
//! `validate()` that a receiver runs before trusting it. This crate holds data and checks only;
//! behaviour lives in the process crates.

#![warn(missing_docs)]

#[macro_use]
mod checked_enum;

#[macro_use]
pub mod payload;

pub mod contacts;
pub mod control;
pub mod error;
pub mod fault;
pub mod geometry;
pub mod gpis;
pub mod hand;
pub mod header;
pub mod hold;
pub mod point_cloud;
pub mod result;
pub mod tactile;
pub mod text;
pub mod topics;

pub use contacts::{ContactSet, FingerContact};
pub use control::{Method, Phase, TrialControl};
pub use error::{Field, Problem, ValidationError};
pub use fault::{FAULT_MESSAGE_CAPACITY, TrialFault};
pub use geometry::Pose;
pub use gpis::GpisModel;
pub use hand::{HandCommand, HandMode, HandState, HandStatus};
pub use header::{Header, Stage, StageEvent, StageStamp};
pub use hold::{CarryRating, FingerLoad, HoldFields, HoldLoads, HoldSteps, STANDARD_GRAVITY};
pub use payload::{LAYOUT_ATTRIBUTE, LAYOUT_VERSION, Payload};
pub use point_cloud::PointCloud;
pub use result::{QUERY_DIM, ResultKind, STABLE_PFC, TrialResult};
pub use tactile::{PAD_COLS, PADS, PadKind, TAXEL_MAX, TactileFrame, TactilePad};
pub use topics::{QoS, Topic};

/// Number of fingers of the SDH2 hand (thumb, finger 1, finger 3), and so of contacts per grasp.
pub const FINGERS: usize = 3;
/// Number of actuated joints of the SDH2 hand.
pub const HAND_JOINTS: usize = 7;
