//! The default (adaptive) detector against the simulator's truth foot-flat, from slow walking
//! to running, at several IMU rates and for several IMU presets: stance sensitivity (share of
//! truth foot-flat samples detected) and precision (share of detected samples that are truth
//! foot-flat). Prints a Markdown table.
//!
//! `cargo run --release --example detector_sim [-- --physics single]` (the world's stepping,
//! as `zupt simulate --physics`; default multi-rate)

use zupt::simulate::{self, SimSpec};
use zupt_core::config::Config;
use zupt_core::detector;
use zupt_gait_sim::gait::{GaitParams, Physics, GRAVITY};
use zupt_gait_sim::scenario::ScenarioParams;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // (name, stride length m, stride period s, stance fraction): speed = length / period.
    let gaits = [
        ("slow walk 0.8 m/s", 1.0, 1.25, 0.65),
        ("walk 1.4 m/s", 1.4, 1.0, 0.6),
        ("fast walk 2.0 m/s", 1.7, 0.85, 0.55),
        ("run 3.0 m/s", 2.1, 0.7, 0.35),
    ];
    let physics: Physics = match std::env::args().skip_while(|a| a != "--physics").nth(1) {
        Some(p) => p.parse()?,
        None => Physics::default(),
    };
    println!("| gait | IMU | rate (Hz) | stance sensitivity | stance precision | detected fraction | truth fraction |");
    println!("|---|---|---|---|---|---|---|");
    for (name, len, period, sf) in gaits {
        let gait = GaitParams {
            stride_length_m: len,
            stride_period_s: period,
            stance_fraction: sf,
            ..Default::default()
        }
        .with_physics(physics);
        for imu_name in ["bmi085", "adis16465-2"] {
            for rate in [100.0, 250.0, 1000.0] {
                let mut imu = simulate::load_imu(imu_name)?;
                simulate::set_rate(&mut imu, rate)?;
                let spec = SimSpec {
                    scenario: zupt_gait_sim::scenario::Scenario::Straight,
                    seed: 1,
                    imu_seed: 2,
                    gravity_m_s2: GRAVITY,
                    gait,
                    scenario_params: ScenarioParams {
                        strides: 10,
                        ..Default::default()
                    },
                    imu,
                    stats: None,
                };
                let run = simulate::run_spec(&spec)?;
                let cfg = Config {
                    gravity_m_s2: GRAVITY,
                    sample_period_s: 1.0 / rate,
                    ..Default::default()
                };
                let (det, _) = detector::detect(
                    &run.imu,
                    &cfg.detector,
                    cfg.gravity_m_s2,
                    cfg.sample_period_s,
                );
                let tp = det
                    .iter()
                    .zip(&run.stance)
                    .filter(|(d, t)| **d && **t)
                    .count() as f64;
                let nd = det.iter().filter(|d| **d).count() as f64;
                let nt = run.stance.iter().filter(|t| **t).count() as f64;
                let n = det.len() as f64;
                println!(
                    "| {name} | {imu_name} | {rate} | {:.3} | {:.3} | {:.3} | {:.3} |",
                    tp / nt.max(1.0),
                    tp / nd.max(1.0),
                    nd / n,
                    nt / n
                );
            }
        }
    }
    Ok(())
}
