//! What the benchmark measures, and the parts both transports share.

use std::time::{Duration, Instant};

use glance_runtime::clock::process_cpu_ns;
use glance_runtime::metrics::bench_stage;
use glance_runtime::{CpuUsage, Metrics, ProcessContext, termination_requested};
use shared_types::point_cloud::CLOUD_CAPACITY;
use shared_types::{ContactSet, FINGERS, Header, PointCloud, Pose, StageEvent, TactileFrame};
use tracing::{info, warn};

/// A transport under test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Transport {
    /// Glance's path over iceoryx2, blocking in a WaitSet until the event arrives.
    #[value(name = "iceoryx2-event")]
    Iceoryx2Event,
    /// Glance's path over iceoryx2, polling (yielding the vCPU) before it blocks.
    #[value(name = "iceoryx2-poll")]
    Iceoryx2Poll,
    /// iceoryx2's own API without Glance's runtime, blocking on the event.
    #[value(name = "raw-event")]
    RawEvent,
    /// iceoryx2's own API without Glance's runtime, polling before it blocks.
    #[value(name = "raw-poll")]
    RawPoll,
    /// A Unix-domain stream socket: the payload is copied into and out of the kernel.
    #[value(name = "uds")]
    Uds,
}

impl Transport {
    /// The name used in stage names and tables.
    pub const fn label(self) -> &'static str {
        match self {
            Transport::Iceoryx2Event => "iceoryx2-event",
            Transport::Iceoryx2Poll => "iceoryx2-poll",
            Transport::RawEvent => "raw-event",
            Transport::RawPoll => "raw-poll",
            Transport::Uds => "uds",
        }
    }

    /// Whether the transport polls before it blocks.
    pub const fn polls(self) -> bool {
        matches!(self, Transport::Iceoryx2Poll | Transport::RawPoll)
    }
}

/// A measured exchange; carried in `header.trial` so the echo knows what it is echoing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scenario {
    /// A 64 KiB point cloud, one way (measured at the receiver); a small ack paces the driver.
    CloudHop = 1,
    /// A tactile frame out, the contact set back (measured at the driver).
    TactileRtt = 2,
}

impl Scenario {
    /// Both scenarios, in the order they run.
    pub const ALL: [Scenario; 2] = [Scenario::CloudHop, Scenario::TactileRtt];

    /// The name used in stage names and tables.
    pub const fn label(self) -> &'static str {
        match self {
            Scenario::CloudHop => "cloud-hop",
            Scenario::TactileRtt => "tactile-rtt",
        }
    }

    /// The scenario carried in `header.trial`, if any.
    pub fn from_trial(trial: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|s| *s as u32 == trial)
    }

    /// The stage name this scenario is recorded under for `transport`.
    pub fn stage(self, transport: Transport) -> String {
        bench_stage(self.label(), transport.label())
    }
}

/// `header.attempt` of a message that counts (warm-up messages carry 0).
pub const MEASURED: u32 = 1;

/// Size of the point cloud the hop moves: as many points as fit in 64 KiB with the header.
pub const HOP_BYTES: usize = 64 * 1024;

/// Points in a 64 KiB cloud.
pub fn hop_points() -> usize {
    ((HOP_BYTES - core::mem::offset_of!(PointCloud, points)) / core::mem::size_of::<[f32; 3]>())
        .min(CLOUD_CAPACITY)
}

/// Fills a cloud with `hop_points()` points on a small sphere.
pub fn fill_cloud(cloud: &mut PointCloud, seq: u64, measured: bool) {
    cloud.header.seq = seq;
    cloud.header.trial = Scenario::CloudHop as u32;
    cloud.header.attempt = u32::from(measured);
    cloud.camera_pose = Pose::IDENTITY;
    let n = hop_points();
    cloud.count = n as u32;
    for (i, p) in cloud.points[..n].iter_mut().enumerate() {
        let a = i as f32 * 0.01;
        *p = [0.05 * a.cos(), 0.05 * a.sin(), 0.001 * (i % 100) as f32];
    }
}

/// Fills a tactile frame whose pads press with a pattern that depends on `seq`.
pub fn fill_frame(frame: &mut TactileFrame, seq: u64, measured: bool) {
    frame.header.seq = seq;
    frame.header.trial = Scenario::TactileRtt as u32;
    frame.header.attempt = u32::from(measured);
    frame.set_standard_pads();
    for (i, pad) in frame.pads.iter_mut().enumerate() {
        let used = (pad.rows * pad.cols) as usize;
        pad.taxels[(seq as usize + i) % used] = 2048;
    }
}

/// The echo's work on a frame: per finger, contact when any taxel is pressed, force from the
/// taxel sum, point at the pressure-weighted pad position.
pub fn contacts_from(frame: &TactileFrame, out: &mut ContactSet) {
    out.header = frame.header;
    for finger in 0..FINGERS {
        let mut sum = 0u64;
        for pad in frame.pads.iter().filter(|p| p.finger as usize == finger) {
            sum += pad.used().iter().map(|&v| u64::from(v)).sum::<u64>();
        }
        let c = &mut out.fingers[finger];
        c.valid = u32::from(sum > 0);
        c.force = sum as f64 / 4095.0;
        c.point = frame.pads[2 * finger].pose.position;
        c.normal = [0.0, 0.0, 1.0];
    }
}

/// Records a tactile round trip from the reply's stamps: the whole trip under the scenario's
/// stage, and its two legs (driver -> echo reply sent, echo -> driver) under `bench-leg/...`,
/// which show on which side the time goes.
pub fn record_round_trip(
    metrics: &mut Metrics,
    transport: Transport,
    reply: &Header,
    received_ns: u64,
) {
    let stamps = reply.stamps();
    let (Some(sent), Some(echoed)) = (stamps.first(), reply.last(StageEvent::Publish)) else {
        return;
    };
    metrics.record(
        &Scenario::TactileRtt.stage(transport),
        received_ns.saturating_sub(sent.t_ns),
    );
    metrics.record(
        &format!("bench-leg/tactile-out/{}", transport.label()),
        echoed.t_ns.saturating_sub(sent.t_ns),
    );
    metrics.record(
        &format!("bench-leg/tactile-back/{}", transport.label()),
        received_ns.saturating_sub(echoed.t_ns),
    );
}

/// Process CPU time between the first and the last measured message of each scenario.
#[derive(Debug, Default)]
pub struct CpuTracker {
    spans: [Option<(u64, u64, u64)>; 2],
}

impl CpuTracker {
    /// Notes that a measured message of `scenario` was handled now.
    pub fn note(&mut self, scenario: Scenario) {
        let now = process_cpu_ns();
        let span = &mut self.spans[scenario as usize - 1];
        *span = match *span {
            None => Some((now, now, 0)),
            Some((first, _, n)) => Some((first, now, n + 1)),
        };
    }

    /// Stores CPU per message of every scenario seen into `metrics`.
    pub fn store(&self, metrics: &mut Metrics, transport: Transport) {
        for scenario in Scenario::ALL {
            if let Some((first, last, intervals)) = self.spans[scenario as usize - 1]
                && intervals > 0
            {
                metrics.set_cpu(
                    &scenario.stage(transport),
                    CpuUsage {
                        cpu_ns: last - first,
                        messages: intervals,
                    },
                );
            }
        }
    }
}

/// Measurement plan of the driver.
#[derive(Debug, Clone, Copy)]
pub struct Plan {
    /// Measured messages per scenario and transport.
    pub count: u64,
    /// Unmeasured messages sent first.
    pub warmup: u64,
    /// Time between sends, microseconds (the tactile loop runs at 1 kHz).
    pub period_us: u64,
    /// How long to wait for a reply before counting it missing, milliseconds.
    pub reply_timeout_ms: u64,
}

impl Plan {
    /// How long a driver waits for a reply.
    pub fn reply_timeout(&self) -> Duration {
        Duration::from_millis(self.reply_timeout_ms)
    }

    /// Runs every scenario's warm-up and measured messages over `link`, one per period, and
    /// records each measured reply (its CPU span and, for the round trip, its latency). Every
    /// driver paces this way, as the simulator does: it sleeps between messages and waits (or
    /// polls) only for a reply, so no transport spins while idle.
    pub fn drive(
        &self,
        ctx: &ProcessContext,
        transport: Transport,
        link: &mut impl Link,
    ) -> anyhow::Result<()> {
        let period = Duration::from_micros(self.period_us.max(1));
        let mut cpu = CpuTracker::default();
        for scenario in Scenario::ALL {
            let (mut missed, mut next) = (0u64, Instant::now());
            for seq in 0..self.warmup + self.count {
                if termination_requested() {
                    anyhow::bail!("stopped by a signal during {}", scenario.label());
                }
                std::thread::sleep(next.saturating_duration_since(Instant::now()));
                next += period;
                let measured = seq >= self.warmup;
                link.send(scenario, seq, measured)?;
                let Some((reply, received_ns)) = link.reply(scenario, seq, self.reply_timeout())?
                else {
                    missed += 1;
                    continue;
                };
                if measured {
                    cpu.note(scenario);
                    if scenario == Scenario::TactileRtt {
                        record_round_trip(&mut ctx.metrics(), transport, &reply, received_ns);
                    }
                }
            }
            if missed > 0 {
                warn!(
                    transport = transport.label(),
                    scenario = scenario.label(),
                    missed,
                    "replies missed their deadline"
                );
            }
            info!(
                transport = transport.label(),
                scenario = scenario.label(),
                "done"
            );
        }
        cpu.store(&mut ctx.metrics(), transport);
        Ok(())
    }
}

/// A driver's end of one transport: what [`Plan::drive`] needs from it.
pub trait Link {
    /// Sends message `seq` of `scenario` (filled by [`fill_cloud`] or [`fill_frame`]).
    fn send(&mut self, scenario: Scenario, seq: u64, measured: bool) -> anyhow::Result<()>;

    /// Waits up to `timeout` for the reply to message `seq` (dropping stale ones): its header
    /// and when it was received (CLOCK_MONOTONIC ns), or none if it did not come in time.
    fn reply(
        &mut self,
        scenario: Scenario,
        seq: u64,
        timeout: Duration,
    ) -> anyhow::Result<Option<(Header, u64)>>;
}

#[cfg(test)]
mod tests {
    use super::*;
    use bytemuck::Zeroable;
    use shared_types::Payload;

    #[test]
    fn bench_payloads_are_valid_and_the_cloud_is_64_kib() {
        let mut cloud = PointCloud::zeroed();
        fill_cloud(&mut cloud, 3, true);
        cloud.validate().unwrap();
        assert!(cloud.used_len() <= HOP_BYTES && cloud.used_len() > HOP_BYTES - 12);
        let mut frame = TactileFrame::zeroed();
        fill_frame(&mut frame, 5, true);
        frame.validate().unwrap();
        let mut set = ContactSet::zeroed();
        contacts_from(&frame, &mut set);
        set.validate().unwrap();
        assert!(set.fingers.iter().all(|f| f.valid == 1));
        assert_eq!(Scenario::from_trial(2), Some(Scenario::TactileRtt));
    }
}
