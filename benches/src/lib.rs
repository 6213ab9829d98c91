//! The cross-process transport benchmark run by `glance bench`: an echo peer and a driver
//! that measure a point-cloud hop and a tactile frame -> contacts round trip over iceoryx2
//! (event-driven, or spinning before blocking) and over a copying Unix-domain socket.

#![warn(missing_docs)]

pub mod ipc;
pub mod scenario;
pub mod uds;

pub use scenario::{CpuTracker, Scenario, Transport};
