//! The simulator's build fingerprint for the walk library (`library::SIMULATOR_FINGERPRINT`):
//! a 64-bit FNV-1a hash over the sources a walk depends on (this crate's `src`, the estimator
//! core's `src`), the workspace's `Cargo.lock` (rapier's and nalgebra's versions) and the
//! target triple. A stored walk of another build is then stale, never served.

#[path = "fingerprint.rs"]
mod fingerprint;

fn main() {
    let here =
        std::path::PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let target = std::env::var("TARGET").unwrap_or_default();
    let h = fingerprint::fingerprint(
        &here,
        &["src", "../core/src", "../Cargo.lock"],
        target.as_bytes(),
    );
    println!("cargo:rustc-env=ZUPT_SIM_FINGERPRINT={h:016x}");
}
