//! The instance prefix: two pipelines (or two tests) with different instances never see each
//! other's services or nodes.

use iceoryx2::config::Config;
use iceoryx2::prelude::{FileName, SemanticString};

use crate::env;
use crate::error::RuntimeError;

/// Name of the instance when neither the config nor the environment gives one.
pub const DEFAULT_INSTANCE: &str = "glance";
const MAX_LEN: usize = 48;

/// A validated instance name and the iceoryx2 config that isolates it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Instance {
    name: String,
}

impl Instance {
    /// Checks that `name` is 1-48 characters of `[A-Za-z0-9_-]`, safe in a file name.
    pub fn new(name: &str) -> Result<Self, RuntimeError> {
        let why = if name.is_empty() {
            Some("it is empty")
        } else if name.len() > MAX_LEN {
            Some("it is longer than 48 characters")
        } else if !name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            Some("only letters, digits, '_' and '-' are allowed")
        } else {
            None
        };
        match why {
            Some(why) => Err(RuntimeError::InvalidInstance {
                name: name.to_owned(),
                why,
            }),
            None => Ok(Self {
                name: name.to_owned(),
            }),
        }
    }

    /// The instance named by `GLANCE_INSTANCE`, or [`DEFAULT_INSTANCE`].
    pub fn from_env() -> Result<Self, RuntimeError> {
        match std::env::var(env::INSTANCE) {
            Ok(name) => Self::new(&name),
            Err(_) => Self::new(DEFAULT_INSTANCE),
        }
    }

    /// The instance's name (the shared-memory prefix).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The iceoryx2 config whose global prefix is this instance: every shared-memory file,
    /// service and node record of the pipeline carries it.
    pub fn iceoryx_config(&self) -> Config {
        let mut config = Config::default();
        let prefix = format!("glance_{}_", self.name);
        config.global.prefix = FileName::new(prefix.as_bytes())
            .expect("an instance name of [A-Za-z0-9_-] is a valid file name");
        config
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accepts_plain_names_and_refuses_others() {
        assert!(Instance::new("test-42_a").is_ok());
        for bad in ["", "a/b", "with space", &"x".repeat(49)] {
            assert!(Instance::new(bad).is_err(), "{bad:?} should be refused");
        }
    }

    #[test]
    fn prefix_differs_per_instance() {
        let a = Instance::new("a").unwrap().iceoryx_config();
        let b = Instance::new("b").unwrap().iceoryx_config();
        assert_ne!(a.global.prefix, b.global.prefix);
    }
}
