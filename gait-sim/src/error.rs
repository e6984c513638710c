//! The one error type of `zupt-gait-sim`.

use std::path::PathBuf;

/// Everything that can go wrong in the simulator.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A configuration value is out of range.
    #[error("invalid configuration: {field}: {message}")]
    Config {
        /// Key.
        field: String,
        /// What was wrong.
        message: String,
    },
    /// A configuration file could not be parsed; names file, line and key.
    #[error("{}:{line}: {field}: {message}", path.display())]
    Parse {
        /// File.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// Key.
        field: String,
        /// What was wrong.
        message: String,
    },
    /// A file of the walk library could not be written or its directory made.
    #[error("{}: {message}", path.display())]
    Io {
        /// File or directory.
        path: PathBuf,
        /// The system's message.
        message: String,
    },
    /// The physics did not do what the gait asked (e.g. the foot lost the ground).
    #[error("simulation failed: {0}")]
    Simulation(String),
}

/// `Result` with [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
