//! `tactile/contacts`: per finger, whether it touches, where, along which normal, how hard.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::FINGERS;
use crate::error::{Checker, Field, ValidationError};
use crate::header::Header;
use crate::payload::Payload;

/// One finger's contact estimate, in the world frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("glance::FingerContact")]
pub struct FingerContact {
    /// 1 when the finger touches the object; the point, normal and force are meaningful only
    /// then.
    pub valid: u32,
    /// 1 when the finger touched the support the object stands on, not the object: a record
    /// of the planner's (`trial/result`), whose `valid` is then 0 and whose point, normal and
    /// force are the support's touch. Always 0 from the tactile process and the driver.
    pub support: u32,
    /// Contact point, metres.
    pub point: [f64; 3],
    /// Unit surface normal at the contact, pointing out of the object.
    pub normal: [f64; 3],
    /// Normal force estimate, newtons.
    pub force: f64,
    /// Fingertip position from forward kinematics, metres (meaningful with or without contact).
    pub fingertip: [f64; 3],
}

impl FingerContact {
    /// Checks one finger's entry; `i` is its index for the error message.
    pub fn validate(&self, check: &Checker, i: usize) -> Result<bool, ValidationError> {
        let valid = check.flag(Field::at("fingers.valid", i), self.valid)?;
        check.flag(Field::at("fingers.support", i), self.support)?;
        check.finite(Field::at("fingers.fingertip", i), &self.fingertip)?;
        if valid {
            check.finite(Field::at("fingers.point", i), &self.point)?;
            check.unit(Field::at("fingers.normal", i), &self.normal)?;
            check.range(Field::at("fingers.force", i), self.force, 0.0, f64::MAX)?;
        }
        Ok(valid)
    }
}

/// Contacts of all fingers extracted from one tactile frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, ZeroCopySend)]
#[type_name("glance::ContactSet")]
pub struct ContactSet {
    /// The common header: request tag, trial, attempt, stage stamps.
    pub header: Header,
    /// One estimate per finger: the thumb, finger 1, finger 3.
    pub fingers: [FingerContact; FINGERS],
}

impl Payload for ContactSet {
    const NAME: &'static str = "ContactSet";
    payload_header!();

    fn validate(&self) -> Result<(), ValidationError> {
        let check = Checker::new(Self::NAME);
        self.header.validate(Self::NAME)?;
        for (i, f) in self.fingers.iter().enumerate() {
            f.validate(&check, i)?;
        }
        Ok(())
    }
}
