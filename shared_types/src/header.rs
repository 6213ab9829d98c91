//! The header every payload starts with: identity of the data and the stamps of the stages it
//! passed, so per-hop and per-stage latency come from the data itself.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::error::{Checker, Field, ValidationError};

/// How many stage stamps a header carries; a full header drops further stamps.
pub const MAX_STAMPS: usize = 16;

checked_enum! {
    /// The pipeline stage that stamped a payload.
    pub enum Stage {
        /// The supervisor and its trial protocol.
        Supervisor = 1 => "supervisor",
        /// The hand, arm and camera: the simulator or a hardware driver.
        Driver = 2 => "driver",
        /// Tactile extraction.
        Tactile = 3 => "tactile",
        /// The shape model.
        Gpis = 4 => "gpis",
        /// The grasp search.
        Planner = 5 => "planner",
        /// A latency benchmark peer.
        Probe = 6 => "probe",
        /// The recorder: subscribes every topic, publishes none.
        Recorder = 7 => "recorder",
    }
}

checked_enum! {
    /// What the stage did when it stamped.
    pub enum StageEvent {
        /// Handed to the transport.
        Publish = 1 => "publish",
        /// Taken from the transport and validated.
        Receive = 2 => "receive",
        /// Processing finished.
        Done = 3 => "done",
    }
}

/// One CLOCK_MONOTONIC stamp (nanoseconds) left by a stage.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Pod, Zeroable, ZeroCopySend)]
#[type_name("glance::StageStamp")]
pub struct StageStamp {
    /// [`Stage`] as an integer.
    pub stage: u32,
    /// [`StageEvent`] as an integer.
    pub event: u32,
    /// CLOCK_MONOTONIC nanoseconds.
    pub t_ns: u64,
}

/// Identity of a payload (sequence, trial, attempt) and the stages it has passed.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Pod, Zeroable, ZeroCopySend)]
#[type_name("glance::Header")]
pub struct Header {
    /// The request tag a reply is matched by: the driver numbers each tactile frame of a close
    /// (attempt << 32 | frame), the tactile process's contact set carries its frame's, and
    /// `hand/state` names the set a command ended on by it (`contacts_seq`). 0 on payloads
    /// nothing answers.
    pub seq: u64,
    /// The trial the payload belongs to.
    pub trial: u32,
    /// The attempt within the trial (0: none).
    pub attempt: u32,
    /// Stamps in use.
    pub stamp_count: u32,
    /// Padding (keeps the layout 8-byte aligned).
    pub _reserved: u32,
    /// The stamps of the stages passed, oldest first.
    pub stamps: [StageStamp; MAX_STAMPS],
}

impl Header {
    /// Appends a stamp; returns false (and keeps the header unchanged) when it is full.
    pub fn push_stamp(&mut self, stage: Stage, event: StageEvent, t_ns: u64) -> bool {
        let n = self.stamp_count as usize;
        if n >= MAX_STAMPS {
            return false;
        }
        self.stamps[n] = StageStamp {
            stage: stage.as_u32(),
            event: event.as_u32(),
            t_ns,
        };
        self.stamp_count += 1;
        true
    }

    /// The stamps present (call after `validate`; a corrupt count is clamped).
    pub fn stamps(&self) -> &[StageStamp] {
        &self.stamps[..(self.stamp_count as usize).min(MAX_STAMPS)]
    }

    /// The most recent stamp with this event, if any.
    pub fn last(&self, event: StageEvent) -> Option<StageStamp> {
        self.stamps()
            .iter()
            .rev()
            .find(|s| s.event == event.as_u32())
            .copied()
    }

    /// Checks the stamp count and that every stamp names a known stage and event.
    pub fn validate(&self, payload: &'static str) -> Result<(), ValidationError> {
        let check = Checker::new(payload);
        let n = check.count(
            Field::new("header.stamp_count"),
            u64::from(self.stamp_count),
            MAX_STAMPS,
        )?;
        for (i, s) in self.stamps[..n].iter().enumerate() {
            check.enumeration::<Stage>(Field::at("header.stamps.stage", i), "stage", s.stage)?;
            check.enumeration::<StageEvent>(
                Field::at("header.stamps.event", i),
                "stage event",
                s.event,
            )?;
        }
        Ok(())
    }
}
