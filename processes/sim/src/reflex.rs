//! The reflex over shared memory, in lock-step: each tactile frame of a close goes out on
//! `tactile/frame`, tagged with its attempt and number, and the physics waits for that frame's
//! `tactile/contacts`. A deadline that passes is counted and the frame sent again (a restarted
//! tactile process never saw it); a late answer is never taken as "no contact".

use std::time::{Duration, Instant};

use glance_runtime::clock::monotonic_ns;
use glance_runtime::{ProcessContext, Publisher, RuntimeError, Subscriber};
use shared_types::{ContactSet, Header, TactileFrame};

use crate::world::grasp::{Reflex, ReflexAnswer};

/// How often a wait for the contacts looks for a stop request.
const STOP_CHECK: Duration = Duration::from_millis(20);

/// How each frame waits for its contacts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameWait {
    /// The wait after which the frame is sent again (counted as a miss).
    pub deadline: Duration,
    /// Polling before blocking (0: block at once); see [`glance_runtime::poll_until`].
    pub poll: Duration,
}

impl FrameWait {
    /// The wait the `[closing]` settings ask for.
    pub fn of(closing: &crate::config::ClosingConfig) -> Self {
        Self {
            deadline: Duration::from_millis(closing.deadline_ms),
            poll: Duration::from_micros(closing.poll_us),
        }
    }
}

/// The reflex of one command: its frames out, their contacts in.
pub struct TactileLink<'a> {
    ctx: &'a ProcessContext,
    frames: &'a Publisher<TactileFrame>,
    contacts: &'a Subscriber<ContactSet>,
    wait: FrameWait,
    trial: u32,
    attempt: u32,
    frame_seq: u64,
    /// When the last answer was handed back: the time to the next frame is the simulator's
    /// own work per frame (control, physics, taxels).
    answered_at: Option<u64>,
    /// The first IPC error: it ends the close (as a stop would) and the process.
    error: Option<RuntimeError>,
}

impl<'a> TactileLink<'a> {
    /// The link for the frames of attempt `attempt` of trial `trial`; each frame waits for its
    /// contacts as `wait` says before it is sent again.
    pub fn new(
        ctx: &'a ProcessContext,
        frames: &'a Publisher<TactileFrame>,
        contacts: &'a Subscriber<ContactSet>,
        wait: FrameWait,
        (trial, attempt): (u32, u32),
    ) -> Self {
        Self {
            ctx,
            frames,
            contacts,
            wait,
            trial,
            attempt,
            frame_seq: 0,
            answered_at: None,
            error: None,
        }
    }

    /// The first IPC error met, if any.
    pub fn finish(self) -> Result<(), RuntimeError> {
        self.error.map_or(Ok(()), Err)
    }

    fn keep<T>(&mut self, result: Result<T, RuntimeError>) -> Option<T> {
        match result {
            Ok(v) => Some(v),
            Err(e) => {
                self.error.get_or_insert(e);
                None
            }
        }
    }

    fn send(&mut self, frame: &TactileFrame, tag: u64) {
        let (trial, attempt) = (self.trial, self.attempt);
        let sent = self.frames.publish(|out| {
            *out = *frame;
            out.header = Header {
                seq: tag,
                trial,
                attempt,
                ..Default::default()
            };
        });
        self.keep(sent);
    }
}

impl Reflex for TactileLink<'_> {
    fn contacts(&mut self, frame: &TactileFrame) -> Option<ReflexAnswer> {
        self.frame_seq += 1;
        let tag = (u64::from(self.attempt) << 32) | self.frame_seq;
        let sent = monotonic_ns();
        if let Some(answered) = self.answered_at {
            self.ctx
                .metrics()
                .record("reflex/frame-work", sent.saturating_sub(answered));
        }
        self.send(frame, tag);
        let mut missed = 0;
        let FrameWait { deadline, poll } = self.wait;
        let mut due = Instant::now() + deadline;
        loop {
            let mut answer = None;
            let trial = self.trial;
            let got = self.contacts.wait_for(STOP_CHECK.min(deadline), poll, |m| {
                let h = m.payload.header;
                if h.seq != tag || h.trial != trial {
                    return false;
                }
                answer = Some(m.payload.fingers);
                true
            });
            self.keep(got);
            if let Some(fingers) = answer {
                let now = monotonic_ns();
                self.ctx
                    .metrics()
                    .record("reflex/round-trip", now.saturating_sub(sent));
                self.answered_at = Some(now);
                return Some(ReflexAnswer {
                    seq: tag,
                    contacts: fingers,
                    missed,
                });
            }
            if self.ctx.termination_requested() || self.error.is_some() {
                return None;
            }
            if Instant::now() >= due {
                missed += 1;
                self.ctx
                    .metrics()
                    .record("reflex/missed-deadline", deadline.as_nanos() as u64);
                self.send(frame, tag);
                due = Instant::now() + deadline;
            }
        }
    }
}
