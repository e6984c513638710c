//! Helpers shared by the integration tests that run the `zupt` binary.
// Each test crate includes this module and uses only some of it.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// The `zupt` binary of this build.
pub fn zupt() -> Command {
    Command::new(env!("CARGO_BIN_EXE_zupt"))
}

/// A fresh directory for one test under the system's temporary directory.
pub fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("zupt-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
