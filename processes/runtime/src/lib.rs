//! Plumbing every Glance process shares: an iceoryx2 node under an instance prefix, typed
//! publish/subscribe channels paired with event services, an event-driven wait loop with
//! deadlines, stage clocks, latency histograms that the supervisor collects, readiness and
//! signal handling.

#![warn(missing_docs)]

pub mod channel;
pub mod cleanup;
pub mod clock;
pub mod context;
pub mod driver_ports;
pub mod dump_writer;
pub mod env;
pub mod error;
pub mod event_loop;
pub mod fault;
pub mod frame_link;
pub mod handlers;
pub mod instance;
pub mod json_lines;
pub mod lock;
pub mod logging;
pub mod metrics;
pub mod poll;
pub mod reflex_log;
pub mod refusal_log;
pub mod run_folder;
pub mod sched;
pub mod settings;

pub use channel::{Publisher, Received, Subscriber};
pub use cleanup::{
    StaleCleanup, files_of, remove_instance_files, remove_stale_resources, restrict_instance_files,
};
pub use context::{ProcessContext, termination_requested};
pub use driver_ports::DriverPorts;
pub use error::RuntimeError;
pub use event_loop::{EventLoop, Flow, LoopExit, Source, Wake, Wakeable};
pub use handlers::Handlers;
pub use instance::Instance;
pub use lock::{InstanceLock, LockError};
pub use metrics::{CpuUsage, Metrics, MetricsDump};
pub use poll::poll_until;
pub use run_folder::RunFolder;
pub use settings::{Settings, SettingsArgs, load_settings, objects_to_check};
