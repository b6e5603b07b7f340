//! The error type of the scenarios crate.

use std::path::PathBuf;

/// Where in a study file a problem is: 1-based line and column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    /// Line, from 1.
    pub line: usize,
    /// Column (characters), from 1.
    pub column: usize,
}

fn at(loc: &Option<Location>) -> String {
    match loc {
        Some(l) => format!(":{}:{}", l.line, l.column),
        None => String::new(),
    }
}

/// Errors of studies and study runs. Each displays as one line naming the
/// file, the key (dotted, e.g. `timing.max_duration`), the line and what was
/// expected.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A study file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A study file (or study text) is malformed or a value is out of range.
    #[error("{file}{}: {}{message}", at(.location), .key.as_ref().map(|k| format!("`{k}`: ")).unwrap_or_default())]
    Study {
        /// The file (or a description such as `<built-in icmi23.toml>`).
        file: String,
        /// Line and column of the offending key or value, when known.
        location: Option<Location>,
        /// The dotted key, when known.
        key: Option<String>,
        /// What is wrong and what was expected.
        message: String,
    },
    /// [`crate::Study::set_param`] got a name that is not a numeric study
    /// parameter.
    #[error("unknown study parameter `{name}`; valid names are: {}", .valid.join(", "))]
    UnknownParam {
        /// The name given.
        name: String,
        /// Every valid name.
        valid: Vec<String>,
    },
    /// A simulated trial failed.
    #[error("trial `{trial}`: {source}")]
    Trial {
        /// The trial id.
        trial: String,
        /// The simulator's error (names the time for an unstable run).
        #[source]
        source: sim::Error,
    },
    /// Writing the dataset failed.
    #[error(transparent)]
    Dataset(#[from] recording::Error),
    /// The worker threads could not be started.
    #[error("cannot start {jobs} worker threads: {message}")]
    Threads {
        /// Threads asked for.
        jobs: usize,
        /// The reason.
        message: String,
    },
    /// A run option is out of range (e.g. more trials asked than the study has).
    #[error("{0}")]
    Options(String),
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
