//! Every TOML file in `examples/` that the docs tell users to pass is valid: an IMU model
//! (`zupt simulate|montecarlo --imu`, a file that starts from a `preset`) or an estimator
//! configuration (`zupt run --config`, and the examples' own CONFIG argument).

use std::path::Path;

use zupt_core::config::{Config, ZaruGate};
use zupt_gait_sim::imu_model::ImuModel;

#[test]
fn every_example_toml_parses() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let mut seen = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let path = e.unwrap().path();
        if path.extension().is_none_or(|x| x != "toml") {
            continue;
        }
        seen += 1;
        let text = std::fs::read_to_string(&path).unwrap();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if text.lines().any(|l| l.trim_start().starts_with("preset")) {
            let m = ImuModel::from_toml(&text, &path).unwrap_or_else(|e| panic!("{name}: {e}"));
            if name == "bmi085_16g_2000dps.toml" {
                let g0 = 9.80665;
                assert!((m.acc.range - 16.0 * g0).abs() < 1e-9, "{name}");
                assert!((m.acc.lsb - g0 / 2048.0).abs() < 1e-12, "{name}");
                assert!((m.gyro.range - 2000f64.to_radians()).abs() < 1e-9, "{name}");
                assert!(
                    (m.gyro.lsb - 1f64.to_radians() / 16.384).abs() < 1e-12,
                    "{name}"
                );
            }
        } else {
            let c = Config::from_toml_over(&Config::variant(5).unwrap(), &text, &path)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            if name.starts_with("zaru_gate") {
                assert_eq!(c.zaru_gate, ZaruGate::Nis(14.16), "{name}");
            }
        }
    }
    assert!(seen >= 4, "only {seen} example TOML files");
}
