//! Channels within one process: publish, has_samples, drain, the event loop's wake-ups.

use std::time::Duration;

use glance_runtime::{EventLoop, Flow, Handlers, Instance, ProcessContext, Source, Wake};
use shared_types::{Stage, topics};

/// A context under an instance of its own that, dropped, leaves nothing in shared memory.
struct Scoped(Option<ProcessContext>);

impl std::ops::Deref for Scoped {
    type Target = ProcessContext;
    fn deref(&self) -> &ProcessContext {
        self.0.as_ref().expect("alive until dropped")
    }
}

impl Drop for Scoped {
    fn drop(&mut self) {
        let ctx = self.0.take().expect("dropped once");
        let instance = ctx.instance().clone();
        drop(ctx);
        let clean = glance_runtime::remove_instance_files(&instance);
        if std::thread::panicking() {
            return;
        }
        assert_eq!(clean.ok(), Some(true));
        let left = glance_runtime::files_of(&instance);
        assert!(left.is_empty(), "left behind: {left:?}");
    }
}

fn context(tag: &str) -> Scoped {
    let instance = Instance::new(&format!("rt{}-{tag}", std::process::id())).unwrap();
    Scoped(Some(
        ProcessContext::new("test", Stage::Probe, instance).unwrap(),
    ))
}

#[test]
fn has_samples_sees_a_published_sample() {
    let ctx = context("has");
    let sub = ctx.subscriber(&topics::TACTILE_CONTACTS).unwrap();
    let publisher = ctx.publisher(&topics::TACTILE_CONTACTS).unwrap();
    assert!(!sub.has_samples());
    publisher.publish(|c| c.header.seq = 5).unwrap();
    assert!(
        sub.has_samples(),
        "a sent sample is not seen by has_samples"
    );
    let mut seen = Vec::new();
    sub.drain(|m| seen.push(m.payload.header.seq)).unwrap();
    assert_eq!(seen, [5]);
    assert!(!sub.has_samples());
    let metrics = ctx.metrics();
    for name in ["hop/tactile/contacts", "validate/tactile/contacts"] {
        let recorded = metrics.histogram(name).map(|h| h.len());
        assert_eq!(recorded, Some(1), "{name} holds the one sample");
    }
}

#[test]
fn event_loop_reports_data_then_a_missed_deadline() {
    let ctx = context("loop");
    let sub = ctx.subscriber(&topics::TACTILE_CONTACTS).unwrap();
    let publisher = ctx.publisher(&topics::TACTILE_CONTACTS).unwrap();
    publisher.publish(|c| c.header.seq = 1).unwrap();
    let mut wakes = Vec::new();
    let mut got = Vec::new();
    let sources = [Source::with_deadline(&sub, Duration::from_millis(30))];
    let exit = EventLoop::new()
        .run(&sources, |wake| {
            wakes.push(wake);
            if wake == Wake::Data(0) {
                sub.drain(|m| got.push(m.payload.header.seq)).unwrap();
            }
            if matches!(wake, Wake::Missed(0)) {
                Flow::Stop
            } else {
                Flow::Continue
            }
        })
        .unwrap();
    assert_eq!(exit, glance_runtime::LoopExit::Stopped);
    assert_eq!(got, [1]);
    assert_eq!(wakes.first(), Some(&Wake::Data(0)));
    assert_eq!(wakes.last(), Some(&Wake::Missed(0)));
}

#[test]
fn spinning_loop_takes_data_and_ticks() {
    let ctx = context("spin");
    let sub = ctx.subscriber(&topics::TACTILE_CONTACTS).unwrap();
    let publisher = ctx.publisher(&topics::TACTILE_CONTACTS).unwrap();
    let mut got = Vec::new();
    let mut ticks = 0;
    let sources = [Source::new(&sub)];
    EventLoop::new()
        .spin(Duration::from_micros(200))
        .tick(Duration::from_millis(5))
        .run(&sources, |wake| {
            match wake {
                Wake::Tick => {
                    ticks += 1;
                    publisher.publish(|c| c.header.seq = ticks).unwrap();
                }
                Wake::Data(0) => {
                    sub.drain(|m| got.push(m.payload.header.seq)).unwrap();
                }
                _ => {}
            }
            if got.len() >= 3 {
                Flow::Stop
            } else {
                Flow::Continue
            }
        })
        .unwrap();
    assert_eq!(
        got,
        [1, 2, 3],
        "every published sample arrives once, in order"
    );
}

/// Times this thread has blocked (voluntary context switches; a yield is not one).
fn blocked_so_far() -> i64 {
    let mut usage = unsafe { std::mem::zeroed::<libc::rusage>() };
    // SAFETY: `usage` is a valid rusage for the kernel to fill.
    assert_eq!(
        unsafe { libc::getrusage(libc::RUSAGE_THREAD, &mut usage) },
        0
    );
    usage.ru_nvcsw
}

#[test]
fn a_spinning_loop_takes_a_stream_without_blocking_and_still_ticks_and_keeps_deadlines() {
    const MESSAGES: u64 = 60;
    let ctx = context("stream");
    let sub = ctx.subscriber(&topics::TACTILE_CONTACTS).unwrap();
    let instance = ctx.instance().clone();
    let sender = std::thread::spawn(move || {
        let ctx = ProcessContext::new("sender", Stage::Probe, instance).unwrap();
        let publisher = ctx.publisher(&topics::TACTILE_CONTACTS).unwrap();
        for seq in 1..=MESSAGES {
            std::thread::sleep(Duration::from_millis(1));
            publisher.publish(|c| c.header.seq = seq).unwrap();
        }
    });
    let (mut got, mut ticks, mut missed_early) = (Vec::new(), 0, false);
    let mut blocked_at_first = None;
    let mut blocked_during = 0;
    let sources = [Source::with_deadline(&sub, Duration::from_millis(50))];
    EventLoop::new()
        .spin(Duration::from_secs(1))
        .tick(Duration::from_millis(5))
        .run(&sources, |wake| match wake {
            Wake::Data(0) => {
                sub.drain(|m| got.push(m.payload.header.seq)).unwrap();
                if !got.is_empty() {
                    let first = *blocked_at_first.get_or_insert_with(blocked_so_far);
                    blocked_during = blocked_so_far() - first;
                }
                Flow::Continue
            }
            Wake::Missed(0) if got.len() as u64 == MESSAGES => Flow::Stop,
            Wake::Missed(_) => {
                missed_early = true;
                Flow::Continue
            }
            _ => {
                ticks += 1;
                Flow::Continue
            }
        })
        .unwrap();
    sender.join().unwrap();
    assert_eq!(got, (1..=MESSAGES).collect::<Vec<_>>());
    assert!(
        blocked_during <= 2,
        "the loop blocked {blocked_during} times between {MESSAGES} messages 1 ms apart, \
         all within its 1 s spin"
    );
    assert!(ticks > 0, "no tick while the spin took the stream");
    assert!(
        !missed_early,
        "a deadline was missed while samples kept arriving"
    );
}

/// Opens `topic` as a peer built with another layout would: same name, other attribute.
fn foreign_service(instance: &Instance, topic: &str, version: &str) -> impl Sized {
    use iceoryx2::prelude::*;
    use iceoryx2::service::attribute::{AttributeKey, AttributeValue};
    let node = NodeBuilder::new()
        .config(&instance.iceoryx_config())
        .create::<ipc::Service>()
        .unwrap();
    let spec = AttributeSpecifier::new()
        .define(
            &AttributeKey::new(shared_types::LAYOUT_ATTRIBUTE.as_bytes()).unwrap(),
            &AttributeValue::new(version.as_bytes()).unwrap(),
        )
        .unwrap();
    let service = node
        .service_builder(&ServiceName::new(topic).unwrap())
        .publish_subscribe::<shared_types::ContactSet>()
        .max_publishers(2)
        .max_subscribers(6)
        .subscriber_max_buffer_size(16)
        .history_size(0)
        .enable_safe_overflow(true)
        .create_with_attributes(&spec)
        .unwrap();
    (node, service)
}

#[test]
fn a_peer_with_another_layout_version_is_refused_clearly() {
    let ctx = context("layout");
    let _foreign = foreign_service(ctx.instance(), topics::TACTILE_CONTACTS.name, "999");
    let err = ctx.subscriber(&topics::TACTILE_CONTACTS).unwrap_err();
    let text = err.to_string();
    assert!(
        matches!(err, glance_runtime::RuntimeError::LayoutMismatch { .. }),
        "{text}"
    );
    assert!(
        text.contains("tactile/contacts")
            && text.contains(&format!(
                "glance.layout_version={}",
                shared_types::LAYOUT_VERSION
            )),
        "{text}"
    );
}

#[test]
fn a_late_subscriber_gets_the_history_a_quiet_publisher_offers() {
    let ctx = context("history");
    let publisher = ctx.publisher(&topics::CAMERA_CLOUD).unwrap();
    publisher
        .publish(|c| {
            c.header.trial = 7;
            c.camera_pose = shared_types::Pose::IDENTITY;
        })
        .unwrap();
    // Joins after the only send, like a restarted process.
    let late = ctx.subscriber(&topics::CAMERA_CLOUD).unwrap();
    let mut seen = Vec::new();
    late.drain(|m| seen.push(m.payload.header.trial)).unwrap();
    publisher.offer_history().unwrap();
    let got = late
        .wait_for(Duration::from_secs(2), Duration::ZERO, |m| {
            seen.push(m.payload.header.trial);
            true
        })
        .unwrap();
    assert!(got, "no history after offer_history; seen before: {seen:?}");
    assert_eq!(seen, [7]);
}

#[test]
fn a_polled_wait_drops_stale_replies_takes_the_awaited_one_and_times_out() {
    let ctx = context("polled");
    let replies = ctx.subscriber(&topics::TACTILE_CONTACTS).unwrap();
    let instance = ctx.instance().clone();
    let peer = std::thread::spawn(move || {
        let peer = ProcessContext::new("peer", Stage::Probe, instance).unwrap();
        let publisher = peer.publisher(&topics::TACTILE_CONTACTS).unwrap();
        for seq in [1, 2] {
            std::thread::sleep(Duration::from_millis(10));
            publisher.publish(|c| c.header.seq = seq).unwrap();
        }
    });
    let mut taken = Vec::new();
    let got = replies
        .wait_for(Duration::from_secs(5), Duration::from_secs(2), |m| {
            taken.push(m.payload.header.seq);
            m.payload.header.seq == 2
        })
        .unwrap();
    peer.join().unwrap();
    assert!(got && taken == [1, 2], "taken {taken:?}");
    // Nothing comes: the wait polls, then blocks, and gives up at its timeout.
    let start = std::time::Instant::now();
    let got = replies
        .wait_for(Duration::from_millis(30), Duration::from_millis(5), |_| {
            true
        })
        .unwrap();
    assert!(!got && start.elapsed() >= Duration::from_millis(30));
}

#[test]
fn handlers_get_the_data_of_their_own_subscriber_and_a_handler_error_ends_the_loop() {
    let ctx = context("handlers");
    let contacts = ctx.subscriber(&topics::TACTILE_CONTACTS).unwrap();
    let clouds = ctx.subscriber(&topics::CAMERA_CLOUD).unwrap();
    let contact_pub = ctx.publisher(&topics::TACTILE_CONTACTS).unwrap();
    let cloud_pub = ctx.publisher(&topics::CAMERA_CLOUD).unwrap();
    cloud_pub
        .publish(|f| {
            f.header.seq = 7;
            f.camera_pose = shared_types::Pose::IDENTITY;
        })
        .unwrap();
    contact_pub.publish(|c| c.header.seq = 3).unwrap();
    #[derive(Default)]
    struct Seen {
        contacts: Vec<u64>,
        clouds: Vec<u64>,
        ticks: u32,
    }
    let mut seen = Seen::default();
    // Two topics, each published once: each handler sees its own subscriber's sample.
    let handlers = Handlers::new()
        .on(&contacts, |s: &mut Seen, m| {
            s.contacts.push(m.payload.header.seq);
            Ok(Flow::Continue)
        })
        .on(&clouds, |s, m| {
            s.clouds.push(m.payload.header.seq);
            Ok(Flow::Continue)
        })
        .on_tick(|s| {
            s.ticks += 1;
            // Give up after about a second, so a lost sample fails the test, not hangs it.
            let waiting = s.contacts.is_empty() || s.clouds.is_empty();
            Ok(if waiting && s.ticks < 200 {
                Flow::Continue
            } else {
                Flow::Stop
            })
        });
    EventLoop::new()
        .tick(Duration::from_millis(5))
        .serve(&mut seen, handlers)
        .unwrap();
    assert_eq!((seen.contacts, seen.clouds), (vec![3], vec![7]));

    contact_pub.publish(|c| c.header.seq = 4).unwrap();
    let failing = Handlers::new().on(&contacts, |_: &mut (), _| {
        Err(glance_runtime::RuntimeError::ipc(
            "publish on",
            "a test topic",
            "a handler failed",
        ))
    });
    let e = EventLoop::new().serve(&mut (), failing).unwrap_err();
    assert!(e.to_string().contains("a handler failed"), "{e}");
}

#[test]
fn a_role_cannot_open_a_port_the_topic_graph_does_not_give_it() {
    let instance = Instance::new(&format!("rt{}-routes", std::process::id())).unwrap();
    let ctx = Scoped(Some(
        ProcessContext::new("test", Stage::Tactile, instance).unwrap(),
    ));
    let Err(e) = ctx.subscriber(&topics::GPIS_MODEL) else {
        panic!("a tactile process subscribed gpis/model");
    };
    assert!(
        e.to_string().contains("tactile") && e.to_string().contains("gpis/model"),
        "{e}"
    );
    assert!(ctx.publisher(&topics::TACTILE_CONTACTS).is_ok());
}
