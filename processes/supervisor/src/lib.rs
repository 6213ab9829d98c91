//! Supervision of a Glance pipeline's processes: the pipeline config, starting children in
//! dependency order, readiness, restarts with back-off, signals, stopping, and the per-stage
//! latency merged from every process. It knows processes, not trials: a trial protocol plugs
//! in as a [`supervise::Protocol`].

#![warn(missing_docs)]

pub mod bench;
pub mod budget;
pub mod check;
pub mod child;
pub mod config;
pub mod exec;
pub mod latency;
pub mod run;
pub mod supervise;
pub mod text_table;
pub mod topics;
