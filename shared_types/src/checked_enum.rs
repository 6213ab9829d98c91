//! Enums carried as `u32` in payloads: a zeroed or foreign value decodes to an error, never UB.

/// Declares a `#[repr(u32)]` enum with `TryFrom<u32>`, `as_u32()` and a display name per value.
/// Values start at 1 so that a zero-initialised payload is rejected rather than misread.
macro_rules! checked_enum {
    ($(#[$meta:meta])* $vis:vis enum $name:ident { $($(#[$vmeta:meta])* $variant:ident = $value:literal => $label:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        #[repr(u32)]
        $vis enum $name {
            $($(#[$vmeta])* $variant = $value),+
        }

        impl $name {
            /// Every value, in declaration order.
            pub const ALL: &'static [Self] = &[$(Self::$variant),+];

            /// The integer carried in a payload.
            pub const fn as_u32(self) -> u32 {
                self as u32
            }

            /// The value whose [`label`](Self::label) is `label`.
            pub fn from_label(label: &str) -> Option<Self> {
                Self::ALL.iter().copied().find(|v| v.label() == label)
            }

            /// The lower-case name used in logs, configs and reports.
            pub const fn label(self) -> &'static str {
                match self {
                    $(Self::$variant => $label),+
                }
            }
        }

        impl TryFrom<u32> for $name {
            type Error = u32;

            fn try_from(raw: u32) -> Result<Self, u32> {
                match raw {
                    $($value => Ok(Self::$variant),)+
                    other => Err(other),
                }
            }
        }

        impl core::fmt::Display for $name {
            fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.write_str(self.label())
            }
        }

        // Configs and JSON records carry the label, so a record reads as it is written.
        impl serde::Serialize for $name {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.serialize_str(self.label())
            }
        }

        impl<'de> serde::Deserialize<'de> for $name {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let label = <std::borrow::Cow<'de, str>>::deserialize(d)?;
                Self::from_label(&label).ok_or_else(|| {
                    let known: Vec<String> =
                        Self::ALL.iter().map(|v| format!("\"{}\"", v.label())).collect();
                    serde::de::Error::custom(format!(
                        "unknown {} '{label}': use {}",
                        $crate::checked_enum::lowercase(stringify!($name)),
                        known.join(" or ")
                    ))
                })
            }
        }
    };
}

/// `ResultKind` -> "result kind": the type's name as words, for error messages.
pub(crate) fn lowercase(type_name: &str) -> String {
    let mut out = String::new();
    for (i, c) in type_name.chars().enumerate() {
        if c.is_uppercase() && i > 0 {
            out.push(' ');
        }
        out.extend(c.to_lowercase());
    }
    out
}
