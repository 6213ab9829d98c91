//! `tactile/frame`: raw 12-bit taxel pressures of the six pads and where the pads are.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::FINGERS;
use crate::error::{Checker, Field, Problem, ValidationError};
use crate::geometry::Pose;
use crate::header::Header;
use crate::payload::Payload;

/// Taxel columns of every pad.
pub const PAD_COLS: usize = 6;
/// Rows of a proximal pad.
pub const PROXIMAL_ROWS: usize = 14;
/// Rows of a distal pad.
pub const DISTAL_ROWS: usize = 13;
/// Capacity of a pad's taxel array (the proximal size).
pub const PAD_TAXELS: usize = PAD_COLS * PROXIMAL_ROWS;
/// Pads per hand: a proximal and a distal pad on each finger.
pub const PADS: usize = 2 * FINGERS;
/// Largest 12-bit taxel value.
pub const TAXEL_MAX: u16 = 4095;

checked_enum! {
    /// Which link of a finger a pad is on.
    pub enum PadKind {
        /// On the proximal link.
        Proximal = 1 => "proximal",
        /// On the distal link.
        Distal = 2 => "distal",
    }
}

impl PadKind {
    /// Taxel rows of a pad of this kind.
    pub const fn rows(self) -> usize {
        match self {
            PadKind::Proximal => PROXIMAL_ROWS,
            PadKind::Distal => DISTAL_ROWS,
        }
    }
}

/// One pad: its pose (pad frame: z the inward normal) and row-major taxels.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, ZeroCopySend)]
#[type_name("glance::TactilePad")]
pub struct TactilePad {
    /// The pad's pose, world frame (z: the inward normal).
    pub pose: Pose,
    /// [`PadKind`] as an integer.
    pub kind: u32,
    /// Finger index, 0..FINGERS.
    pub finger: u32,
    /// Taxel rows in use.
    pub rows: u32,
    /// Taxel columns in use.
    pub cols: u32,
    /// Row-major pressures, `rows * cols` used, each at most [`TAXEL_MAX`].
    pub taxels: [u16; PAD_TAXELS],
}

impl TactilePad {
    /// Pad `index` of the SDH2 layout: pad `2f` is the proximal and `2f + 1` the distal pad of
    /// finger `f`; shape set from the kind, taxels zero, pose identity.
    pub fn standard(index: usize) -> Self {
        let kind = if index.is_multiple_of(2) {
            PadKind::Proximal
        } else {
            PadKind::Distal
        };
        Self {
            pose: Pose::IDENTITY,
            kind: kind.as_u32(),
            finger: (index / 2) as u32,
            rows: kind.rows() as u32,
            cols: PAD_COLS as u32,
            taxels: [0; PAD_TAXELS],
        }
    }

    /// The used taxels (call after `validate`).
    pub fn used(&self) -> &[u16] {
        &self.taxels[..((self.rows * self.cols) as usize).min(PAD_TAXELS)]
    }
}

/// One frame of all six pads, sampled at the same instant.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, ZeroCopySend)]
#[type_name("glance::TactileFrame")]
pub struct TactileFrame {
    /// The common header: request tag, trial, attempt, stage stamps.
    pub header: Header,
    /// The six pads: proximal and distal of each finger.
    pub pads: [TactilePad; PADS],
}

impl TactileFrame {
    /// Gives every pad its place in the SDH2 layout ([`TactilePad::standard`]).
    pub fn set_standard_pads(&mut self) {
        for (i, pad) in self.pads.iter_mut().enumerate() {
            *pad = TactilePad::standard(i);
        }
    }
}

impl Payload for TactileFrame {
    const NAME: &'static str = "TactileFrame";
    payload_header!();

    fn validate(&self) -> Result<(), ValidationError> {
        let check = Checker::new(Self::NAME);
        self.header.validate(Self::NAME)?;
        for (i, pad) in self.pads.iter().enumerate() {
            pad.pose.validate(
                &check,
                Field::at("pads.pose.position", i),
                Field::at("pads.pose.orientation", i),
            )?;
            let kind: PadKind =
                check.enumeration(Field::at("pads.kind", i), "pad kind", pad.kind)?;
            if pad.finger as usize >= FINGERS {
                return Err(check.error(
                    Field::at("pads.finger", i),
                    Problem::OutOfRange {
                        value: f64::from(pad.finger),
                        min: 0.0,
                        max: (FINGERS - 1) as f64,
                    },
                ));
            }
            if pad.rows as usize != kind.rows() || pad.cols as usize != PAD_COLS {
                return Err(check.error(
                    Field::at("pads.rows", i),
                    Problem::Inconsistent(
                        "pad shape does not match its kind (6x14 proximal, 6x13 distal)",
                    ),
                ));
            }
            if let Some(&v) = pad.used().iter().find(|&&v| v > TAXEL_MAX) {
                return Err(check.error(
                    Field::at("pads.taxels", i),
                    Problem::OutOfRange {
                        value: f64::from(v),
                        min: 0.0,
                        max: f64::from(TAXEL_MAX),
                    },
                ));
            }
        }
        Ok(())
    }
}
