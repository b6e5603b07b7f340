//! The error type of the agents crate.

/// Errors building a partner from its traits and configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A trait value outside its physical range.
    #[error("partner trait `{field}` = {value}: expected {expected}")]
    InvalidTrait {
        /// The field of [`crate::PartnerTraits`].
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// A goal configuration that does not fit the environment.
    #[error("goal configuration: {0}")]
    InvalidConfig(String),
}

impl Error {
    pub(crate) fn invalid_trait(field: &'static str, value: f64, expected: &'static str) -> Self {
        Error::InvalidTrait {
            field,
            value,
            expected,
        }
    }
}
