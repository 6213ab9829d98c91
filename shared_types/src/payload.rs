//! What every payload type offers: its header, its validation, its layout version.

use core::fmt::Debug;

use bytemuck::Pod;
use iceoryx2::prelude::ZeroCopySend;

use crate::error::ValidationError;
use crate::header::Header;

/// Version of the payload layouts in this crate. Bump it whenever a field changes meaning or
/// place: peers built from another version then refuse to connect instead of misreading data.
pub const LAYOUT_VERSION: u32 = 12;

/// Service attribute key that carries [`LAYOUT_VERSION`] on every Glance service.
pub const LAYOUT_ATTRIBUTE: &str = "glance.layout_version";

/// A fixed-layout payload: plain old data with a header and a validity check.
pub trait Payload: Pod + ZeroCopySend + Debug + Send + 'static {
    /// Name used in errors, logs and metrics.
    const NAME: &'static str;

    /// The payload's header.
    fn header(&self) -> &Header;
    /// The payload's header, to stamp it.
    fn header_mut(&mut self) -> &mut Header;

    /// Rejects a payload that a well-behaved peer could not have sent: count over capacity,
    /// non-finite numbers, non-unit normals or quaternions, unknown enum values.
    fn validate(&self) -> Result<(), ValidationError>;
}

/// Implements the header accessors of [`Payload`] for a struct with a `header` field.
macro_rules! payload_header {
    () => {
        fn header(&self) -> &crate::header::Header {
            &self.header
        }

        fn header_mut(&mut self) -> &mut crate::header::Header {
            &mut self.header
        }
    };
}
