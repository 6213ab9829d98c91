//! `gpis/model`: a snapshot of the shape model that the planner can evaluate on its own.

use bytemuck::{Pod, Zeroable};
use iceoryx2::prelude::ZeroCopySend;

use crate::error::{Checker, Field, Problem, ValidationError};
use crate::header::Header;
use crate::payload::Payload;

/// Capacity of the model's support set.
pub const GPIS_CAPACITY: usize = 4096;

/// Most uncertain surface points a snapshot carries (for active touch).
pub const UNCERTAIN_CAPACITY: usize = 32;

/// Tolerance on the symmetry of the COM covariance.
const SYMMETRY_TOLERANCE: f64 = 1e-9;

/// Support points, weights and kernel radius of the GPIS, with its centre-of-mass estimate.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, ZeroCopySend)]
#[type_name("glance::GpisModel")]
pub struct GpisModel {
    /// The common header: request tag, trial, attempt, stage stamps.
    pub header: Header,
    /// Support points in use.
    pub count: u32,
    /// Padding (keeps the layout 8-byte aligned).
    pub _reserved: u32,
    /// Thin-plate kernel radius R, metres (the largest distance in the scene box).
    pub kernel_radius: f64,
    /// Centre of mass of the region of negative mean, metres.
    pub com_mean: [f64; 3],
    /// Its covariance, m^2, row-major and symmetric.
    pub com_cov: [[f64; 3]; 3],
    /// Scene box corners, metres.
    pub bounds_min: [f64; 3],
    /// The opposite corner.
    pub bounds_max: [f64; 3],
    /// Support points, metres (`count` used).
    pub points: [[f64; 3]; GPIS_CAPACITY],
    /// GP weights alpha = K^-1 (y - prior), one per support point.
    pub weights: [f64; GPIS_CAPACITY],
    /// Per support point: zero for an observation of the field's value (its basis function is
    /// k(|p - x|)), or the unit direction u of an observed derivative (its basis function is
    /// u . grad_x k(|p - x|) = 6 (R - r) u . (p - x)).
    pub directions: [[f64; 3]; GPIS_CAPACITY],
    /// Uncertain surface points in use.
    pub uncertain_count: u32,
    /// Padding (keeps the layout 8-byte aligned).
    pub _reserved2: u32,
    /// Where the surface is least known: points the model may well have on its surface
    /// (|mean| within two sd of 0) with the largest sd first, x, y, z (metres) and the sd.
    pub uncertain: [[f64; 4]; UNCERTAIN_CAPACITY],
    /// The support the object stands on, found in the camera cloud (or given): its unit
    /// normal (upwards) and offset d, a point p on it has normal . p = d. Meaningful when
    /// `support_known` is 1.
    pub support: [f64; 4],
    /// A camera point at most this high above the support is the support's, metres.
    pub support_inlier_m: f64,
    /// A contact at most this high above the support is a touch of the support, metres.
    pub support_contact_m: f64,
    /// 1 when the support is known.
    pub support_known: u32,
    /// Padding (keeps the layout 8-byte aligned).
    pub _reserved3: u32,
}

impl Payload for GpisModel {
    const NAME: &'static str = "GpisModel";
    payload_header!();

    fn validate(&self) -> Result<(), ValidationError> {
        let check = Checker::new(Self::NAME);
        self.header.validate(Self::NAME)?;
        let n = check.count(Field::new("count"), u64::from(self.count), GPIS_CAPACITY)?;
        check.range(
            Field::new("kernel_radius"),
            self.kernel_radius,
            f64::MIN_POSITIVE,
            f64::MAX,
        )?;
        check.finite(Field::new("com_mean"), &self.com_mean)?;
        for (r, row) in self.com_cov.iter().enumerate() {
            check.finite(Field::at("com_cov", r), row)?;
            for (c, &v) in row.iter().enumerate() {
                if (v - self.com_cov[c][r]).abs() > SYMMETRY_TOLERANCE * v.abs().max(1.0) {
                    return Err(check.error(
                        Field::at("com_cov", r),
                        Problem::Inconsistent("covariance is not symmetric"),
                    ));
                }
            }
            if row[r] < 0.0 {
                return Err(check.error(
                    Field::at("com_cov", r),
                    Problem::Inconsistent("negative variance on the diagonal"),
                ));
            }
        }
        check.finite(Field::new("bounds_min"), &self.bounds_min)?;
        check.finite(Field::new("bounds_max"), &self.bounds_max)?;
        if self
            .bounds_min
            .iter()
            .zip(&self.bounds_max)
            .any(|(lo, hi)| lo > hi)
        {
            return Err(check.error(
                Field::new("bounds_min"),
                Problem::Inconsistent("bounds_min exceeds bounds_max"),
            ));
        }
        for (i, p) in self.points[..n].iter().enumerate() {
            check.finite(Field::at("points", i), p)?;
        }
        check.finite(Field::new("weights"), &self.weights[..n])?;
        for (i, u) in self.directions[..n].iter().enumerate() {
            if *u != [0.0; 3] {
                check.unit(Field::at("directions", i), u)?;
            }
        }
        let u = check.count(
            Field::new("uncertain_count"),
            u64::from(self.uncertain_count),
            UNCERTAIN_CAPACITY,
        )?;
        if check.flag(Field::new("support_known"), self.support_known)? {
            check.unit(Field::new("support"), &self.support[..3])?;
            check.finite(Field::new("support"), &self.support[3..])?;
            check.range(
                Field::new("support_inlier_m"),
                self.support_inlier_m,
                0.0,
                f64::MAX,
            )?;
            check.range(
                Field::new("support_contact_m"),
                self.support_contact_m,
                0.0,
                f64::MAX,
            )?;
        }
        for (i, p) in self.uncertain[..u].iter().enumerate() {
            check.finite(Field::at("uncertain", i), p)?;
            if p[3] < 0.0 {
                return Err(check.error(
                    Field::at("uncertain", i),
                    Problem::Inconsistent("negative standard deviation"),
                ));
            }
        }
        Ok(())
    }
}
