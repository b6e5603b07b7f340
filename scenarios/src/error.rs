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
    /// A study file could not be read. (Sources stay out of the text of
    /// this type and are returned by `source()`; a wrapped error that
    /// already prints its cause has no `source()`: every cause is printed
    /// once by `{:#}`.)
    #[error("cannot read {path}")]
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
    #[error("{}", unknown_param_message(.name, .valid))]
    UnknownParam {
        /// The name given.
        name: String,
        /// Every valid name.
        valid: Vec<String>,
    },
    /// A simulated trial failed. Printed once, as the simulator's message
    /// (which names the trial; the id is added when it does not).
    #[error("{}", trial_message(.trial, .error))]
    Trial {
        /// The trial id.
        trial: String,
        /// The simulator's error (names the time for an unstable run).
        error: sim::Error,
    },
    /// Writing the dataset failed.
    #[error(transparent)]
    Dataset(#[from] dataset::Error),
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
    /// A command-line option whose value the study refused (`--seed`,
    /// `--set NAME=VALUE`): the option here, the study's error as `source()`.
    #[error("{option}")]
    OptionValue {
        /// The option as given (e.g. ``--set `noise.x=1` ``).
        option: String,
        /// The study's error.
        #[source]
        source: Box<Error>,
    },
}

impl Error {
    /// The study refused the value of command-line option `option`.
    pub fn option(option: impl Into<String>, source: Error) -> Self {
        Error::OptionValue {
            option: option.into(),
            source: Box::new(source),
        }
    }
}

/// The simulator's message, prefixed with the trial when it does not name it.
fn trial_message(trial: &str, error: &sim::Error) -> String {
    let text = error.to_string();
    if text.contains(&format!("trial `{trial}`")) {
        text
    } else {
        format!("trial `{trial}`: {text}")
    }
}

/// How many of the nearest valid names an unknown parameter lists.
const NEAREST: usize = 4;

/// The unknown-parameter message: the nearest valid names (by Jaro-Winkler
/// similarity, `strsim`) and the sections, not all the names on one line.
fn unknown_param_message(name: &str, valid: &[String]) -> String {
    let mut scored: Vec<(f64, &String)> = valid
        .iter()
        .map(|v| (strsim::jaro_winkler(name, v), v))
        .collect();
    scored.sort_by(|a, b| b.0.total_cmp(&a.0).then_with(|| a.1.cmp(b.1)));
    let near: Vec<String> = scored
        .iter()
        .take(NEAREST)
        .map(|(_, v)| format!("`{v}`"))
        .collect();
    let mut sections: Vec<&str> = valid
        .iter()
        .map(|v| v.split(['.', '[']).next().unwrap_or(v))
        .collect();
    sections.dedup();
    sections.sort_unstable();
    sections.dedup();
    format!(
        "unknown study parameter `{name}`\n  nearest valid names: {}\n  \
         (a name is the dotted path of a number in the study file, e.g. `noise.mocap_sigma`; \
         {} names in the sections {})",
        near.join(", "),
        valid.len(),
        sections.join(", ")
    )
}

/// `Result` with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
