//! The driver's side of a recorded run, to play back: per trial its start and camera cloud,
//! per command the recorded command, the tactile frames of its close and its reply.

#![warn(missing_docs)]

pub mod script;

pub use script::{CommandId, Script, ScriptError};
