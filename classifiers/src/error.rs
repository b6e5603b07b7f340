//! The error type of the classifiers crate.

/// Errors from validating hyper-parameters or fitting a model.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A hyper-parameter out of its valid range.
    #[error("invalid parameter `{name}`: {message}")]
    InvalidParam {
        /// Parameter name.
        name: &'static str,
        /// What was expected.
        message: String,
    },
    /// Training data that cannot be fitted (empty, one class, wrong shape...).
    #[error("invalid training data: {0}")]
    InvalidData(String),
    /// Fitting failed numerically.
    #[error("fitting failed: {0}")]
    Fit(String),
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
