//! The raw channels: each topic's payloads as their bytes, with what a reader needs to refuse
//! bytes of another layout.

use std::collections::BTreeMap;

use shared_types::{LAYOUT_VERSION, Payload};

/// The message encoding of a raw channel: the payload's `#[repr(C)]` bytes.
pub const ENCODING: &str = "glance-pod";

/// Channel metadata key: the payload's type name.
pub const PAYLOAD_KEY: &str = "payload";
/// Channel metadata key: `shared_types::LAYOUT_VERSION` of the writer.
pub const LAYOUT_KEY: &str = "layout_version";
/// Channel metadata key: the payload's size in bytes.
pub const SIZE_KEY: &str = "size";

/// The metadata of the raw channel of payload type `T`.
pub fn metadata<T: Payload>() -> BTreeMap<String, String> {
    BTreeMap::from([
        (PAYLOAD_KEY.to_owned(), T::NAME.to_owned()),
        (LAYOUT_KEY.to_owned(), LAYOUT_VERSION.to_string()),
        (SIZE_KEY.to_owned(), size_of::<T>().to_string()),
    ])
}

/// Why a raw channel's metadata does not describe payloads of type `T`, if it does not.
pub fn mismatch<T: Payload>(metadata: &BTreeMap<String, String>) -> Option<String> {
    let want = self::metadata::<T>();
    want.iter().find_map(|(key, value)| {
        let found = metadata.get(key).map_or("nothing", String::as_str);
        (found != value).then(|| {
            format!(
                "the channel's {key} is {found}, this build reads {value} ({})",
                T::NAME
            )
        })
    })
}
