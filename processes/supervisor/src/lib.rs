//! The `glance` supervisor: reads a pipeline config, starts the processes in dependency order,
//! watches and restarts them, stops them all at the end, and reports per-stage latency.

pub mod bench;
pub mod check;
pub mod child;
pub mod config;
pub mod exec;
pub mod experiment;
pub mod latency;
pub mod report;
pub mod results;
pub mod run;
pub mod soak;
pub mod supervise;
pub mod text_table;
pub mod trials;
