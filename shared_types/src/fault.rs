//! `trial/fault`: a process cannot do its part of a trial (an unknown object, a mesh that does
//! not load, a cloud the shape model refuses). The supervisor fails the trial with the message
//! instead of waiting for it forever.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::error::{Checker, Field, Problem, ValidationError};
use crate::header::{Header, Stage};
use crate::payload::Payload;

/// Bytes of a fault message; a longer one is cut at a character boundary.
pub const FAULT_MESSAGE_CAPACITY: usize = 512;

/// Why a trial cannot go on, from the stage that found out.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, ZeroCopySend)]
#[type_name("glance::TrialFault")]
pub struct TrialFault {
    /// The common header: request tag, trial, attempt, stage stamps.
    pub header: Header,
    /// The [`Stage`] that reports, as an integer.
    pub stage: u32,
    /// Bytes of `message` in use.
    pub len: u32,
    /// UTF-8 text, `len` bytes.
    pub message: [u8; FAULT_MESSAGE_CAPACITY],
}

impl TrialFault {
    /// Sets the message, cut to the capacity at a character boundary.
    pub fn set_message(&mut self, text: &str) {
        let mut end = text.len().min(FAULT_MESSAGE_CAPACITY);
        while !text.is_char_boundary(end) {
            end -= 1;
        }
        self.message = [0; FAULT_MESSAGE_CAPACITY];
        self.message[..end].copy_from_slice(&text.as_bytes()[..end]);
        self.len = end as u32;
    }

    /// The message (call after `validate`).
    pub fn message(&self) -> &str {
        let len = (self.len as usize).min(FAULT_MESSAGE_CAPACITY);
        core::str::from_utf8(&self.message[..len]).unwrap_or("")
    }
}

impl Payload for TrialFault {
    const NAME: &'static str = "TrialFault";
    payload_header!();

    fn validate(&self) -> Result<(), ValidationError> {
        let check = Checker::new(Self::NAME);
        self.header.validate(Self::NAME)?;
        check.enumeration::<Stage>(Field::new("stage"), "stage", self.stage)?;
        let len = check.count(
            Field::new("len"),
            u64::from(self.len),
            FAULT_MESSAGE_CAPACITY,
        )?;
        core::str::from_utf8(&self.message[..len]).map_err(|_| {
            check.error(
                Field::new("message"),
                Problem::Inconsistent("message is not UTF-8"),
            )
        })?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_long_message_is_cut_at_a_character_boundary() {
        let mut f = TrialFault::zeroed();
        f.stage = Stage::Driver.as_u32();
        f.set_message(&"é".repeat(400));
        assert!(f.validate().is_ok());
        assert_eq!(f.message().len(), 512);
        f.len = 513;
        assert!(f.validate().is_err());
    }
}
