//! The reference transport: a Unix-domain stream socket. Every message is copied into a send
//! buffer, into the kernel and out again, which is what zero-copy shared memory avoids.

use std::io::{ErrorKind, Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result, bail};
use bytemuck::Zeroable;
use glance_runtime::ProcessContext;
use glance_runtime::clock::monotonic_ns;
use shared_types::{ContactSet, Header, Payload, PointCloud, Stage, StageEvent, TactileFrame};

use crate::scenario::{
    CpuTracker, Link, MEASURED, Plan, Scenario, Transport, contacts_from, fill_cloud, fill_frame,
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

/// The driver's end of the socket: every message is copied into one buffer and written.
struct SocketLink {
    stream: UnixStream,
    timeout: Option<Duration>,
    cloud: Box<PointCloud>,
    frame: Box<TactileFrame>,
    buffer: Vec<u8>,
}

/// Appends `kind` and the first `len` bytes of `payload` to `buffer`, stamped as published
/// now; the stamp is taken off again, so the next fill starts without one.
fn stamp_into<T: Payload>(buffer: &mut Vec<u8>, kind: u8, payload: &mut T, len: usize) {
    payload
        .header_mut()
        .push_stamp(Stage::Probe, StageEvent::Publish, monotonic_ns());
    buffer.push(kind);
    buffer.extend_from_slice(&bytemuck::bytes_of(payload)[..len]);
    payload.header_mut().stamp_count = 0;
}

impl Link for SocketLink {
    fn send(&mut self, scenario: Scenario, seq: u64, measured: bool) -> Result<()> {
        self.buffer.clear();
        match scenario {
            Scenario::CloudHop => {
                fill_cloud(&mut self.cloud, seq, measured);
                let used = self.cloud.used_len();
                stamp_into(&mut self.buffer, KIND_CLOUD, self.cloud.as_mut(), used);
            }
            Scenario::TactileRtt => {
                fill_frame(&mut self.frame, seq, measured);
                let size = core::mem::size_of::<TactileFrame>();
                stamp_into(&mut self.buffer, KIND_FRAME, self.frame.as_mut(), size);
            }
        }
        self.stream.write_all(&self.buffer)?;
        Ok(())
    }

    fn reply(
        &mut self,
        scenario: Scenario,
        seq: u64,
        timeout: Duration,
    ) -> Result<Option<(Header, u64)>> {
        if self.timeout != Some(timeout) {
            self.stream.set_read_timeout(Some(timeout))?;
            self.timeout = Some(timeout);
        }
        let mut reply = ContactSet::zeroed();
        self.stream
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
        Ok(Some((reply.header, received)))
    }
}

/// Driver: the plan over the socket ([`Plan::drive`]).
pub fn drive(ctx: &ProcessContext, socket: &Path, plan: &Plan) -> Result<()> {
    let stream = UnixStream::connect(socket)
        .with_context(|| format!("connecting to {}", socket.display()))?;
    let mut link = SocketLink {
        stream,
        timeout: None,
        cloud: bytemuck::allocation::zeroed_box(),
        frame: bytemuck::allocation::zeroed_box(),
        buffer: Vec::with_capacity(1 + core::mem::size_of::<PointCloud>()),
    };
    plan.drive(ctx, Transport::Uds, &mut link)
}
