//! The engine behind `zupt run` and `zupt.run`, with the trajectory kept in memory: the
//! Rust side of the Python package's speed comparison (docs/RESULTS.md).
//!
//! `cargo run --release --example engine_in_memory -- FILE [REPEATS=3]` prints the best wall
//! time of REPEATS runs.

use zupt::engine::{execute, Input, Outputs, Plan};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: engine_in_memory FILE [REPEATS]")?;
    let repeats: usize = std::env::args().nth(2).map_or(Ok(3), |s| s.parse())?;
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let plan = Plan {
            outputs: Outputs {
                keep_trajectory: true,
                ..Outputs::default()
            },
            ..Plan::new(Input::Path(path.clone().into()))
        };
        let t = std::time::Instant::now();
        let r = execute(&plan)?;
        best = best.min(t.elapsed().as_secs_f64());
        assert!(!r.trajectory.is_empty());
    }
    println!("engine, trajectory in memory: {best:.3} s (best of {repeats})");
    Ok(())
}
