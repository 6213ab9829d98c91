//! The benchmark over Glance's iceoryx2 path: the same code serves the event-driven and the
//! polling transport; only the poll before blocking differs.

use std::time::Duration;

use glance_runtime::{EventLoop, Flow, Handlers, ProcessContext, Publisher, Subscriber};
use shared_types::{ContactSet, Header, PointCloud, QoS, StageEvent, TactileFrame, Topic};

use crate::scenario::{
    CpuTracker, Link, MEASURED, Plan, Scenario, Transport, contacts_from, fill_cloud, fill_frame,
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
    max_buffer: 4,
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

/// The driver's end of Glance's path: it waits for each reply the way the simulator waits for
/// a frame's contacts ([`Subscriber::wait_for`]: poll, then block).
struct GlanceLink {
    clouds: Publisher<PointCloud>,
    frames: Publisher<TactileFrame>,
    acks: Subscriber<ContactSet>,
    contacts: Subscriber<ContactSet>,
    poll: Duration,
}

impl Link for GlanceLink {
    fn send(&mut self, scenario: Scenario, seq: u64, measured: bool) -> anyhow::Result<()> {
        match scenario {
            Scenario::CloudHop => self.clouds.publish(|c| fill_cloud(c, seq, measured))?,
            Scenario::TactileRtt => self.frames.publish(|f| fill_frame(f, seq, measured))?,
        }
        Ok(())
    }

    fn reply(
        &mut self,
        scenario: Scenario,
        seq: u64,
        timeout: Duration,
    ) -> anyhow::Result<Option<(Header, u64)>> {
        let replies = match scenario {
            Scenario::CloudHop => &self.acks,
            Scenario::TactileRtt => &self.contacts,
        };
        let mut reply = None;
        replies.wait_for(timeout, self.poll, |m| {
            let taken = m.payload.header.seq == seq;
            if taken {
                reply = Some((m.payload.header, m.received_ns));
            }
            taken
        })?;
        Ok(reply)
    }
}

/// Driver: the plan over Glance's path ([`Plan::drive`]).
pub fn drive(
    ctx: &ProcessContext,
    transport: Transport,
    poll: Duration,
    plan: &Plan,
) -> anyhow::Result<()> {
    let ch = Channels::of(transport)?;
    let mut link = GlanceLink {
        clouds: ctx.publisher(&ch.cloud)?,
        frames: ctx.publisher(&ch.frame)?,
        acks: ctx.subscriber(&ch.ack)?,
        contacts: ctx.subscriber(&ch.contacts)?,
        poll,
    };
    plan.drive(ctx, transport, &mut link)
}
