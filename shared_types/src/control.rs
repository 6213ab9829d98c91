//! `trial/control`: the supervisor tells every process which trial runs and in which phase.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::error::{Checker, Field, Problem, ValidationError};
use crate::header::Header;
use crate::payload::Payload;
use crate::text::{NAME_CAPACITY, decode_name};

checked_enum! {
    /// How the planner chooses the next grasp.
    pub enum Method {
        /// Bayesian optimisation with Expected Improvement.
        Bo = 1 => "bo",
        /// The paper's baseline: widely spread random pinches, the thumb near a camera point.
        Baseline = 2 => "baseline",
        /// BO's pre-exploration sampler (random antipodal pinches) for the whole budget.
        Antipodal = 3 => "antipodal",
        /// Active touch: pinches towards where the shape model is least known.
        ActiveTouch = 4 => "active_touch",
    }
}

checked_enum! {
    /// Where the trial is in its life.
    pub enum Phase {
        /// A trial starts.
        Start = 1 => "start",
        /// The trial is over.
        End = 2 => "end",
        /// The pipeline is stopping; processes finish their work and exit.
        Shutdown = 3 => "shutdown",
    }
}

/// Start, end or shutdown of one trial on one object.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, ZeroCopySend)]
#[type_name("glance::TrialControl")]
pub struct TrialControl {
    /// The common header: request tag, trial, attempt, stage stamps.
    pub header: Header,
    /// Object name, NUL-padded UTF-8.
    pub object: [u8; NAME_CAPACITY],
    /// The trial's RNG seed; every random draw derives from it.
    pub seed: u64,
    /// [`Method`] as an integer.
    pub method: u32,
    /// [`Phase`] as an integer.
    pub phase: u32,
    /// Number of attempts after which the trial stops (N_STOP).
    pub n_stop: u32,
    /// The trial also stops once it has found this many grasps with PFC above `goal_pfc`
    /// (0: no such goal), as the attempts-to-N-grasps study needs no attempt after its N-th.
    pub goal_grasps: u32,
    /// The PFC a grasp must exceed to count towards `goal_grasps`.
    pub goal_pfc: f64,
}

impl TrialControl {
    /// The object name (call after `validate`).
    pub fn object_name(&self) -> &str {
        decode_name(&self.object).unwrap_or("")
    }
}

impl Payload for TrialControl {
    const NAME: &'static str = "TrialControl";
    payload_header!();

    fn validate(&self) -> Result<(), ValidationError> {
        let check = Checker::new(Self::NAME);
        self.header.validate(Self::NAME)?;
        decode_name(&self.object).map_err(|_| {
            check.error(
                Field::new("object"),
                Problem::Inconsistent("object name is not UTF-8"),
            )
        })?;
        check.enumeration::<Method>(Field::new("method"), "method", self.method)?;
        check.enumeration::<Phase>(Field::new("phase"), "phase", self.phase)?;
        check.range(Field::new("goal_pfc"), self.goal_pfc, 0.0, 1.0)?;
        Ok(())
    }
}
