//! The benchmark over iceoryx2: the same code serves the event-driven and the spinning
//! transport; only the spin before blocking differs.

use std::time::Duration;

use glance_runtime::{EventLoop, FirstError, Flow, ProcessContext, Source, Wake};
use shared_types::{ContactSet, PointCloud, QoS, StageEvent, TactileFrame, Topic};
use tracing::{info, warn};

use crate::scenario::{
    CpuTracker, MEASURED, Plan, Scenario, Transport, contacts_from, fill_cloud, fill_frame,
    record_round_trip,
};

/// The four services of one iceoryx2 transport under test.
pub struct Channels {
    pub cloud: Topic<PointCloud>,
    pub ack: Topic<ContactSet>,
    pub frame: Topic<TactileFrame>,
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

const SPIN: Channels = Channels {
    cloud: Topic::new("bench/spin/cloud", QOS),
    ack: Topic::new("bench/spin/cloud-ack", QOS),
    frame: Topic::new("bench/spin/frame", QOS),
    contacts: Topic::new("bench/spin/contacts", QOS),
};

impl Channels {
    /// The services of an iceoryx2 transport; the socket has none.
    pub fn of(transport: Transport) -> anyhow::Result<&'static Channels> {
        match transport {
            Transport::Iceoryx2Event => Ok(&EVENT),
            Transport::Iceoryx2Spin => Ok(&SPIN),
            Transport::Uds => anyhow::bail!("{} is not an iceoryx2 transport", transport.label()),
        }
    }
}

/// Echo peer: acks every cloud (recording its one-way latency) and answers every frame with
/// its contact set, until SIGTERM.
pub fn echo(ctx: &ProcessContext, transport: Transport, spin: Duration) -> anyhow::Result<()> {
    let ch = Channels::of(transport)?;
    let clouds = ctx.subscriber(&ch.cloud)?;
    let frames = ctx.subscriber(&ch.frame)?;
    let acks = ctx.publisher(&ch.ack)?;
    let contacts = ctx.publisher(&ch.contacts)?;
    ctx.notify_ready()?;
    let hop_stage = Scenario::CloudHop.stage(transport);
    let mut cpu = CpuTracker::default();
    let error = FirstError::default();
    let sources = [Source::new(&clouds), Source::new(&frames)];
    EventLoop::new()
        .spin(spin)
        .tick(Duration::from_millis(250))
        .run(&sources, |wake| {
            let result = match wake {
                Wake::Data(0) => clouds
                    .drain(|m| {
                        let header = m.payload.header;
                        if header.attempt == MEASURED
                            && let Some(sent) = header.last(StageEvent::Publish)
                        {
                            ctx.metrics()
                                .record(&hop_stage, m.received_ns.saturating_sub(sent.t_ns));
                            cpu.note(Scenario::CloudHop);
                        }
                        error.keep(acks.publish(|ack| ack.header = header));
                    })
                    .map(drop),
                Wake::Data(_) => frames
                    .drain(|m| {
                        if m.payload.header.attempt == MEASURED {
                            cpu.note(Scenario::TactileRtt);
                        }
                        error.keep(contacts.publish(|out| contacts_from(m.payload, out)));
                    })
                    .map(drop),
                Wake::Missed(_) => Ok(()),
                Wake::Tick => {
                    cpu.store(&mut ctx.metrics(), transport);
                    ctx.dump_metrics()
                }
            };
            error.keep(result);
            error.flow()
        })?;
    cpu.store(&mut ctx.metrics(), transport);
    Ok(error.into_result()?)
}

/// Driver: per scenario, sends warm-up then measured messages at the plan's period and waits
/// for each reply (with a deadline that counts misses).
pub fn drive(
    ctx: &ProcessContext,
    transport: Transport,
    spin: Duration,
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
        let (mut sent, mut missed) = (0u64, 0u64);
        let mut awaiting: Option<u64> = None;
        let error = FirstError::default();
        let sources = [Source::with_deadline(
            replies,
            Duration::from_millis(plan.reply_timeout_ms),
        )];
        EventLoop::new()
            .spin(spin)
            .tick(Duration::from_micros(plan.period_us.max(1)))
            .run(&sources, |wake| {
                match wake {
                    Wake::Tick if awaiting.is_none() => {
                        if sent == total {
                            return Flow::Stop;
                        }
                        let measured = sent >= plan.warmup;
                        awaiting = Some(sent);
                        let seq = sent;
                        sent += 1;
                        error.keep(match scenario {
                            Scenario::CloudHop => {
                                cloud_pub.publish(|c| fill_cloud(c, seq, scenario as u32, measured))
                            }
                            Scenario::TactileRtt => {
                                frame_pub.publish(|f| fill_frame(f, seq, measured))
                            }
                        });
                    }
                    Wake::Tick => {}
                    Wake::Data(_) => error.keep(
                        replies
                            .drain(|m| {
                                let header = m.payload.header;
                                if Some(header.seq) != awaiting {
                                    return;
                                }
                                awaiting = None;
                                if header.attempt != MEASURED {
                                    return;
                                }
                                cpu.note(scenario);
                                if scenario == Scenario::TactileRtt {
                                    record_round_trip(
                                        &mut ctx.metrics(),
                                        transport,
                                        &header,
                                        m.received_ns,
                                    );
                                }
                            })
                            .map(drop),
                    ),
                    Wake::Missed(_) => {
                        if awaiting.take().is_some() {
                            missed += 1;
                        }
                    }
                }
                error.flow()
            })?;
        error.into_result()?;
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
