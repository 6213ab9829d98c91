//! `camera/cloud`: the depth camera's points of the near side of the object.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::error::{Checker, Field, ValidationError};
use crate::geometry::Pose;
use crate::header::Header;
use crate::payload::Payload;

/// Capacity of a point cloud: a 160 x 120 depth image whole, with room to spare.
pub const CLOUD_CAPACITY: usize = 20480;

/// Up to [`CLOUD_CAPACITY`] points in the world frame (metres) and the camera pose.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, ZeroCopySend)]
#[type_name("glance::PointCloud")]
pub struct PointCloud {
    /// The common header: request tag, trial, attempt, stage stamps.
    pub header: Header,
    /// The camera's pose, world frame.
    pub camera_pose: Pose,
    /// Points in use.
    pub count: u32,
    /// Padding (keeps the layout 8-byte aligned).
    pub _reserved: u32,
    /// Points, world frame, metres (`count` used).
    pub points: [[f32; 3]; CLOUD_CAPACITY],
}

impl PointCloud {
    /// The valid points (call after `validate`; a corrupt count is clamped).
    pub fn points(&self) -> &[[f32; 3]] {
        &self.points[..(self.count as usize).min(CLOUD_CAPACITY)]
    }

    /// Bytes of the payload up to and including the last valid point: what a copying
    /// transport has to move.
    pub fn used_len(&self) -> usize {
        core::mem::offset_of!(PointCloud, points) + core::mem::size_of_val(self.points())
    }
}

impl Payload for PointCloud {
    const NAME: &'static str = "PointCloud";
    payload_header!();

    fn validate(&self) -> Result<(), ValidationError> {
        let check = Checker::new(Self::NAME);
        self.header.validate(Self::NAME)?;
        self.camera_pose.validate(
            &check,
            Field::new("camera_pose.position"),
            Field::new("camera_pose.orientation"),
        )?;
        let n = check.count(Field::new("count"), u64::from(self.count), CLOUD_CAPACITY)?;
        // Every coordinate in one pass without early exit, which the compiler vectorises: a
        // float is not finite when all its exponent bits are set. The point-by-point pass below
        // only runs to name a bad point.
        const EXPONENT: u32 = 0x7f80_0000;
        let words: &[u32] = bytemuck::cast_slice(&self.points[..n]);
        let finite = words
            .iter()
            .fold(0u32, |bad, &w| bad | u32::from(w & EXPONENT == EXPONENT))
            == 0;
        if finite {
            return Ok(());
        }
        for (i, p) in self.points[..n].iter().enumerate() {
            check.finite_f32(Field::at("points", i), p)?;
        }
        Ok(())
    }
}
