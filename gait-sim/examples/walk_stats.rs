//! Prints the measured gait statistics of a scenario: `cargo run --release -p zupt-gait-sim --example walk_stats -- straight 0.5`
use zupt_gait_sim::{gait, scenario};
fn main() {
    let a: Vec<String> = std::env::args().collect();
    let name: scenario::Scenario = match a.get(1).map(|s| s.parse()) {
        Some(Ok(s)) => s,
        Some(Err(e)) => {
            eprintln!("{e}");
            std::process::exit(2)
        }
        None => scenario::Scenario::Straight,
    };
    let h: f64 = a.get(2).and_then(|x| x.parse().ok()).unwrap_or(0.5);
    let g = gait::GaitParams {
        harshness: h,
        ..Default::default()
    };
    let fp = scenario::footprints(
        name,
        &scenario::ScenarioParams {
            strides: 4,
            ..Default::default()
        },
        &g,
        1,
    )
    .unwrap();
    let t0 = std::time::Instant::now();
    let w = gait::simulate(&fp, &g, 1).unwrap();
    let el = t0.elapsed().as_secs_f64();
    let dur = w.truth.last().unwrap().t_s;
    println!(
        "{name} h={h}: {:?}\nsimulated {dur:.1} s in {el:.2} s ({:.0}x real time)",
        w.stats,
        dur / el
    );
    let maxv_flat = w
        .truth
        .iter()
        .filter(|x| x.foot_flat)
        .map(|x| x.vel_m_s.norm())
        .fold(0.0, f64::max);
    println!(
        "max |v| in foot flat {maxv_flat:.2e} m/s; checkpoints {}",
        w.checkpoints.len()
    );
}
