//! The benchmark over Glance's iceoryx2 path: the same code serves the event-driven and the
//! polling transport; only the poll before blocking differs.

use std::time::Duration;

use glance_runtime::{EventLoop, Flow, Handlers, ProcessContext};
use shared_types::{ContactSet, PointCloud, QoS, StageEvent, TactileFrame, Topic};
use tracing::{info, warn};

use crate::scenario::{
    CpuTracker, MEASURED, Plan, Scenario, Transport, contacts_from, fill_cloud, fill_frame,
    record_round_trip,
};

/// The four services of one iceoryx2 transport under test.
pub struct Channels {
    /// The 64 KiB cloud, driver to echo.
    pub cloud: Topic<PointCloud>,
    /// The echo's ack of each cloud.
    pub ack: Topic<ContactSet>,
    /// The tactile frame, driver to echo.
    pub frame: Topic<TactileFrame>,
    /// The echo's contact set for each frame.
    pub contacts: Topic<ContactSet>,
}

const QOS: QoS = QoS {
    max_publishers: 1,
    max_subscribers: 1,
    buffer: 4,
    history: 0,
};

const EVENT: Channels = Channels {
    cloud: Topic::new("bench/event/cloud", QOS),
    ack: Topic::new("bench/event/cloud-ack", QOS),
    frame: Topic::new("bench/event/frame", QOS),
    contacts: Topic::new("bench/event/contacts", QOS),
};

const POLL: Channels = Channels {
    cloud: Topic::new("bench/poll/cloud", QOS),
    ack: Topic::new("bench/poll/cloud-ack", QOS),
    frame: Topic::new("bench/poll/frame", QOS),
    contacts: Topic::new("bench/poll/contacts", QOS),
};

impl Channels {
    /// The services of an iceoryx2 transport; the socket has none.
    pub fn of(transport: Transport) -> anyhow::Result<&'static Channels> {
        match transport {
            Transport::Iceoryx2Event => Ok(&EVENT),
            Transport::Iceoryx2Poll => Ok(&POLL),
            t => anyhow::bail!("{} is not Glance's iceoryx2 path", t.label()),
        }
    }
}

/// Echo peer: acks every cloud (recording its one-way latency) and answers every frame with
/// its contact set, until SIGTERM.
pub fn echo(ctx: &ProcessContext, transport: Transport, poll: Duration) -> anyhow::Result<()> {
    let ch = Channels::of(transport)?;
    let clouds = ctx.subscriber(&ch.cloud)?;
    let frames = ctx.subscriber(&ch.frame)?;
    let acks = ctx.publisher(&ch.ack)?;
    let contacts = ctx.publisher(&ch.contacts)?;
    ctx.notify_ready()?;
    let hop_stage = Scenario::CloudHop.stage(transport);
    let mut cpu = CpuTracker::default();
    let handlers = Handlers::new()
        .on(&clouds, |cpu: &mut CpuTracker, m| {
            let header = m.payload.header;
            if header.attempt == MEASURED
                && let Some(sent) = header.last(StageEvent::Publish)
            {
                ctx.metrics()
                    .record(&hop_stage, m.received_ns.saturating_sub(sent.t_ns));
                cpu.note(Scenario::CloudHop);
            }
            acks.publish(|ack| ack.header = header)?;
            Ok(Flow::Continue)
        })
        .on(&frames, |cpu, m| {
            if m.payload.header.attempt == MEASURED {
                cpu.note(Scenario::TactileRtt);
            }
            contacts.publish(|out| contacts_from(m.payload, out))?;
            Ok(Flow::Continue)
        })
        .on_tick(|cpu| {
            cpu.store(&mut ctx.metrics(), transport);
            ctx.dump_metrics().map(|_| Flow::Continue)
        });
    EventLoop::new()
        .spin(poll)
        .tick(Duration::from_millis(250))
        .serve(&mut cpu, handlers)?;
    cpu.store(&mut ctx.metrics(), transport);
    Ok(())
}

/// Where a scenario's messages are: sent, missed, and the one awaiting its reply.
#[derive(Debug, Default)]
struct Round {
    sent: u64,
    missed: u64,
    awaiting: Option<u64>,
}

/// Driver: per scenario, sends warm-up then measured messages at the plan's period and waits
/// for each reply (with a deadline that counts misses).
pub fn drive(
    ctx: &ProcessContext,
    transport: Transport,
    poll: Duration,
    plan: &Plan,
) -> anyhow::Result<()> {
    let ch = Channels::of(transport)?;
    let cloud_pub = ctx.publisher(&ch.cloud)?;
    let frame_pub = ctx.publisher(&ch.frame)?;
    let acks = ctx.subscriber(&ch.ack)?;
    let contacts = ctx.subscriber(&ch.contacts)?;
    let mut cpu = CpuTracker::default();
    for scenario in Scenario::ALL {
        let replies = match scenario {
            Scenario::CloudHop => &acks,
            Scenario::TactileRtt => &contacts,
        };
        let total = plan.warmup + plan.count;
        let mut round = Round::default();
        let handlers = Handlers::new()
            .on_within(
                replies,
                Duration::from_millis(plan.reply_timeout_ms),
                |round: &mut Round, m| {
                    let header = m.payload.header;
                    if Some(header.seq) != round.awaiting {
                        return Ok(Flow::Continue);
                    }
                    round.awaiting = None;
                    if header.attempt != MEASURED {
                        return Ok(Flow::Continue);
                    }
                    cpu.note(scenario);
                    if scenario == Scenario::TactileRtt {
                        record_round_trip(&mut ctx.metrics(), transport, &header, m.received_ns);
                    }
                    Ok(Flow::Continue)
                },
                |round| {
                    if round.awaiting.take().is_some() {
                        round.missed += 1;
                    }
                    Ok(Flow::Continue)
                },
            )
            .on_tick(|round| {
                if round.awaiting.is_some() {
                    return Ok(Flow::Continue);
                }
                if round.sent == total {
                    return Ok(Flow::Stop);
                }
                let measured = round.sent >= plan.warmup;
                let seq = round.sent;
                round.awaiting = Some(seq);
                round.sent += 1;
                match scenario {
                    Scenario::CloudHop => {
                        cloud_pub.publish(|c| fill_cloud(c, seq, scenario as u32, measured))?
                    }
                    Scenario::TactileRtt => frame_pub.publish(|f| fill_frame(f, seq, measured))?,
                }
                Ok(Flow::Continue)
            });
        EventLoop::new()
            .spin(poll)
            .tick(Duration::from_micros(plan.period_us.max(1)))
            .serve(&mut round, handlers)?;
        let Round { sent, missed, .. } = round;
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
            sent,
            "done"
        );
    }
    cpu.store(&mut ctx.metrics(), transport);
    Ok(())
}
