//! Validation errors that name the payload, the field and what is wrong with it.

use core::fmt;

/// A field of a payload, with the element index where the field is an array.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Field {
    /// The field's name.
    pub name: &'static str,
    /// The element, for an array field.
    pub index: Option<usize>,
}

impl Field {
    /// A scalar field.
    pub const fn new(name: &'static str) -> Self {
        Self { name, index: None }
    }

    /// Element `index` of an array field.
    pub const fn at(name: &'static str, index: usize) -> Self {
        Self {
            name,
            index: Some(index),
        }
    }
}

impl fmt::Display for Field {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.index {
            Some(i) => write!(f, "{}[{}]", self.name, i),
            None => f.write_str(self.name),
        }
    }
}

/// What is wrong with a field.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Problem {
    /// A count above the payload's capacity.
    #[error("count {count} exceeds the capacity {capacity}")]
    CountOverCapacity {
        /// The count carried.
        count: u64,
        /// The capacity of the array it counts.
        capacity: u64,
    },
    /// A NaN or an infinity.
    #[error("value {0} is not a finite number")]
    NotFinite(f64),
    /// A vector that should have length 1.
    #[error("vector has norm {norm}, expected a unit vector (tolerance {tolerance})")]
    NotUnit {
        /// Its length.
        norm: f64,
        /// How far from 1 is accepted.
        tolerance: f64,
    },
    /// An integer that names no value of its enum.
    #[error("{value} is not a known {kind}")]
    UnknownEnum {
        /// The enum, in words.
        kind: &'static str,
        /// The integer carried.
        value: u64,
    },
    /// A number outside its range.
    #[error("value {value} is outside [{min}, {max}]")]
    OutOfRange {
        /// The number.
        value: f64,
        /// The smallest accepted.
        min: f64,
        /// The largest accepted.
        max: f64,
    },
    /// Fields that contradict each other.
    #[error("{0}")]
    Inconsistent(&'static str),
}

/// A payload that failed validation: which payload, which field, and why.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid {payload}: {field}: {problem}")]
pub struct ValidationError {
    /// The payload type.
    pub payload: &'static str,
    /// The field.
    pub field: Field,
    /// What is wrong with it.
    pub problem: Problem,
}

/// Field checks for one payload type; each returns an error naming the payload and field.
#[derive(Debug, Clone, Copy)]
pub struct Checker {
    payload: &'static str,
}

/// Tolerance on the norm of unit vectors and quaternions (payloads carry f32 and f64 data).
pub const UNIT_TOLERANCE: f64 = 1e-4;

impl Checker {
    /// A checker of `payload`'s fields.
    pub const fn new(payload: &'static str) -> Self {
        Self { payload }
    }

    /// An error for `field` with `problem`.
    pub fn error(&self, field: Field, problem: Problem) -> ValidationError {
        ValidationError {
            payload: self.payload,
            field,
            problem,
        }
    }

    /// `count` within `capacity`; returns it as an index bound.
    pub fn count(
        &self,
        field: Field,
        count: u64,
        capacity: usize,
    ) -> Result<usize, ValidationError> {
        if count > capacity as u64 {
            return Err(self.error(
                field,
                Problem::CountOverCapacity {
                    count,
                    capacity: capacity as u64,
                },
            ));
        }
        Ok(count as usize)
    }

    /// Every value finite.
    pub fn finite(&self, field: Field, values: &[f64]) -> Result<(), ValidationError> {
        match values.iter().find(|v| !v.is_finite()) {
            Some(&v) => Err(self.error(field, Problem::NotFinite(v))),
            None => Ok(()),
        }
    }

    /// Every value finite (single precision).
    pub fn finite_f32(&self, field: Field, values: &[f32]) -> Result<(), ValidationError> {
        match values.iter().find(|v| !v.is_finite()) {
            Some(&v) => Err(self.error(field, Problem::NotFinite(f64::from(v)))),
            None => Ok(()),
        }
    }

    /// Finite components whose Euclidean norm is 1 within [`UNIT_TOLERANCE`].
    pub fn unit(&self, field: Field, values: &[f64]) -> Result<(), ValidationError> {
        self.finite(field, values)?;
        let norm = values.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > UNIT_TOLERANCE {
            return Err(self.error(
                field,
                Problem::NotUnit {
                    norm,
                    tolerance: UNIT_TOLERANCE,
                },
            ));
        }
        Ok(())
    }

    /// `value` within `[min, max]`.
    pub fn range(
        &self,
        field: Field,
        value: f64,
        min: f64,
        max: f64,
    ) -> Result<(), ValidationError> {
        self.finite(field, &[value])?;
        if value < min || value > max {
            return Err(self.error(field, Problem::OutOfRange { value, min, max }));
        }
        Ok(())
    }

    /// Decodes a checked integer into its enum, or names the unknown value.
    pub fn enumeration<E: TryFrom<u32>>(
        &self,
        field: Field,
        kind: &'static str,
        raw: u32,
    ) -> Result<E, ValidationError> {
        E::try_from(raw).map_err(|_| {
            self.error(
                field,
                Problem::UnknownEnum {
                    kind,
                    value: u64::from(raw),
                },
            )
        })
    }

    /// A 0/1 flag stored as an integer.
    pub fn flag(&self, field: Field, raw: u32) -> Result<bool, ValidationError> {
        match raw {
            0 => Ok(false),
            1 => Ok(true),
            v => Err(self.error(
                field,
                Problem::UnknownEnum {
                    kind: "flag (0 or 1)",
                    value: u64::from(v),
                },
            )),
        }
    }
}
