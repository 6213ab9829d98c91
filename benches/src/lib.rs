//! The cross-process transport benchmark run by `glance bench`: an echo peer and a driver
//! that measure a point-cloud hop and a tactile frame -> contacts round trip over Glance's
//! iceoryx2 path and over iceoryx2's own API (each blocking on the event, or polling first),
//! and over a copying Unix-domain socket.

#![warn(missing_docs)]

pub mod ipc;
pub mod raw;
pub mod scenario;
pub mod uds;

pub use scenario::{CpuTracker, Scenario, Transport};
