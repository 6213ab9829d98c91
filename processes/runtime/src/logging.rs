//! Logging set-up shared by every Glance binary.

use iceoryx2::prelude::{LogLevel, set_log_level_from_env_or};
use tracing_subscriber::EnvFilter;

/// Logs to stderr at `RUST_LOG` (default `info`), and keeps iceoryx2's own log at warnings
/// unless `IOX2_LOG_LEVEL` says otherwise.
pub fn init() {
    set_log_level_from_env_or(LogLevel::Warn);
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info"));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_target(false)
        .try_init();
}
