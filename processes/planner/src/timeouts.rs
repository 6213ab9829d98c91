//! The planner's patience, as a state machine the process ticks: a command the hand does not
//! answer is sent again after [`RESEND`] of silence and given up after [`HAND_WAIT`]; an
//! attempt that waits longer than [`MODEL_WAIT`] for the shape model that includes it fails
//! the trial.

use std::time::{Duration, Instant};

use shared_types::HandCommand;

/// How long an attempt waits for the shape model that includes it (restarts included) before
/// the trial fails.
pub const MODEL_WAIT: Duration = Duration::from_secs(60);
/// How long a command waits for the hand's answer, sent again meanwhile, before the attempt
/// is recorded as unanswered (a close or a shake takes seconds).
pub const HAND_WAIT: Duration = Duration::from_secs(60);
/// Silence after which a command is sent again.
pub const RESEND: Duration = Duration::from_secs(2);

/// What a tick found due.
#[derive(Debug, Clone)]
pub enum Due {
    /// Send this command again (its reply, or the command itself, was lost).
    Resend(Box<HandCommand>),
    /// The hand never answered: tell the session ([`crate::session::Session::on_hand_timeout`]).
    HandTimeout,
    /// The model never came: tell the session ([`crate::session::Session::on_model_timeout`]).
    ModelTimeout,
}

/// A command sent and not answered yet.
#[derive(Debug, Clone, Copy)]
struct Awaited {
    command: HandCommand,
    first: Instant,
    last: Instant,
}

impl Awaited {
    fn id(&self) -> (u32, u32) {
        (self.command.header.attempt, self.command.step)
    }
}

/// The clocks of the command in flight and of the wait for a model.
#[derive(Debug, Default)]
pub struct Timeouts {
    awaited: Option<Awaited>,
    model_since: Option<Instant>,
}

impl Timeouts {
    /// `command` was sent at `now`.
    pub fn sent(&mut self, command: HandCommand, now: Instant) {
        self.awaited = Some(Awaited {
            command,
            first: now,
            last: now,
        });
    }

    /// One tick at `now`: `awaited` is the (attempt, step) the session waits a reply for,
    /// `waiting_for_model` whether its last attempt waits for its model.
    pub fn on_tick(
        &mut self,
        awaited: Option<(u32, u32)>,
        waiting_for_model: bool,
        now: Instant,
    ) -> Vec<Due> {
        let mut due = Vec::new();
        if let Some(a) = self.awaited.as_mut()
            && Some(a.id()) == awaited
        {
            if now.duration_since(a.first) > HAND_WAIT {
                self.awaited = None;
                due.push(Due::HandTimeout);
            } else if now.duration_since(a.last) > RESEND {
                a.last = now;
                due.push(Due::Resend(Box::new(a.command)));
            }
        }
        if waiting_for_model {
            let started = *self.model_since.get_or_insert(now);
            if now.duration_since(started) > MODEL_WAIT {
                self.model_since = None;
                due.push(Due::ModelTimeout);
            }
        } else {
            self.model_since = None;
        }
        due
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn command(attempt: u32, step: u32) -> HandCommand {
        let mut c: HandCommand = bytemuck::Zeroable::zeroed();
        c.header.attempt = attempt;
        c.step = step;
        c
    }

    #[test]
    fn a_silent_hand_gets_the_command_again_then_gives_up() {
        let t0 = Instant::now();
        let mut t = Timeouts::default();
        t.sent(command(3, 1), t0);
        let at = |s: u64| t0 + Duration::from_secs(s);
        assert!(t.on_tick(Some((3, 1)), false, at(1)).is_empty());
        let due = t.on_tick(Some((3, 1)), false, at(3));
        assert!(
            matches!(&due[..], [Due::Resend(c)] if (c.header.attempt, c.step) == (3, 1)),
            "{due:?}"
        );
        assert!(
            t.on_tick(Some((3, 1)), false, at(4)).is_empty(),
            "the silence counts from the resend"
        );
        let due = t.on_tick(Some((3, 1)), false, at(61));
        assert!(matches!(due[..], [Due::HandTimeout]), "{due:?}");
        assert!(
            t.on_tick(Some((3, 1)), false, at(70)).is_empty(),
            "given up once"
        );
    }

    #[test]
    fn an_answered_command_is_not_sent_again() {
        let t0 = Instant::now();
        let mut t = Timeouts::default();
        t.sent(command(3, 1), t0);
        // The session moved on to the next step: the reply came.
        let later = t0 + Duration::from_secs(100);
        assert!(t.on_tick(Some((3, 2)), false, later).is_empty());
        assert!(t.on_tick(None, false, later).is_empty());
    }

    #[test]
    fn a_model_that_never_comes_fails_once_and_the_clock_restarts() {
        let t0 = Instant::now();
        let mut t = Timeouts::default();
        let at = |s: u64| t0 + Duration::from_secs(s);
        assert!(t.on_tick(None, true, at(0)).is_empty());
        assert!(t.on_tick(None, true, at(59)).is_empty());
        let due = t.on_tick(None, true, at(61));
        assert!(matches!(due[..], [Due::ModelTimeout]), "{due:?}");
        assert!(
            t.on_tick(None, true, at(62)).is_empty(),
            "a new wait starts"
        );
        // A model that came resets the wait.
        assert!(t.on_tick(None, false, at(63)).is_empty());
        assert!(t.on_tick(None, true, at(100)).is_empty());
        assert!(t.on_tick(None, true, at(159)).is_empty());
    }
}
