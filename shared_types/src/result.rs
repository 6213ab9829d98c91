//! `trial/result`: one record per grasp attempt, and a summary at the end of the trial.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::contacts::FingerContact;
use crate::error::{Checker, Field, ValidationError};
use crate::header::Header;
use crate::hold::{CarryRating, HoldSteps};
use crate::payload::Payload;
use crate::{FINGERS, Method};

/// Dimension of the grasp query of the SDH2 hand.
pub const QUERY_DIM: usize = 12;

checked_enum! {
    /// Which of the two records a [`TrialResult`] is.
    pub enum ResultKind {
        /// A scored grasp attempt.
        Attempt = 1 => "attempt",
        /// The trial's summary.
        Summary = 2 => "summary",
        /// A lift and shake test of one of the trial's best grasps.
        Hold = 3 => "hold",
        /// An attempt the hand never answered (the driver died or hung): not a refusal, so
        /// the search does not learn from it.
        NoAnswer = 4 => "no-answer",
        /// A trial that could not go on (the supervisor writes it from a `trial/fault`).
        Failed = 5 => "failed",
    }
}

/// PFC above which a grasp counts as stable (the paper's 0.5): what `stable_grasps` counts.
pub const STABLE_PFC: f64 = 0.5;

/// An attempt's query, contacts, PFC and target value, or the trial summary.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, ZeroCopySend)]
#[type_name("glance::TrialResult")]
pub struct TrialResult {
    /// The common header: request tag, trial, attempt, stage stamps.
    pub header: Header,
    /// [`ResultKind`] as an integer.
    pub kind: u32,
    /// [`Method`] as an integer.
    pub method: u32,
    /// The grasp query of the attempt (or of the tested grasp).
    pub query: [f64; QUERY_DIM],
    /// The contacts the attempt ended on.
    pub contacts: [FingerContact; FINGERS],
    /// Probability of force closure of this attempt (attempt) or the best one (summary).
    pub pfc: f64,
    /// Target value y = lambda * PFC - sum f_IS^2 of this attempt, or the best one.
    pub y: f64,
    /// Stable grasps (PFC > [`STABLE_PFC`]) so far.
    pub stable_grasps: u32,
    /// Attempts made so far.
    pub attempts: u32,
    /// Hold records: 1 (tested). Summary: grasps tested with lift and shake.
    pub hold_tests: u32,
    /// Hold records: 1 when the object stayed in the hand. Summary: how many passed.
    pub lift_passed: u32,
    /// Hold records: 1 when the object was still held after the shake. Summary: how many passed.
    pub shake_passed: u32,
    /// Hold records: 1 when the grasp was drawn at random from the trial's attempts (to see
    /// how PFC predicts holding), 0 when it is one of the best stable grasps.
    pub hold_sampled: u32,
    /// Hold records: how far the object moved in the hand during lift and shake, metres.
    pub lift_displacement: f64,
    /// Hold records: how far the object moved in the hand during the shake, metres.
    pub shake_displacement: f64,
    /// Hold records: what the fingers did to the object in the squeeze, lift and shake.
    pub hold: HoldSteps,
    /// Hold records: whether the grasp carries the object's weight (zeros: not rated).
    pub carry: CarryRating,
}

impl Payload for TrialResult {
    const NAME: &'static str = "TrialResult";
    payload_header!();

    fn validate(&self) -> Result<(), ValidationError> {
        let check = Checker::new(Self::NAME);
        self.header.validate(Self::NAME)?;
        check.enumeration::<ResultKind>(Field::new("kind"), "result kind", self.kind)?;
        check.enumeration::<Method>(Field::new("method"), "method", self.method)?;
        check.finite(Field::new("query"), &self.query)?;
        check.flag(Field::new("hold_sampled"), self.hold_sampled)?;
        for (i, c) in self.contacts.iter().enumerate() {
            c.validate(&check, i)?;
        }
        check.range(Field::new("pfc"), self.pfc, 0.0, 1.0)?;
        for (name, v) in [
            ("lift_displacement", self.lift_displacement),
            ("shake_displacement", self.shake_displacement),
        ] {
            check.range(Field::new(name), v, 0.0, f64::MAX)?;
        }
        self.hold.validate(&check)?;
        self.carry.validate(&check)?;
        check.finite(Field::new("y"), &[self.y])
    }
}
