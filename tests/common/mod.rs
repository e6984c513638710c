//! Helpers shared by the integration tests that run the `zupt` binary.
// Each test crate includes this module and uses only some of it.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The `zupt` binary of this build.
pub fn zupt() -> Command {
    Command::new(env!("CARGO_BIN_EXE_zupt"))
}

/// The build machine's FMU library as `cargo xtask fmu` ships it in the FMUs (built by
/// `cargo xtask native-lib`, a no-op after `cargo xtask fmu`): what the host tests load.
pub fn fmu_library() -> PathBuf {
    static BUILT: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    BUILT
        .get_or_init(|| {
            let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
            let out = Command::new(env!("CARGO"))
                .args(["xtask", "native-lib"])
                .current_dir(&root)
                .stderr(std::process::Stdio::inherit())
                .output()
                .expect("cargo xtask native-lib");
            assert!(out.status.success(), "cargo xtask native-lib failed");
            let path = String::from_utf8(out.stdout).expect("a path");
            PathBuf::from(path.trim())
        })
        .clone()
}

/// A fresh directory for one test under the system's temporary directory, removed when the
/// test passes. A failing test (one that panics) keeps it, and says where, so that its files
/// can be read.
pub fn temp_dir(name: &str) -> TempDir {
    let dir = std::env::temp_dir().join(format!("zupt-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    TempDir(dir)
}

/// `name` in cargo's scratch directory for integration tests (`target/tmp`), emptied: for
/// what a whole test binary shares from a static (never dropped, so a directory under the
/// system's temporary directory would outlive every run). One run's files stay there for
/// reading; the next run's replace them.
pub fn cargo_scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A test's scratch directory: see [`temp_dir`].
pub struct TempDir(PathBuf);

impl std::ops::Deref for TempDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for TempDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<std::ffi::OsStr> for TempDir {
    fn as_ref(&self) -> &std::ffi::OsStr {
        self.0.as_os_str()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        if std::thread::panicking() {
            eprintln!("kept the failing test's files in {}", self.0.display());
        } else {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }
}

/// Assert that a run succeeded, with its stderr in the message if it did not.
pub fn success(out: &std::process::Output) {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The JSON on the standard output of a run that must succeed.
pub fn success_json(out: &std::process::Output) -> serde_json::Value {
    success(out);
    serde_json::from_slice(&out.stdout).unwrap()
}

/// x-io's six fields of a sample, in their order and units: gyroscope x, y, z (°/s), then
/// accelerometer x, y, z (g).
pub fn xio_fields(x: &zupt_core::ImuSample) -> String {
    let g = zupt_core::io::STANDARD_GRAVITY;
    let (f, w) = (x.acc_m_s2, x.gyro_rad_s);
    format!(
        "{},{},{},{},{},{}",
        w.x.to_degrees(),
        w.y.to_degrees(),
        w.z.to_degrees(),
        f.x / g,
        f.y / g,
        f.z / g
    )
}
