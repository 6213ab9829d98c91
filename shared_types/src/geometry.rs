//! Rigid poses as plain arrays, so payloads stay `Pod` and free of any math-library layout.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::error::{Checker, Field, ValidationError};

/// A position in metres and a unit quaternion `[x, y, z, w]`, in the world frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable, ZeroCopySend)]
#[type_name("glance::Pose")]
pub struct Pose {
    /// Position, metres.
    pub position: [f64; 3],
    /// Orientation as a unit quaternion (x, y, z, w).
    pub orientation: [f64; 4],
}

impl Pose {
    /// The identity pose at the origin.
    pub const IDENTITY: Pose = Pose {
        position: [0.0; 3],
        orientation: [0.0, 0.0, 0.0, 1.0],
    };

    /// Finite position and a unit quaternion.
    pub fn validate(
        &self,
        check: &Checker,
        position: Field,
        orientation: Field,
    ) -> Result<(), ValidationError> {
        check.finite(position, &self.position)?;
        check.unit(orientation, &self.orientation)
    }
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}
