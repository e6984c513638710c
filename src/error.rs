//! The one error type of the `zupt` command-line tool.
//!
//! Every command returns [`Result`]; `main` prints the error after `zupt: error: ` and exits
//! with status 1. The messages name the file, line and field, or the flag, and the fix.

use std::path::PathBuf;

/// Everything a command can fail with.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The estimator, a reader or a configuration (`zupt-core`): names file, line and field.
    #[error(transparent)]
    Core(#[from] zupt_core::Error),
    /// The estimator failed on a named input.
    #[error("{}: {source}", path.display())]
    Estimator {
        /// The input.
        path: PathBuf,
        /// The estimator's error.
        source: zupt_core::Error,
    },
    /// The simulator or its configuration (`zupt-gait-sim`).
    #[error(transparent)]
    Sim(#[from] zupt_gait_sim::Error),
    /// A file or directory could not be read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// An output file exists and `--force` was not given.
    #[error("{}: exists; pass --force to overwrite it", path.display())]
    Exists {
        /// The file.
        path: PathBuf,
    },
    /// An output would replace one of the run's own input files (even with `--force`).
    #[error("{}: --output names a file this run reads; write the trajectory to another file", path.display())]
    OutputIsInput {
        /// The file.
        path: PathBuf,
    },
    /// A result could not be serialised (JSON).
    #[error("JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// A configuration could not be serialised (TOML).
    #[error("TOML: {0}")]
    Toml(#[from] toml::ser::Error),
    /// Standard output is closed or full.
    #[error("stdout: {0}")]
    Stdout(std::io::Error),
    /// `--strict` and the run had warnings.
    #[error("--strict: {0} warnings (above)")]
    Strict(usize),
    /// A flag, a value in a file, or a combination of them that the command refuses; the
    /// message names it and the fix.
    #[error("{0}")]
    Invalid(String),
}

impl From<String> for Error {
    fn from(message: String) -> Self {
        Error::Invalid(message)
    }
}

impl From<&str> for Error {
    fn from(message: &str) -> Self {
        Error::Invalid(message.to_string())
    }
}

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }
}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
