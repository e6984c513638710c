//! The `zupt` command-line tool as a library: each subcommand is a module, so that the
//! workspace's integration tests in `tests/` can call them directly.

#![forbid(unsafe_code)]

pub mod checkpoints;
pub mod engine;
pub mod error;
pub mod filter_noise;
pub mod gait_validation;
pub mod montecarlo;
pub mod observability_cmd;
pub mod outdir;
pub mod pipeline;
pub mod plot;
pub mod run;
pub mod seed;
pub mod simulate;
pub mod stdout;
pub mod trajectory;
pub mod tune;
