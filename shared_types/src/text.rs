//! Short names (object names) stored as NUL-padded UTF-8 in a fixed array.

/// Capacity of a name field in bytes.
pub const NAME_CAPACITY: usize = 64;

/// A name did not fit or was not UTF-8.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum NameError {
    /// Longer than the payload's name field.
    #[error("name is {len} bytes long, the limit is {NAME_CAPACITY}")]
    TooLong {
        /// Its length in bytes.
        len: usize,
    },
    /// Bytes that are not UTF-8.
    #[error("name bytes are not valid UTF-8")]
    NotUtf8,
}

/// Encodes `name` into a NUL-padded array.
pub fn encode_name(name: &str) -> Result<[u8; NAME_CAPACITY], NameError> {
    let bytes = name.as_bytes();
    if bytes.len() > NAME_CAPACITY {
        return Err(NameError::TooLong { len: bytes.len() });
    }
    let mut out = [0u8; NAME_CAPACITY];
    out[..bytes.len()].copy_from_slice(bytes);
    Ok(out)
}

/// Decodes a NUL-padded array written by [`encode_name`].
pub fn decode_name(raw: &[u8; NAME_CAPACITY]) -> Result<&str, NameError> {
    let len = raw.iter().position(|&b| b == 0).unwrap_or(NAME_CAPACITY);
    core::str::from_utf8(&raw[..len]).map_err(|_| NameError::NotUtf8)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_rejects() {
        let raw = encode_name("chips_can").unwrap();
        assert_eq!(decode_name(&raw).unwrap(), "chips_can");
        assert_eq!(
            encode_name(&"x".repeat(65)),
            Err(NameError::TooLong { len: 65 })
        );
        let mut bad = [0u8; NAME_CAPACITY];
        bad[0] = 0xff;
        assert_eq!(decode_name(&bad), Err(NameError::NotUtf8));
    }
}
