//! The error type of the experiments crate.

use std::path::PathBuf;

/// Errors of the experiments: I/O on an output or reference file, a figure
/// that could not be drawn, a malformed reference file, or a failing stage
/// of the simulator or recognizer (named).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// An I/O error on a file or folder, or a file whose content is not what
    /// was expected: the dataset crate's error, whose text names the path
    /// and prints the cause once (one error type for files in the workspace,
    /// not a copy of its variants here).
    #[error(transparent)]
    File(#[from] dataset::Error),
    /// A figure could not be drawn.
    #[error("figure {path}: {message}")]
    Plot {
        /// The figure file.
        path: PathBuf,
        /// What the plotting backend reported.
        message: String,
    },
    /// A stage of the experiment failed (simulation, training, evaluation),
    /// with the stage and the cell named.
    #[error("{stage}: {message}")]
    Stage {
        /// What was being done, e.g. `train adaboost fs1 w60 lda`.
        stage: String,
        /// The underlying error's message.
        message: String,
    },
    /// A bad argument (unknown parameter name, empty value list, ...).
    #[error("{0}")]
    Invalid(String),
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::File(dataset::Error::io(path, source))
    }

    /// A format error on `path`: its content is not what was expected.
    pub fn format(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Error::File(dataset::Error::format(path, message))
    }

    /// A failing stage.
    pub fn stage(stage: impl Into<String>, message: impl std::fmt::Display) -> Self {
        Error::Stage {
            stage: stage.into(),
            message: message.to_string(),
        }
    }
}
