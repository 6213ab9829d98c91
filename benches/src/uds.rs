//! The reference transport: a Unix-domain stream socket. Every message is copied into a send
//! buffer, into the kernel and out again, which is what zero-copy shared memory avoids.

use std::io::{ErrorKind, Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use bytemuck::Zeroable;
use glance_runtime::ProcessContext;
use glance_runtime::clock::monotonic_ns;
use shared_types::{ContactSet, Payload, PointCloud, Stage, StageEvent, TactileFrame};
use tracing::info;

use crate::scenario::{
    CpuTracker, MEASURED, Plan, Scenario, Transport, contacts_from, fill_cloud, fill_frame,
    record_round_trip,
};

const KIND_CLOUD: u8 = 1;
const KIND_FRAME: u8 = 2;
/// How often a blocked echo looks for SIGTERM.
const POLL: Duration = Duration::from_millis(100);

/// The socket path of an instance (short enough for the 108-byte limit of `sun_path`).
pub fn socket_path(instance: &str) -> PathBuf {
    std::env::temp_dir().join(format!("glance-{instance}-latency.sock"))
}

fn cloud_fixed_len() -> usize {
    core::mem::offset_of!(PointCloud, points)
}

/// Echo peer: serves one driver connection at a time until SIGTERM.
pub fn echo(ctx: &ProcessContext, socket: &Path) -> Result<()> {
    let _ = std::fs::remove_file(socket);
    let listener =
        UnixListener::bind(socket).with_context(|| format!("binding {}", socket.display()))?;
    listener.set_nonblocking(true)?;
    ctx.notify_ready()?;
    let mut cloud: Box<PointCloud> = bytemuck::allocation::zeroed_box();
    let mut frame: Box<TactileFrame> = bytemuck::allocation::zeroed_box();
    let mut reply = ContactSet::zeroed();
    let mut cpu = CpuTracker::default();
    let hop_stage = Scenario::CloudHop.stage(Transport::Uds);
    while !ctx.termination_requested() {
        let mut stream = match listener.accept() {
            Ok((stream, _)) => stream,
            Err(e) if e.kind() == ErrorKind::WouldBlock => {
                std::thread::sleep(Duration::from_millis(5));
                continue;
            }
            Err(e) => return Err(e).context("accepting a driver connection"),
        };
        stream.set_nonblocking(false)?;
        stream.set_read_timeout(Some(POLL))?;
        loop {
            let mut kind = [0u8; 1];
            match stream.read(&mut kind) {
                Ok(0) => break,
                Ok(_) => {}
                Err(e)
                    if matches!(
                        e.kind(),
                        ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                    ) =>
                {
                    if ctx.termination_requested() {
                        break;
                    }
                    continue;
                }
                Err(e) => return Err(e).context("reading from the driver"),
            }
            match kind[0] {
                KIND_CLOUD => {
                    let bytes = bytemuck::bytes_of_mut(cloud.as_mut());
                    stream.read_exact(&mut bytes[..cloud_fixed_len()])?;
                    if cloud.count as usize > cloud.points.len() {
                        bail!(
                            "cloud count {} exceeds the capacity {}",
                            cloud.count,
                            cloud.points.len()
                        );
                    }
                    let used = cloud.used_len();
                    stream.read_exact(
                        &mut bytemuck::bytes_of_mut(cloud.as_mut())[cloud_fixed_len()..used],
                    )?;
                    let received = monotonic_ns();
                    cloud.validate()?;
                    cloud
                        .header
                        .push_stamp(Stage::Probe, StageEvent::Receive, received);
                    if cloud.header.attempt == MEASURED
                        && let Some(sent) = cloud.header.last(StageEvent::Publish)
                    {
                        ctx.metrics()
                            .record(&hop_stage, received.saturating_sub(sent.t_ns));
                        cpu.note(Scenario::CloudHop);
                    }
                    reply = ContactSet::zeroed();
                    reply.header = cloud.header;
                }
                KIND_FRAME => {
                    stream.read_exact(bytemuck::bytes_of_mut(frame.as_mut()))?;
                    frame.validate()?;
                    if frame.header.attempt == MEASURED {
                        cpu.note(Scenario::TactileRtt);
                    }
                    contacts_from(&frame, &mut reply);
                }
                other => bail!("unknown message kind {other} from the driver"),
            }
            reply
                .header
                .push_stamp(Stage::Probe, StageEvent::Publish, monotonic_ns());
            stream.write_all(bytemuck::bytes_of(&reply))?;
        }
        cpu.store(&mut ctx.metrics(), Transport::Uds);
        ctx.dump_metrics()?;
    }
    cpu.store(&mut ctx.metrics(), Transport::Uds);
    let _ = std::fs::remove_file(socket);
    Ok(())
}

/// Driver: the same plan as over iceoryx2, paced by sleeping to the next period.
pub fn drive(ctx: &ProcessContext, socket: &Path, plan: &Plan) -> Result<()> {
    let mut stream = UnixStream::connect(socket)
        .with_context(|| format!("connecting to {}", socket.display()))?;
    stream.set_read_timeout(Some(Duration::from_millis(plan.reply_timeout_ms)))?;
    let mut cloud: Box<PointCloud> = bytemuck::allocation::zeroed_box();
    let mut frame: Box<TactileFrame> = bytemuck::allocation::zeroed_box();
    let mut reply = ContactSet::zeroed();
    let mut buffer = Vec::with_capacity(1 + core::mem::size_of::<PointCloud>());
    let mut cpu = CpuTracker::default();
    let period = Duration::from_micros(plan.period_us);
    for scenario in Scenario::ALL {
        let mut next = Instant::now();
        for seq in 0..plan.warmup + plan.count {
            next += period;
            if let Some(wait) = next.checked_duration_since(Instant::now()) {
                std::thread::sleep(wait);
            }
            let measured = seq >= plan.warmup;
            buffer.clear();
            match scenario {
                Scenario::CloudHop => {
                    fill_cloud(&mut cloud, seq, scenario as u32, measured);
                    cloud
                        .header
                        .push_stamp(Stage::Probe, StageEvent::Publish, monotonic_ns());
                    buffer.push(KIND_CLOUD);
                    buffer
                        .extend_from_slice(&bytemuck::bytes_of(cloud.as_ref())[..cloud.used_len()]);
                    cloud.header.stamp_count = 0;
                }
                Scenario::TactileRtt => {
                    fill_frame(&mut frame, seq, measured);
                    frame
                        .header
                        .push_stamp(Stage::Probe, StageEvent::Publish, monotonic_ns());
                    buffer.push(KIND_FRAME);
                    buffer.extend_from_slice(bytemuck::bytes_of(frame.as_ref()));
                    frame.header.stamp_count = 0;
                }
            }
            stream.write_all(&buffer)?;
            stream
                .read_exact(bytemuck::bytes_of_mut(&mut reply))
                .with_context(|| format!("no reply to message {seq} of {}", scenario.label()))?;
            let received = monotonic_ns();
            reply.validate()?;
            if reply.header.seq != seq {
                bail!(
                    "reply to message {} arrived for message {seq}",
                    reply.header.seq
                );
            }
            if measured {
                cpu.note(scenario);
                if scenario == Scenario::TactileRtt {
                    record_round_trip(&mut ctx.metrics(), Transport::Uds, &reply.header, received);
                }
            }
        }
        info!(transport = "uds", scenario = scenario.label(), "done");
    }
    cpu.store(&mut ctx.metrics(), Transport::Uds);
    Ok(())
}
