//! Which attitude rotates each sample's specific force (`force_attitude`, docs/DESIGN.md
//! "The default estimate"), on a simulated walk whose truth is exact.
//!
//! The gyro sample turns the attitude over the sample interval while the accelerometer sample
//! stands for all of it, so OpenShoe's end attitude leads the force by half a sample: an error
//! ½ Ts (ω × f) per sample that keeps its sign stride after stride and builds a height drift.
//! For a sensor that averages over each interval (as a decimation filter does) the
//! mid-interval attitude is the consistent one.

mod common;
use common::{success, success_json, temp_dir, zupt};
use std::path::Path;

/// Vertical end error against the truth (m) of `zupt run --stance truth` on `dir`, with the
/// extra flags `args`.
fn vertical(dir: &Path, args: &[&str]) -> f64 {
    let out = zupt()
        .args(["run", "--summary-json", "--stance", "truth", "--input"])
        .arg(dir)
        .args(args)
        .output()
        .unwrap();
    success_json(&out)["end_error_to_truth_vertical_m"]
        .as_f64()
        .unwrap()
}

/// A noise-free sensor averaging over each 5 ms sample (200 Hz from an 8 kHz internal rate),
/// eight straight strides, the true stance: the default's midpoint rule ends within a quarter
/// of the end rule's height error (2 mm against 43 mm when written), and the end rule's error
/// is the half-sample lead's size, centimetres, not round-off.
#[test]
fn the_mid_interval_attitude_removes_the_half_sample_lead() {
    let dir = temp_dir("force-attitude");
    let imu = dir.join("averaging.toml");
    std::fs::write(
        &imu,
        "preset = \"ideal\"\ninternal_rate_hz = 8000.0\ndecimation = \"average\"\n",
    )
    .unwrap();
    let walk = dir.join("walk");
    let out = zupt()
        .args(["simulate", "--scenario", "straight", "--strides", "8"])
        .args(["--rate", "200", "--imu"])
        .arg(&imu)
        .arg("--out")
        .arg(&walk)
        .output()
        .unwrap();
    success(&out);
    let end = dir.join("end.toml");
    std::fs::write(&end, "force_attitude = \"end\"\n").unwrap();
    let midpoint = vertical(&walk, &[]);
    let end_rule = vertical(&walk, &["--config", end.to_str().unwrap()]);
    assert!(end_rule > 0.01, "end rule: {end_rule} m");
    assert!(
        midpoint < 0.25 * end_rule,
        "midpoint {midpoint} m against the end rule's {end_rule} m"
    );
}
