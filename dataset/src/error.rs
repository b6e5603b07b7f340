//! The error type of the dataset crate.

use std::path::PathBuf;

/// Errors reading, writing or importing recordings. Every variant names the
/// file and, where there is one, the line, column or field.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An I/O error on a file.
    #[error("{path}: {error}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The underlying error (printed in the text, so not returned by
        /// `source()`: a cause is printed once).
        error: std::io::Error,
    },
    /// A file whose content is not what was expected.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong, naming line/column/field where known.
        message: String,
    },
    /// Several trials of a batch import failed; each is listed.
    #[error("{} of {total} trials could not be imported:\n{}", .failures.len(), .failures.join("\n"))]
    Batch {
        /// Number of trials attempted.
        total: usize,
        /// One line per bad trial.
        failures: Vec<String>,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// A format error on `path`.
    pub fn format(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::Format {
            path: path.into(),
            message: message.into(),
        }
    }

    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            error: source,
        }
    }
}
