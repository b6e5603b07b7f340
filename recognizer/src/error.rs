//! The error type of the recognizer crate.

use std::path::PathBuf;

/// Errors of the recognizer: invalid parameters, recordings it cannot use,
/// model files it refuses, and failures of the stages below it.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter out of its valid range.
    #[error("invalid parameter `{name}`: {message}")]
    InvalidParam {
        /// Parameter name as the user spells it (e.g. `window`, `--reduce`).
        name: &'static str,
        /// What was expected.
        message: String,
    },
    /// A dataset directory that cannot be opened, one of its trials that
    /// cannot be read, or a dataset without trials. The recording crate's
    /// error is returned by `source()` and kept out of this text (printed
    /// once by a chain printer such as `anyhow`'s `{:#}`).
    #[error("{context}")]
    Dataset {
        /// What was being read (e.g. `cannot open dataset data/x`).
        context: String,
        /// The recording crate's error, when there is one.
        #[source]
        error: Option<dataset::Error>,
    },
    /// A recording that the pipeline cannot use (inconsistent lengths, no
    /// goals, non-finite samples...).
    #[error("trial `{trial}`: {message}")]
    BadRecording {
        /// Trial identifier.
        trial: String,
        /// What is wrong.
        message: String,
    },
    /// Not enough data to train or evaluate (e.g. no labelled instance).
    #[error("not enough data: {0}")]
    NotEnoughData(String),
    /// A model file that cannot be used: damaged, of another format or
    /// comanip version, or inconsistent.
    #[error("model file {path}: {message}")]
    ModelFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A model used on data it was not trained for (another goal count or
    /// sample rate).
    #[error("the model does not fit the data: {0}")]
    ModelMismatch(String),
    /// Fitting or validating a classifier failed.
    #[error(transparent)]
    Classifier(#[from] classifiers::Error),
    /// Dimensionality reduction failed (PCA/LDA).
    #[error("dimensionality reduction failed: {0}")]
    Reduction(String),
    /// A file that cannot be opened (the I/O error is the `source()`).
    #[error("cannot read {}", path.display())]
    CannotRead {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        error: std::io::Error,
    },
    /// A predictions file (`comanip score`) that cannot be used: the line
    /// and column, and what is wrong, in `message`.
    #[error("{}: {message}", path.display())]
    Predictions {
        /// The file.
        path: PathBuf,
        /// Where (`line N: column ...`) and what is wrong.
        message: String,
    },
    /// Predictions to score, but no test window to score them on.
    #[error(
        "no test windows were sampled from the {trials} test trial(s) (window {window} samples): \
         no instance has an action phase and a label"
    )]
    NoTestWindows {
        /// The test trials.
        trials: usize,
        /// The window length in samples.
        window: usize,
    },
    /// An I/O error on a file.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error (printed in the text, so not returned by
        /// `source()`: a cause is printed once).
        error: std::io::Error,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An invalid-parameter error.
    pub fn param(name: &'static str, message: impl Into<String>) -> Self {
        Error::InvalidParam {
            name,
            message: message.into(),
        }
    }

    /// A bad-recording error for `trial`.
    pub fn recording(trial: &str, message: impl Into<String>) -> Self {
        Error::BadRecording {
            trial: trial.to_string(),
            message: message.into(),
        }
    }
}
