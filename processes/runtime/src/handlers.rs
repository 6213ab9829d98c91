//! A process as wiring: each subscriber registers its own handler over the process's state, so
//! data can only reach the handler of the subscriber it came on, and the first error a handler
//! returns stops the loop and is returned from it.

use std::time::Duration;

use shared_types::Payload;

use crate::channel::{Received, Subscriber};
use crate::error::RuntimeError;
use crate::event_loop::{EventLoop, Flow, LoopExit, Source, Wake};

type Handler<'a, S> = Box<dyn FnMut(&mut S) -> Result<Flow, RuntimeError> + 'a>;

struct Entry<'a, S> {
    source: Source<'a>,
    on_data: Handler<'a, S>,
    on_missed: Option<Handler<'a, S>>,
}

/// The handlers of a process over its state `S`: one per subscriber (with an optional
/// deadline), and one for the loop's tick.
///
/// ```
/// use std::time::Duration;
///
/// use glance_runtime::{EventLoop, Flow, Handlers, Instance, ProcessContext};
/// use shared_types::{Stage, topics};
///
/// # fn main() -> Result<(), glance_runtime::RuntimeError> {
/// let instance = Instance::new(&format!("doc{}-handlers", std::process::id()))?;
/// let ctx = ProcessContext::new("doc", Stage::Probe, instance.clone())?;
/// let contacts = ctx.subscriber(&topics::TACTILE_CONTACTS)?;
/// let publisher = ctx.publisher(&topics::TACTILE_CONTACTS)?;
/// publisher.publish(|set| set.header.attempt = 3)?;
/// /// The process's state: what its handlers change.
/// #[derive(Default)]
/// struct Seen {
///     attempts: Vec<u32>,
///     ticks: u32,
/// }
/// let handlers = Handlers::new()
///     .on(&contacts, |seen: &mut Seen, m| {
///         seen.attempts.push(m.payload.header.attempt);
///         Ok(Flow::Continue)
///     })
///     .on_tick(|seen| {
///         seen.ticks += 1;
///         Ok(if seen.attempts.is_empty() && seen.ticks < 100 { Flow::Continue } else { Flow::Stop })
///     });
/// let mut seen = Seen::default();
/// EventLoop::new()
///     .tick(Duration::from_millis(10))
///     .serve(&mut seen, handlers)?;
/// assert_eq!(seen.attempts, [3]);
/// drop((contacts, publisher, ctx));
/// glance_runtime::remove_instance_files(&instance)?;
/// # Ok(())
/// # }
/// ```
pub struct Handlers<'a, S> {
    entries: Vec<Entry<'a, S>>,
    on_tick: Option<Handler<'a, S>>,
}

impl<S> Default for Handlers<'_, S> {
    fn default() -> Self {
        Self {
            entries: Vec::new(),
            on_tick: None,
        }
    }
}

/// Drains `subscriber`, handing each payload to `handle` until one stops the loop or fails
/// (the rest are taken and dropped: the loop ends).
fn drainer<'a, S, T: Payload>(
    subscriber: &'a Subscriber<T>,
    mut handle: impl FnMut(&mut S, Received<'_, T>) -> Result<Flow, RuntimeError> + 'a,
) -> Handler<'a, S> {
    Box::new(move |state: &mut S| {
        let mut outcome = Ok(Flow::Continue);
        subscriber.drain(|m| {
            if matches!(outcome, Ok(Flow::Continue)) {
                outcome = handle(state, m);
            }
        })?;
        outcome
    })
}

impl<'a, S> Handlers<'a, S> {
    /// No handlers yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Calls `handle` with every payload `subscriber` receives.
    pub fn on<T: Payload>(
        mut self,
        subscriber: &'a Subscriber<T>,
        handle: impl FnMut(&mut S, Received<'_, T>) -> Result<Flow, RuntimeError> + 'a,
    ) -> Self {
        self.entries.push(Entry {
            source: Source::new(subscriber),
            on_data: drainer(subscriber, handle),
            on_missed: None,
        });
        self
    }

    /// Like [`Handlers::on`], and calls `missed` when nothing arrived within `deadline`.
    pub fn on_within<T: Payload>(
        mut self,
        subscriber: &'a Subscriber<T>,
        deadline: Duration,
        handle: impl FnMut(&mut S, Received<'_, T>) -> Result<Flow, RuntimeError> + 'a,
        missed: impl FnMut(&mut S) -> Result<Flow, RuntimeError> + 'a,
    ) -> Self {
        self.entries.push(Entry {
            source: Source::with_deadline(subscriber, deadline),
            on_data: drainer(subscriber, handle),
            on_missed: Some(Box::new(missed)),
        });
        self
    }

    /// Calls `handle` on every tick of the loop ([`EventLoop::tick`]).
    pub fn on_tick(
        mut self,
        handle: impl FnMut(&mut S) -> Result<Flow, RuntimeError> + 'a,
    ) -> Self {
        self.on_tick = Some(Box::new(handle));
        self
    }
}

impl EventLoop {
    /// Runs `handlers` over `state` until one returns [`Flow::Stop`] or an error, or a
    /// termination signal arrives; the first error is returned.
    pub fn serve<S>(
        &self,
        state: &mut S,
        handlers: Handlers<'_, S>,
    ) -> Result<LoopExit, RuntimeError> {
        let Handlers {
            mut entries,
            mut on_tick,
        } = handlers;
        let sources: Vec<Source<'_>> = entries.iter().map(|e| e.source.clone()).collect();
        let mut failure = None;
        let exit = self.run(&sources, |wake| {
            let handler = match wake {
                Wake::Data(i) => Some(&mut entries[i].on_data),
                Wake::Missed(i) => entries[i].on_missed.as_mut(),
                Wake::Tick => on_tick.as_mut(),
            };
            match handler.map(|h| h(state)) {
                Some(Ok(Flow::Stop)) => Flow::Stop,
                Some(Err(e)) => {
                    failure = Some(e);
                    Flow::Stop
                }
                Some(Ok(Flow::Continue)) | None => Flow::Continue,
            }
        })?;
        failure.map_or(Ok(exit), Err)
    }
}
