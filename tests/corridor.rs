//! The `corridor` scenario of `zupt simulate`: out and back with a U-turn on the spot, as
//! walkers turn at the end of a corridor.

mod common;
use common::{temp_dir, zupt};

/// Physics and geometry: the walk ends where it began, facing the other way (the shoe back on
/// its first footprint, so the sensor, 5 cm ahead of the shoe's centre, ends 10 cm behind its
/// start, ±2 cm; its yaw 180° from the start's), after a U-turn of two steps in place; the default estimate on an ideal sensor follows it (end within 0.1 m of the truth),
/// so the turn on the spot is not lost as a stance or a stride.
#[test]
fn a_corridor_walk_turns_on_the_spot_and_comes_back() {
    let dir = temp_dir("corridor");
    let sim = dir.join("sim");
    let out = zupt()
        .args([
            "simulate",
            "--scenario",
            "corridor",
            "--strides",
            "4",
            "--imu",
            "ideal",
            "--out",
        ])
        .arg(&sim)
        .output()
        .unwrap();
    common::success(&out);
    let text = std::fs::read_to_string(sim.join("checkpoints.csv")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let (a, b) = (&rows[0], &rows[rows.len() - 1]);
    let gap = (a[1] - b[1]).hypot(a[2] - b[2]);
    assert!(
        (gap - 0.1).abs() < 0.02,
        "the sensor ends {gap} m from its start"
    );
    let turn = zupt_core::metrics::wrap_pi(b[4] - a[4]).abs().to_degrees();
    assert!((turn - 180.0).abs() < 5.0, "turned {turn}°");
    let run = zupt()
        .args(["run", "--summary-json", "--input"])
        .arg(&sim)
        .output()
        .unwrap();
    let s = common::success_json(&run);
    let h = s["end_error_to_truth_horizontal_m"].as_f64().unwrap();
    assert!(h < 0.1, "end error to the truth {h} m");
    let _ = std::fs::remove_dir_all(&dir);
}
