//! The `stairs` scenario of `zupt simulate` against `--height-hold`: the simulated foot
//! climbs the steps it is given, `level` (one floor) flattens them, and `auto` climbs them
//! with the filter while holding the floor between them.

mod common;
use common::{temp_dir, zupt};
use std::path::Path;

fn simulate(dir: &Path, imu: &str, riser: &str, steps: &str) {
    let out = zupt()
        .args([
            "simulate",
            "--scenario",
            "stairs",
            "--imu",
            imu,
            "--riser",
            riser,
        ])
        .args(["--steps", steps, "--out"])
        .arg(dir)
        .output()
        .unwrap();
    common::success(&out);
}

/// Vertical end error against the truth (m) of `zupt run --height-hold MODE` on `dir`.
fn vertical(dir: &Path, mode: &str) -> f64 {
    let out = zupt()
        .args(["run", "--summary-json", "--height-hold", mode, "--input"])
        .arg(dir)
        .output()
        .unwrap();
    common::success_json(&out)["end_error_to_truth_vertical_m"]
        .as_f64()
        .unwrap()
}

/// The climb of the truth's last checkpoint over its first (m, up).
fn climb(dir: &Path) -> f64 {
    let text = std::fs::read_to_string(dir.join("checkpoints.csv")).unwrap();
    let d: Vec<f64> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    d[0] - d[d.len() - 1]
}

/// Physics: a foot that steps onto blocks of `riser` per step ends `steps × riser` above its
/// start. The filter's own vertical channel (`off`) follows it; `level` pulls every stance to
/// the first one's height, so its error is the whole climb; `auto` holds only stances closer
/// than a step and follows the climb as `off` does.
#[test]
fn auto_climbs_stairs_and_level_flattens_them() {
    for (imu, riser, steps, tol) in [
        ("ideal", 0.17, 10, 0.05),
        ("bmi085", 0.17, 10, 0.8),
        ("ideal", 0.2, 3, 0.05),
    ] {
        let dir = temp_dir(&format!("stairs-{imu}-{steps}"));
        simulate(&dir, imu, &riser.to_string(), &steps.to_string());
        let h = riser * steps as f64;
        assert!(
            (climb(&dir) - h).abs() < 0.01,
            "{imu}: climb {} m",
            climb(&dir)
        );
        let (off, auto, level) = (
            vertical(&dir, "off"),
            vertical(&dir, "auto"),
            vertical(&dir, "level"),
        );
        eprintln!("{imu} {riser}×{steps}: off {off:.3} auto {auto:.3} level {level:.3} m");
        assert!(off < tol && auto < tol, "{imu}: off {off}, auto {auto}");
        assert!(
            auto <= off + 0.02,
            "{imu}: auto {auto} worse than off {off}"
        );
        assert!(
            (level - h).abs() < 0.1 * h,
            "{imu}: level {level} against the climb {h}"
        );
    }
}
