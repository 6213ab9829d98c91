//! The reflex over shared memory: the runtime's [`FrameLink`] with the tactile process, on the
//! clock and with the wait the `[closing]` settings ask for.

use std::time::Duration;

use glance_runtime::frame_link::{Clock, FrameLink, FrameWait};
use shared_types::TactileFrame;

use crate::config::ClockSetting;
use crate::world::grasp::{Reflex, ReflexAnswer};

/// The clock and the wait the `[closing]` settings ask for; in real time a frame per physics
/// step.
pub fn frame_wait(config: &crate::config::SimConfig) -> FrameWait {
    let closing = &config.closing;
    FrameWait {
        clock: match closing.clock {
            ClockSetting::LockStep => Clock::LockStep,
            ClockSetting::Realtime => Clock::Realtime {
                period: Duration::from_secs_f32(config.physics.dt),
            },
        },
        deadline: Duration::from_millis(closing.deadline_ms),
        poll: Duration::from_micros(closing.poll_us),
    }
}

impl Reflex for FrameLink<'_> {
    fn contacts(&mut self, frame: &TactileFrame) -> Option<ReflexAnswer> {
        self.exchange(frame).map(|a| ReflexAnswer {
            seq: a.seq,
            contacts: a.contacts,
            missed: a.missed,
        })
    }
}
