//! Typed publish/subscribe channels. Each pub-sub service is paired with an event service of
//! the same name: the publisher notifies after every send, so a subscriber can block in a
//! WaitSet instead of polling. Receivers validate every payload before handing it on.

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use iceoryx2::node::Node;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::*;
use iceoryx2::service::attribute::{AttributeKey, AttributeValue};
use iceoryx2::service::builder::event::EventOpenOrCreateError;
use iceoryx2::service::builder::publish_subscribe::{
    PublishSubscribeOpenError, PublishSubscribeOpenOrCreateError,
};
use shared_types::{LAYOUT_ATTRIBUTE, LAYOUT_VERSION, Payload, Stage, StageEvent, Topic};
use tracing::warn;

use crate::clock::monotonic_ns;
use crate::error::RuntimeError;
use crate::metrics::Metrics;
use crate::poll::poll_until;

type IpcPublisher<T> = iceoryx2::port::publisher::Publisher<ipc::Service, T, ()>;
type IpcSubscriber<T> = iceoryx2::port::subscriber::Subscriber<ipc::Service, T, ()>;

/// Rejections logged in full before the log is thinned to one line per thousand.
const REJECTIONS_LOGGED: u64 = 10;

fn service_name(topic: &str) -> Result<ServiceName, RuntimeError> {
    ServiceName::new(topic).map_err(|e| RuntimeError::InvalidName {
        what: "service",
        name: topic.to_owned(),
        why: format!("{e:?}"),
    })
}

fn layout_verifier() -> AttributeVerifier {
    let key = AttributeKey::new(LAYOUT_ATTRIBUTE.as_bytes()).expect("constant key is valid");
    let value = AttributeValue::new(LAYOUT_VERSION.to_string().as_bytes())
        .expect("a number is a valid value");
    AttributeVerifier::new()
        .require(&key, &value)
        .expect("one attribute fits")
}

fn open_error<T: Payload>(topic: &str, err: PublishSubscribeOpenOrCreateError) -> RuntimeError {
    use PublishSubscribeOpenError as E;
    match err {
        PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(E::IncompatibleAttributes) => {
            RuntimeError::LayoutMismatch {
                service: topic.to_owned(),
                attribute: LAYOUT_ATTRIBUTE,
                version: LAYOUT_VERSION,
            }
        }
        PublishSubscribeOpenOrCreateError::PublishSubscribeOpenError(E::IncompatibleTypes) => {
            RuntimeError::TypeMismatch {
                service: topic.to_owned(),
                payload: T::NAME,
            }
        }
        other => RuntimeError::ipc("open the publish-subscribe service", topic, other),
    }
}

/// The pub-sub and event services of a topic, opened (or created) with the topic's settings.
struct Services<T: Payload> {
    pubsub: iceoryx2::service::port_factory::publish_subscribe::PortFactory<ipc::Service, T, ()>,
    event: iceoryx2::service::port_factory::event::PortFactory<ipc::Service>,
}

impl<T: Payload> Services<T> {
    fn open(node: &Node<ipc::Service>, topic: &Topic<T>) -> Result<Self, RuntimeError> {
        let name = service_name(topic.name)?;
        let q = topic.qos;
        let verifier = layout_verifier();
        let pubsub = node
            .service_builder(&name)
            .publish_subscribe::<T>()
            .max_publishers(q.max_publishers)
            .max_subscribers(q.max_subscribers)
            .subscriber_max_buffer_size(q.max_buffer.max(q.buffer))
            .history_size(q.history)
            .enable_safe_overflow(true)
            .open_or_create_with_attributes(&verifier)
            .map_err(|e| open_error::<T>(topic.name, e))?;
        let event = node
            .service_builder(&name)
            .event()
            .max_notifiers(q.max_publishers)
            .max_listeners(q.max_subscribers)
            .open_or_create_with_attributes(&verifier)
            .map_err(|e: EventOpenOrCreateError| {
                RuntimeError::ipc("open the event service", topic.name, e)
            })?;
        Ok(Self { pubsub, event })
    }
}

/// Sends payloads of type `T` on one topic and wakes its subscribers.
pub struct Publisher<T: Payload> {
    topic: &'static str,
    pub(crate) stage: Stage,
    publisher: IpcPublisher<T>,
    notifier: Notifier<ipc::Service>,
}

impl<T: Payload> std::fmt::Debug for Publisher<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Publisher")
            .field("topic", &self.topic)
            .finish()
    }
}

impl<T: Payload> Publisher<T> {
    pub(crate) fn open(
        node: &Node<ipc::Service>,
        topic: &Topic<T>,
        stage: Stage,
    ) -> Result<Self, RuntimeError> {
        let services = Services::open(node, topic)?;
        let publisher = services
            .pubsub
            .publisher_builder()
            .create()
            .map_err(|e| RuntimeError::ipc("create a publisher on", topic.name, e))?;
        let notifier = services
            .event
            .notifier_builder()
            .create()
            .map_err(|e| RuntimeError::ipc("create a notifier on", topic.name, e))?;
        Ok(Self {
            topic: topic.name,
            stage,
            publisher,
            notifier,
        })
    }

    /// The topic published on.
    pub fn topic(&self) -> &'static str {
        self.topic
    }

    /// Hands the topic's history to subscribers that joined since the last send, and wakes
    /// them: iceoryx2 delivers history only when the publisher touches its connections, so a
    /// quiet publisher calls this on its tick for late joiners (a restarted process).
    pub fn offer_history(&self) -> Result<(), RuntimeError> {
        use iceoryx2::port::update_connections::UpdateConnections;
        self.publisher
            .update_connections()
            .map_err(|e| RuntimeError::ipc("update the connections of", self.topic, e))?;
        self.notifier
            .notify()
            .map_err(|e| RuntimeError::ipc("notify on", self.topic, e))?;
        Ok(())
    }

    /// Loans a zeroed sample in shared memory, lets `fill` write it in place (no stack copy of
    /// the payload), stamps it as published by this stage, sends it and notifies.
    pub fn publish(&self, fill: impl FnOnce(&mut T)) -> Result<(), RuntimeError> {
        let mut sample = self
            .publisher
            .loan_uninit()
            .map_err(|e| RuntimeError::ipc("loan a sample on", self.topic, e))?;
        // SAFETY: T is Pod, so all-zero bytes are a valid T; the pointer covers one T.
        let mut sample = unsafe {
            sample.payload_mut().as_mut_ptr().write_bytes(0, 1);
            sample.assume_init()
        };
        let payload = sample.payload_mut();
        fill(payload);
        payload
            .header_mut()
            .push_stamp(self.stage, StageEvent::Publish, monotonic_ns());
        sample
            .send()
            .map_err(|e| RuntimeError::ipc("send on", self.topic, e))?;
        self.notifier
            .notify()
            .map_err(|e| RuntimeError::ipc("notify on", self.topic, e))?;
        Ok(())
    }
}

/// A validated payload taken from shared memory, with the time it was taken.
pub struct Received<'a, T> {
    /// The payload, validated, in shared memory.
    pub payload: &'a T,
    /// CLOCK_MONOTONIC nanoseconds when it was taken and validated.
    pub received_ns: u64,
}

/// Receives payloads of type `T` from one topic, validating each and counting rejections.
pub struct Subscriber<T: Payload> {
    topic: &'static str,
    hop_metric: String,
    validate_metric: String,
    subscriber: IpcSubscriber<T>,
    listener: Listener<ipc::Service>,
    metrics: Rc<RefCell<Metrics>>,
    rejected: Cell<u64>,
}

impl<T: Payload> std::fmt::Debug for Subscriber<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Subscriber")
            .field("topic", &self.topic)
            .finish()
    }
}

impl<T: Payload> Subscriber<T> {
    /// A subscriber holding up to `buffer` samples (at most the topic's `max_buffer`).
    pub(crate) fn open(
        node: &Node<ipc::Service>,
        topic: &Topic<T>,
        buffer: usize,
        metrics: Rc<RefCell<Metrics>>,
    ) -> Result<Self, RuntimeError> {
        let services = Services::open(node, topic)?;
        let subscriber = services
            .pubsub
            .subscriber_builder()
            .buffer_size(buffer)
            .create()
            .map_err(|e| RuntimeError::ipc("create a subscriber on", topic.name, e))?;
        let listener = services
            .event
            .listener_builder()
            .create()
            .map_err(|e| RuntimeError::ipc("create a listener on", topic.name, e))?;
        Ok(Self {
            topic: topic.name,
            hop_metric: format!("hop/{}", topic.name),
            validate_metric: format!("validate/{}", topic.name),
            subscriber,
            listener,
            metrics,
            rejected: Cell::new(0),
        })
    }

    /// The topic subscribed.
    pub fn topic(&self) -> &'static str {
        self.topic
    }

    /// Payloads rejected by validation so far.
    pub fn rejected(&self) -> u64 {
        self.rejected.get()
    }

    /// Whether a sample is waiting (for spinning before blocking).
    pub fn has_samples(&self) -> bool {
        self.subscriber.has_samples().unwrap_or(false)
    }

    /// Waits until `accept` takes a valid sample or `timeout` passes (lock-step replies):
    /// polls for up to `poll` (see [`poll_until`]), then blocks on the event. Samples `accept`
    /// declines (stale replies) are dropped. Returns whether one was taken. A sample found by
    /// the poll leaves its notification pending until the next call spends it (or a block
    /// returns at once for it, once).
    pub fn wait_for(
        &self,
        timeout: std::time::Duration,
        poll: std::time::Duration,
        mut accept: impl FnMut(Received<'_, T>) -> bool,
    ) -> Result<bool, RuntimeError> {
        let deadline = std::time::Instant::now() + timeout;
        let wait_error = |e| RuntimeError::ipc("wait on", self.topic, e);
        // The notifications of samples a poll took earlier are spent here, while the peer works
        // on the request, rather than between a sample's arrival and its taking.
        self.listener.try_wait(|_| {}).map_err(wait_error)?;
        loop {
            let mut taken = false;
            self.drain(|m| taken = taken || accept(m))?;
            if taken {
                return Ok(true);
            }
            let left = deadline.saturating_duration_since(std::time::Instant::now());
            if left.is_zero() {
                return Ok(false);
            }
            if !poll.is_zero() && poll_until(poll.min(left), || self.has_samples()) {
                continue;
            }
            self.listener.timed_wait(|_| {}, left).map_err(wait_error)?;
        }
    }

    /// Takes every waiting sample: valid ones go to `handle` (their publish-to-received time
    /// into the `hop/<topic>` histogram, the validation's part of it into `validate/<topic>`),
    /// invalid ones are counted and logged. Returns how many valid samples were handled.
    pub fn drain(&self, mut handle: impl FnMut(Received<'_, T>)) -> Result<usize, RuntimeError> {
        let mut handled = 0;
        loop {
            let sample = self
                .subscriber
                .receive()
                .map_err(|e| RuntimeError::ipc("receive on", self.topic, e))?;
            let Some(sample) = sample else {
                return Ok(handled);
            };
            let payload = sample.payload();
            let taken_ns = monotonic_ns();
            if let Err(err) = payload.validate() {
                self.reject(&err);
                continue;
            }
            let received_ns = monotonic_ns();
            let mut metrics = self.metrics.borrow_mut();
            metrics.record(&self.validate_metric, received_ns.saturating_sub(taken_ns));
            if let Some(sent) = payload.header().last(StageEvent::Publish) {
                metrics.record(&self.hop_metric, received_ns.saturating_sub(sent.t_ns));
            }
            drop(metrics);
            handle(Received {
                payload,
                received_ns,
            });
            handled += 1;
        }
    }

    fn reject(&self, err: &shared_types::ValidationError) {
        let n = self.rejected.get() + 1;
        self.rejected.set(n);
        self.metrics.borrow_mut().count_rejected(self.topic);
        if n <= REJECTIONS_LOGGED || n.is_multiple_of(1000) {
            warn!(topic = self.topic, rejected = n, "dropped a payload: {err}");
        }
    }

    pub(crate) fn listener(&self) -> &Listener<ipc::Service> {
        &self.listener
    }
}
