//! The baseline Glance's path is held against: the same exchanges over iceoryx2's own API, a
//! pub-sub service and an event service per topic as Glance pairs them, without Glance's
//! runtime (no zeroed loan, no validation, no hop histograms, no handler dispatch). It waits
//! the way the transport under test does: blocking on the event, or polling first.

use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use glance_runtime::clock::monotonic_ns;
use glance_runtime::{ProcessContext, poll_until, termination_requested};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::prelude::*;
use iceoryx2::sample::Sample;
use iceoryx2::waitset::WaitSet;
use shared_types::{ContactSet, Header, Payload, PointCloud, Stage, StageEvent, TactileFrame};

use crate::scenario::{
    CpuTracker, Link, MEASURED, Plan, Scenario, Transport, contacts_from, fill_cloud, fill_frame,
};

/// How often a blocked echo looks for SIGTERM.
const STOP_CHECK: Duration = Duration::from_millis(100);

fn node(ctx: &ProcessContext) -> Result<Node<ipc::Service>> {
    NodeBuilder::new()
        .config(&ctx.instance().iceoryx_config())
        .create::<ipc::Service>()
        .context("creating the raw iceoryx2 node")
}

fn name(transport: Transport, topic: &str) -> Result<ServiceName> {
    ServiceName::new(&format!("bench/{}/{topic}", transport.label())).context("a raw service name")
}

/// The sending end of a raw topic.
struct Out<T: Payload> {
    publisher: Publisher<ipc::Service, T, ()>,
    notifier: Notifier<ipc::Service>,
}

/// The receiving end of a raw topic.
struct In<T: Payload> {
    subscriber: Subscriber<ipc::Service, T, ()>,
    listener: Listener<ipc::Service>,
}

type Services<T> = (
    iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, T, ()>,
    iceoryx2::service::port_factory::event::PortFactory<ipc::Service>,
);

/// The pub-sub and the event service of `topic`.
fn services<T: Payload>(
    node: &Node<ipc::Service>,
    transport: Transport,
    topic: &str,
) -> Result<Services<T>> {
    let pubsub = node
        .service_builder(&name(transport, topic)?)
        .publish_subscribe::<T>()
        .open_or_create()
        .with_context(|| format!("raw service {topic}"))?;
    let event = node
        .service_builder(&name(transport, topic)?)
        .event()
        .open_or_create()
        .with_context(|| format!("raw event {topic}"))?;
    Ok((pubsub, event))
}

fn open_out<T: Payload>(
    node: &Node<ipc::Service>,
    transport: Transport,
    topic: &str,
) -> Result<Out<T>> {
    let (pubsub, event) = services::<T>(node, transport, topic)?;
    Ok(Out {
        publisher: pubsub.publisher_builder().create()?,
        notifier: event.notifier_builder().create()?,
    })
}

fn open_in<T: Payload>(
    node: &Node<ipc::Service>,
    transport: Transport,
    topic: &str,
) -> Result<In<T>> {
    let (pubsub, event) = services::<T>(node, transport, topic)?;
    Ok(In {
        subscriber: pubsub.subscriber_builder().create()?,
        listener: event.listener_builder().create()?,
    })
}

impl<T: Payload> Out<T> {
    /// Writes the sample in place, stamps its send time (what the latency is measured from),
    /// sends and notifies.
    fn send(&self, fill: impl FnOnce(&mut T)) -> Result<()> {
        let sample = self.publisher.loan_uninit()?;
        // SAFETY: T is Pod, so any bytes (zeroes of a fresh segment, or what an earlier loan
        // left) are a valid T. Unlike Glance's path, the 64 KiB are not zeroed first.
        let mut sample = unsafe { sample.assume_init() };
        let payload = sample.payload_mut();
        *payload.header_mut() = Header::default();
        fill(payload);
        payload
            .header_mut()
            .push_stamp(Stage::Probe, StageEvent::Publish, monotonic_ns());
        sample.send()?;
        self.notifier.notify()?;
        Ok(())
    }
}

impl<T: Payload> In<T> {
    fn has(&self) -> bool {
        self.subscriber.has_samples().unwrap_or(false)
    }

    fn take(&self) -> Result<Option<Sample<ipc::Service, T, ()>>> {
        Ok(self.subscriber.receive()?)
    }
}

/// What a wait blocks on once its poll is spent.
enum Block<'a> {
    /// One listener.
    One(&'a Listener<ipc::Service>),
    /// A WaitSet the caller attached its listeners to once.
    Set(&'a WaitSet<ipc::Service>),
}

/// Polls for up to `poll`, then blocks until one of `listeners` fires or `timeout` passes. As
/// on Glance's path, a sample found by the poll leaves its notification for [`spend`] to take
/// once the sample is handled; a block spends the notifications it woke for.
fn wait(
    poll: Duration,
    timeout: Duration,
    ready: impl Fn() -> bool,
    block: Block<'_>,
    listeners: &[&Listener<ipc::Service>],
) -> Result<()> {
    if !poll.is_zero() && poll_until(poll.min(timeout), &ready) {
        return Ok(());
    }
    match block {
        Block::One(l) => {
            l.timed_wait(|_| {}, timeout)?;
        }
        Block::Set(set) => {
            set.wait_and_process_once_with_timeout(|_| CallbackProgression::Stop, timeout)?;
            spend(listeners)?;
        }
    }
    Ok(())
}

/// Takes the pending notifications of `listeners`, so the next block blocks.
fn spend(listeners: &[&Listener<ipc::Service>]) -> Result<()> {
    for l in listeners {
        l.try_wait(|_| {})?;
    }
    Ok(())
}

/// Echo peer over raw iceoryx2: acks every cloud (recording its one-way latency) and answers
/// every frame with its contact set, until SIGTERM.
pub fn echo(ctx: &ProcessContext, transport: Transport, poll: Duration) -> Result<()> {
    let node = node(ctx)?;
    let clouds = open_in::<PointCloud>(&node, transport, "cloud")?;
    let frames = open_in::<TactileFrame>(&node, transport, "frame")?;
    let acks = open_out::<ContactSet>(&node, transport, "cloud-ack")?;
    let contacts = open_out::<ContactSet>(&node, transport, "contacts")?;
    ctx.notify_ready()?;
    let waitset = WaitSetBuilder::new().create::<ipc::Service>()?;
    let _guards = [&clouds.listener, &frames.listener]
        .map(|l| waitset.attach_notification(l))
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?;
    let hop_stage = Scenario::CloudHop.stage(transport);
    let mut cpu = CpuTracker::default();
    let mut last_dump = Instant::now();
    // As Glance's loop: it polls for the next message of a stream, and an idle echo blocks.
    let mut streaming = true;
    while !termination_requested() {
        let mut handled = false;
        while let Some(cloud) = clouds.take()? {
            let header = cloud.payload().header;
            if header.attempt == MEASURED
                && let Some(sent) = header.last(StageEvent::Publish)
            {
                ctx.metrics()
                    .record(&hop_stage, monotonic_ns().saturating_sub(sent.t_ns));
                cpu.note(Scenario::CloudHop);
            }
            acks.send(|ack| ack.header = header)?;
            handled = true;
        }
        while let Some(frame) = frames.take()? {
            if frame.payload().header.attempt == MEASURED {
                cpu.note(Scenario::TactileRtt);
            }
            contacts.send(|out| contacts_from(frame.payload(), out))?;
            handled = true;
        }
        if last_dump.elapsed() > Duration::from_millis(250) {
            cpu.store(&mut ctx.metrics(), transport);
            ctx.dump_metrics()?;
            last_dump = Instant::now();
        }
        if handled {
            spend(&[&clouds.listener, &frames.listener])?;
            streaming = true;
        } else {
            wait(
                if streaming { poll } else { Duration::ZERO },
                STOP_CHECK,
                || clouds.has() || frames.has(),
                Block::Set(&waitset),
                &[&clouds.listener, &frames.listener],
            )?;
            streaming = false;
        }
    }
    cpu.store(&mut ctx.metrics(), transport);
    Ok(())
}

/// The driver's end of raw iceoryx2.
struct RawLink {
    clouds: Out<PointCloud>,
    frames: Out<TactileFrame>,
    acks: In<ContactSet>,
    contacts: In<ContactSet>,
    poll: Duration,
}

impl Link for RawLink {
    fn send(&mut self, scenario: Scenario, seq: u64, measured: bool) -> Result<()> {
        match scenario {
            Scenario::CloudHop => self.clouds.send(|c| fill_cloud(c, seq, measured)),
            Scenario::TactileRtt => self.frames.send(|f| fill_frame(f, seq, measured)),
        }
    }

    fn reply(
        &mut self,
        scenario: Scenario,
        seq: u64,
        timeout: Duration,
    ) -> Result<Option<(Header, u64)>> {
        let replies = match scenario {
            Scenario::CloudHop => &self.acks,
            Scenario::TactileRtt => &self.contacts,
        };
        let due = Instant::now() + timeout;
        spend(&[&replies.listener])?;
        loop {
            if let Some(reply) = replies.take()? {
                let header = reply.payload().header;
                if header.seq == seq {
                    return Ok(Some((header, monotonic_ns())));
                }
                continue;
            }
            let left = due.saturating_duration_since(Instant::now());
            if left.is_zero() || termination_requested() {
                return Ok(None);
            }
            let block = Block::One(&replies.listener);
            wait(
                self.poll,
                left,
                || replies.has(),
                block,
                &[&replies.listener],
            )?;
        }
    }
}

/// Driver: the plan over raw iceoryx2 ([`Plan::drive`]).
pub fn drive(
    ctx: &ProcessContext,
    transport: Transport,
    poll: Duration,
    plan: &Plan,
) -> Result<()> {
    let node = node(ctx)?;
    let mut link = RawLink {
        clouds: open_out(&node, transport, "cloud")?,
        frames: open_out(&node, transport, "frame")?,
        acks: open_in(&node, transport, "cloud-ack")?,
        contacts: open_in(&node, transport, "contacts")?,
        poll,
    };
    plan.drive(ctx, transport, &mut link)
}
