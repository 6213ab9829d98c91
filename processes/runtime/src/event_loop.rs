//! The event-driven wait loop of a process: one WaitSet over the listeners of its subscribers,
//! with per-source deadlines, an optional periodic tick, and an optional poll before blocking
//! (it trades CPU for wake-up latency, and yields the vCPU to a peer that needs it).

use std::time::Duration;

use crate::context::termination_requested;
use crate::poll::poll_until;
use iceoryx2::port::listener::Listener;
use iceoryx2::prelude::*;
use iceoryx2::waitset::WaitSetRunResult;
use shared_types::Payload;

use crate::channel::Subscriber;
use crate::error::RuntimeError;

/// Something the loop can wait on: a listener to block on and a cheap check for data.
pub trait Wakeable {
    /// The listener to block on.
    fn listener(&self) -> &Listener<ipc::Service>;
    /// Whether data is waiting (for the spin).
    fn has_data(&self) -> bool;
}

impl<T: Payload> Wakeable for Subscriber<T> {
    fn listener(&self) -> &Listener<ipc::Service> {
        Subscriber::listener(self)
    }

    fn has_data(&self) -> bool {
        self.has_samples()
    }
}

/// A source to wait on, with an optional deadline: if nothing arrives within it, the loop
/// reports [`Wake::Missed`].
#[derive(Clone)]
pub struct Source<'a> {
    /// What is waited on.
    pub wakeable: &'a dyn Wakeable,
    /// The longest silence before [`Wake::Missed`].
    pub deadline: Option<Duration>,
}

impl<'a> Source<'a> {
    /// A source without a deadline.
    pub fn new(wakeable: &'a dyn Wakeable) -> Self {
        Self {
            wakeable,
            deadline: None,
        }
    }

    /// A source whose silence longer than `deadline` is reported.
    pub fn with_deadline(wakeable: &'a dyn Wakeable, deadline: Duration) -> Self {
        Self {
            wakeable,
            deadline: Some(deadline),
        }
    }
}

/// Why the callback was called.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wake {
    /// Source `i` may have data: drain it.
    Data(usize),
    /// Source `i` had no data within its deadline.
    Missed(usize),
    /// The periodic tick passed.
    Tick,
}

/// What the callback wants next.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Flow {
    /// Go on waiting.
    Continue,
    /// Leave the loop.
    Stop,
}

/// Why [`EventLoop::run`] returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoopExit {
    /// The callback returned [`Flow::Stop`].
    Stopped,
    /// SIGINT or SIGTERM arrived.
    Signal,
}

/// Waits on sources and calls back when they have data, miss a deadline or a tick passes.
#[derive(Debug, Clone, Copy, Default)]
pub struct EventLoop {
    spin: Duration,
    tick: Option<Duration>,
}

impl EventLoop {
    /// A loop that blocks at once (no spin) and has no tick.
    pub fn new() -> Self {
        Self::default()
    }

    /// Polls the sources for up to `spin` before each blocking wait (see [`poll_until`]).
    pub fn spin(mut self, spin: Duration) -> Self {
        self.spin = spin;
        self
    }

    /// Calls back with [`Wake::Tick`] every `period`.
    pub fn tick(mut self, period: Duration) -> Self {
        self.tick = Some(period);
        self
    }

    /// Runs until the callback stops or a termination signal arrives.
    pub fn run(
        &self,
        sources: &[Source<'_>],
        mut callback: impl FnMut(Wake) -> Flow,
    ) -> Result<LoopExit, RuntimeError> {
        let waitset = WaitSetBuilder::new()
            .create::<ipc::Service>()
            .map_err(|e| RuntimeError::ipc("create", "waitset", e))?;
        let mut guards = Vec::with_capacity(sources.len());
        for (i, source) in sources.iter().enumerate() {
            let listener = source.wakeable.listener();
            let guard = match source.deadline {
                Some(d) => waitset.attach_deadline(listener, d),
                None => waitset.attach_notification(listener),
            }
            .map_err(|e| {
                RuntimeError::ipc("attach a listener to", format!("waitset source {i}"), e)
            })?;
            guards.push(guard);
        }
        let tick_guard = match self.tick {
            Some(period) => Some(
                waitset
                    .attach_interval(period)
                    .map_err(|e| RuntimeError::ipc("attach an interval to", "waitset", e))?,
            ),
            None => None,
        };
        // The spin is for the next message of a stream: it runs after data, not after a tick
        // or a missed deadline, so an idle process blocks at once.
        let mut streaming = !self.spin.is_zero();
        loop {
            // After a sample taken in the spin, the WaitSet only looks at what else is due (the
            // tick, deadlines, the sample's own notification) and the loop spins again: a
            // blocking wait here would send every other message through a kernel wake-up.
            if streaming {
                streaming = match self.spin_once(sources, &mut callback) {
                    Spin::Exit(exit) => return Ok(exit),
                    Spin::Handled => true,
                    Spin::Idle => false,
                };
            }
            let timeout = if streaming {
                Duration::ZERO
            } else {
                Duration::MAX
            };
            let mut flow = Flow::Continue;
            let result = waitset
                .wait_and_process_once_with_timeout(
                    |id| {
                        if tick_guard.as_ref().is_some_and(|t| id.has_event_from(t)) {
                            flow = callback(Wake::Tick);
                        } else if let Some(i) = guards.iter().position(|g| id.has_event_from(g)) {
                            // Consume the notification, or the WaitSet wakes at once again.
                            let _ = sources[i].wakeable.listener().try_wait(|_| {});
                            streaming = !self.spin.is_zero();
                            flow = callback(Wake::Data(i));
                        } else if let Some(i) =
                            guards.iter().position(|g| id.has_missed_deadline(g))
                        {
                            flow = callback(Wake::Missed(i));
                        }
                        match flow {
                            Flow::Continue => CallbackProgression::Continue,
                            Flow::Stop => CallbackProgression::Stop,
                        }
                    },
                    timeout,
                )
                .map_err(|e| RuntimeError::ipc("wait on", "waitset", e))?;
            match result {
                WaitSetRunResult::StopRequest => return Ok(LoopExit::Stopped),
                WaitSetRunResult::TerminationRequest => return Ok(LoopExit::Signal),
                // Any signal interrupts the wait; only SIGINT/SIGTERM end the loop (seen here or
                // by a callback's long loop, which took it from iceoryx2's handler).
                _ if termination_requested() => return Ok(LoopExit::Signal),
                WaitSetRunResult::Interrupt => {}
                WaitSetRunResult::AllEventsHandled => {
                    if flow == Flow::Stop {
                        return Ok(LoopExit::Stopped);
                    }
                }
            }
        }
    }

    /// Polls every source until one has data (handled at once) or the spin budget is spent,
    /// yielding the vCPU between looks. The sample's notification is left for the WaitSet,
    /// which resets the source's deadline when it sees it.
    fn spin_once(&self, sources: &[Source<'_>], callback: &mut impl FnMut(Wake) -> Flow) -> Spin {
        let (mut ready, mut signalled) = (None, false);
        poll_until(self.spin, || {
            signalled = termination_requested();
            ready = sources.iter().position(|s| s.wakeable.has_data());
            signalled || ready.is_some()
        });
        if signalled {
            return Spin::Exit(LoopExit::Signal);
        }
        match ready {
            None => Spin::Idle,
            Some(i) => match callback(Wake::Data(i)) {
                Flow::Stop => Spin::Exit(LoopExit::Stopped),
                Flow::Continue => Spin::Handled,
            },
        }
    }
}

/// What a spin ended with.
enum Spin {
    /// The loop ends.
    Exit(LoopExit),
    /// A source had data and its handler ran.
    Handled,
    /// The budget passed with nothing to handle.
    Idle,
}
