//! `glance-latency`: a peer of the transport benchmark that `glance bench` starts (see
//! configs/latency.toml). `echo` answers; `drive` sends and measures, then exits.

use std::time::Duration;

use anyhow::Result;
use clap::{Parser, Subcommand};
use glance_benches::scenario::Plan;
use glance_benches::{Transport, ipc, raw, uds};
use glance_runtime::ProcessContext;
use shared_types::Stage;

#[derive(Parser)]
#[command(
    about = "Peer process of Glance's transport latency benchmark (started by `glance bench`)",
    long_about = "Peer process of Glance's transport latency benchmark. `glance bench` starts one \
        `echo` per transport and one `drive`; the driver sends a 64 KiB point cloud and a tactile \
        frame per period, the echo answers, and both record latency and CPU time into the \
        metrics dump the supervisor reads."
)]
struct Cli {
    #[command(subcommand)]
    role: Role,
}

#[derive(Subcommand)]
enum Role {
    /// Answer the driver over one transport until SIGTERM.
    Echo {
        #[arg(long, value_enum)]
        transport: Transport,
        /// Polling before blocking, microseconds (the polling transports only).
        #[arg(long, default_value_t = 2000)]
        poll_us: u64,
    },
    /// Measure every listed transport in turn, then exit.
    Drive {
        #[arg(
            long,
            value_enum,
            value_delimiter = ',',
            default_value = "iceoryx2-event,iceoryx2-poll,raw-event,raw-poll,uds"
        )]
        transports: Vec<Transport>,
        /// Measured messages per scenario and transport.
        #[arg(long, default_value_t = 2000)]
        count: u64,
        /// Unmeasured messages sent first.
        #[arg(long, default_value_t = 200)]
        warmup: u64,
        /// Time between messages, microseconds (the reflex loop runs at 1 kHz).
        #[arg(long, default_value_t = 1000)]
        period_us: u64,
        /// Polling before blocking, microseconds (the polling transports only).
        #[arg(long, default_value_t = 2000)]
        poll_us: u64,
        /// Reply deadline, milliseconds.
        #[arg(long, default_value_t = 1000)]
        reply_timeout_ms: u64,
    },
}

fn poll_of(transport: Transport, poll_us: u64) -> Duration {
    if transport.polls() {
        Duration::from_micros(poll_us)
    } else {
        Duration::ZERO
    }
}

fn main() -> Result<()> {
    glance_runtime::logging::init();
    let cli = Cli::parse();
    let ctx = ProcessContext::from_env("latency", Stage::Probe)?;
    let socket = uds::socket_path(ctx.instance().name());
    match cli.role {
        Role::Echo { transport, poll_us } => match transport {
            Transport::Uds => uds::echo(&ctx, &socket),
            t @ (Transport::RawEvent | Transport::RawPoll) => {
                raw::echo(&ctx, t, poll_of(t, poll_us))
            }
            t => ipc::echo(&ctx, t, poll_of(t, poll_us)),
        },
        Role::Drive {
            transports,
            count,
            warmup,
            period_us,
            poll_us,
            reply_timeout_ms,
        } => {
            let plan = Plan {
                count,
                warmup,
                period_us,
                reply_timeout_ms,
            };
            ctx.notify_ready()?;
            for t in transports {
                match t {
                    Transport::Uds => uds::drive(&ctx, &socket, &plan)?,
                    Transport::RawEvent | Transport::RawPoll => {
                        raw::drive(&ctx, t, poll_of(t, poll_us), &plan)?
                    }
                    t => ipc::drive(&ctx, t, poll_of(t, poll_us), &plan)?,
                }
            }
            Ok(())
        }
    }
}
