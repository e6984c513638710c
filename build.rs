//! The Monte Carlo's build fingerprint (`montecarlo::BUILD_FINGERPRINT`): a 64-bit FNV-1a hash
//! over every source a trial's result depends on (the CLI's `src`, the estimator core's and the
//! simulator's `src`) and `Cargo.lock`. `--resume` and `zupt merge` refuse trials of another
//! build. The target triple is left out: walks and estimates are the same bits on every
//! platform (`tests/cross_platform.rs`), so shards of one source tree merge across machines.

#[path = "gait-sim/fingerprint.rs"]
mod fingerprint;

fn main() {
    let here =
        std::path::PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let h = fingerprint::fingerprint(
        &here,
        &["src", "core/src", "gait-sim/src", "Cargo.lock"],
        &[],
    );
    println!("cargo:rustc-env=ZUPT_BUILD_FINGERPRINT={h:016x}");
}
