//! The one error type of `zupt-core`.

use std::path::PathBuf;

/// Everything that can go wrong in `zupt-core`.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or parsed; names the file, the line (1-based) and the column or field.
    #[error("{}:{line}: {field}: {message}", path.display())]
    Parse {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// Column name or number, or configuration key.
        field: String,
        /// What was wrong.
        message: String,
    },
    /// An I/O error on a named file.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A configuration value is out of its allowed range.
    #[error("invalid configuration: {field}: {message}")]
    Config {
        /// The configuration key, dotted (`detector.threshold`).
        field: String,
        /// What was wrong.
        message: String,
    },
    /// A matrix factorisation failed (innovation covariance not positive definite).
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// An input sample is not finite or its time does not increase.
    #[error("invalid sample: {0}")]
    Sample(String),
    /// An input the reader refuses as a whole (no rows, not a text, lost samples it cannot
    /// fill); the message names the input and the fix.
    #[error("{0}")]
    Input(String),
}

impl From<String> for Error {
    fn from(message: String) -> Self {
        Error::Input(message)
    }
}

impl From<&str> for Error {
    fn from(message: &str) -> Self {
        Error::Input(message.to_string())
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
