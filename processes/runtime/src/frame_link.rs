//! A driver's exchange with the tactile process: each tactile frame of a close goes out on
//! `tactile/frame`, tagged with its attempt and number, and comes back as `tactile/contacts`.
//!
//! In *lock-step* the driver waits for that frame's contacts: a deadline that passes is
//! counted and the frame sent again (a restarted tactile process never saw it); a late answer
//! is never taken as "no contact". In *real time* the driver does not wait: frames go out on
//! its own clock, one per period, and each takes the newest contacts that have arrived,
//! whatever frame they answer (none yet: no contact), with their age measured, as a hand that
//! streams its frames at 1 kHz does.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use shared_types::{ContactSet, FINGERS, FingerContact, Header, TactileFrame};

use crate::channel::{Publisher, Subscriber};
use crate::clock::monotonic_ns;
use crate::context::ProcessContext;
use crate::error::RuntimeError;

/// How often a wait for the contacts looks for a stop request.
const STOP_CHECK: Duration = Duration::from_millis(20);

/// The clock frames go out on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clock {
    /// Each frame waits for its own contacts before the next step.
    LockStep,
    /// One frame per `period` of wall time; contacts are taken as they arrive.
    Realtime {
        /// The frame (and physics) period.
        period: Duration,
    },
}

/// Frames a real-time link remembers the send time of, to measure the contacts' age.
const SENT_KEPT: usize = 4096;

/// How frames go out and how each waits for its contacts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameWait {
    /// Lock-step or real time.
    pub clock: Clock,
    /// The wait after which the frame is sent again (counted as a miss).
    pub deadline: Duration,
    /// Polling before blocking (0: block at once); see [`glance_runtime::poll_until`].
    pub poll: Duration,
}

/// The contacts the tactile process answered a frame with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrameAnswer {
    /// The frame's tag (`attempt << 32 | frame`), which the contact set carries.
    pub seq: u64,
    /// Its contacts.
    pub contacts: [FingerContact; FINGERS],
    /// Deadlines missed waiting for it.
    pub missed: u32,
}

/// The frames of one command out, their contacts in.
pub struct FrameLink<'a> {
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
    /// Real time: when the next frame is due.
    due: Option<Instant>,
    /// Real time: the number and send time (CLOCK_MONOTONIC ns) of the latest frames.
    sent: VecDeque<(u32, u64)>,
    /// Real time: the newest contacts received.
    latest: Option<FrameAnswer>,
}

impl<'a> FrameLink<'a> {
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
            due: None,
            sent: VecDeque::new(),
            latest: None,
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

impl FrameLink<'_> {
    /// Sends `frame` as the command's next one and returns the contacts it acts on: in
    /// lock-step this frame's, in real time the newest that arrived (seq 0 and no contact
    /// before the first). None when the process is stopping or the exchange met an IPC error
    /// ([`FrameLink::finish`] has it).
    pub fn exchange(&mut self, frame: &TactileFrame) -> Option<FrameAnswer> {
        match self.wait.clock {
            Clock::LockStep => self.lock_step(frame),
            Clock::Realtime { period } => self.realtime(frame, period),
        }
    }

    fn realtime(&mut self, frame: &TactileFrame, period: Duration) -> Option<FrameAnswer> {
        if self.ctx.termination_requested() || self.error.is_some() {
            return None;
        }
        // One frame per period of wall time; a step that overran by a whole period starts
        // the schedule again from now rather than sending a burst to catch up.
        let now = Instant::now();
        let due = match self.due {
            Some(due) if now < due => {
                std::thread::sleep(due - now);
                due
            }
            Some(due) if now > due + period => {
                self.ctx
                    .metrics()
                    .record("reflex/overrun", (now - due).as_nanos() as u64);
                now
            }
            Some(due) => due,
            None => now,
        };
        self.due = Some(due + period);
        self.frame_seq += 1;
        let tag = (u64::from(self.attempt) << 32) | self.frame_seq;
        self.send(frame, tag);
        let sent_ns = monotonic_ns();
        self.sent.push_back((self.frame_seq as u32, sent_ns));
        if self.sent.len() > SENT_KEPT {
            self.sent.pop_front();
        }
        let (trial, attempt) = (self.trial, u64::from(self.attempt));
        let mut newest = self.latest;
        let drained = self.contacts.drain(|m| {
            let h = m.payload.header;
            let fresher = newest.is_none_or(|n| h.seq > n.seq);
            if h.trial == trial && h.seq >> 32 == attempt && fresher {
                newest = Some(FrameAnswer {
                    seq: h.seq,
                    contacts: m.payload.fingers,
                    missed: 0,
                });
            }
        });
        self.keep(drained);
        if newest != self.latest
            && let Some(answer) = newest
        {
            let number = (answer.seq & u64::from(u32::MAX)) as u32;
            if let Some(&(_, sent)) = self.sent.iter().find(|(n, _)| *n == number) {
                self.ctx
                    .metrics()
                    .record("reflex/contact-age", monotonic_ns().saturating_sub(sent));
            }
        }
        self.latest = newest;
        Some(self.latest.unwrap_or(FrameAnswer {
            seq: 0,
            contacts: [FingerContact::default(); FINGERS],
            missed: 0,
        }))
    }

    fn lock_step(&mut self, frame: &TactileFrame) -> Option<FrameAnswer> {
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
        let FrameWait { deadline, poll, .. } = self.wait;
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
                return Some(FrameAnswer {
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
