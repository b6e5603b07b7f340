//! The error type of the fidelity crate.

/// Errors of the fidelity report. Each names the dataset or trial it is
/// about; the underlying error is either printed or returned by `source()`,
/// never both.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The dataset could not be opened or a trial could not be loaded (the
    /// message of the recording crate names the file and field).
    #[error(transparent)]
    Dataset(#[from] dataset::Error),
    /// A trial whose signals cannot be measured (inconsistent lengths,
    /// non-finite samples, no goals...).
    #[error("trial `{trial}`: {message}")]
    BadTrial {
        /// Trial identifier.
        trial: String,
        /// What is wrong.
        message: String,
    },
    /// A dataset without any trial.
    #[error("{0}: the dataset has no trials")]
    Empty(String),
    /// A definition parameter out of its valid range.
    #[error("invalid definition `{name}`: {message}")]
    InvalidParam {
        /// Field name of [`crate::Definitions`].
        name: &'static str,
        /// What was expected.
        message: String,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
