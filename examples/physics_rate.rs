//! The simulator's speed against its fidelity at lower physics rates with more solver
//! substeps: for each (rate, substeps), the wall time of the default straight walk and its
//! heel-strike spectrum against the 8 kHz single-step reference (25 Hz bands up to 400 Hz of
//! |f| − g from 10 ms before to 100 ms after each first contact, magnitudes averaged over the
//! heel strikes). Prints a Markdown table.
//!
//! `cargo run --release --example physics_rate`

use zupt_gait_sim::gait::{self, GaitParams, GRAVITY};
use zupt_gait_sim::scenario::{self, ScenarioParams};

/// Band magnitudes (25 Hz bands, 0–400 Hz) of the heel strikes of a walk.
fn spectrum(w: &gait::Walk) -> Vec<f64> {
    let tr = &w.truth;
    let dt = 1.0 / w.rate_hz;
    let mut strikes = Vec::new();
    let mut last_contact = 0.0;
    for k in 1..tr.len() {
        if tr[k].contact && !tr[k - 1].contact && tr[k].t_s - last_contact > 0.1 {
            strikes.push(k);
        }
        if tr[k].contact {
            last_contact = tr[k].t_s;
        }
    }
    let (pre, post) = ((0.01 / dt).round() as usize, (0.1 / dt).round() as usize);
    let bands = 16;
    let mut out = vec![0.0; bands];
    for &k in &strikes {
        if k < pre || k + post > tr.len() {
            continue;
        }
        let x: Vec<f64> = tr[k - pre..k + post]
            .iter()
            .map(|s| s.f_b.norm() - GRAVITY)
            .collect();
        for (b, o) in out.iter_mut().enumerate() {
            // mean |X(f)| over the band's 1 Hz lines, times dt: a continuous-time amplitude,
            // the same at every physics rate (dividing it by the window's sample count as
            // well made a lower rate read 2× and 4× too high)
            let mut m = 0.0;
            for hz in (b * 25)..(b * 25 + 25) {
                let (mut re, mut im) = (0.0, 0.0);
                for (i, v) in x.iter().enumerate() {
                    let ph = -std::f64::consts::TAU * hz as f64 * i as f64 * dt;
                    re += v * ph.cos();
                    im += v * ph.sin();
                }
                m += (re * re + im * im).sqrt() * dt;
            }
            *o += m / 25.0;
        }
    }
    out.iter()
        .map(|v| v / strikes.len().max(1) as f64)
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let base = GaitParams::default();
    let fp = scenario::footprints("straight", &ScenarioParams::default(), &base, 1)
        .map_err(|e| e.to_string())?;
    let mut reference = None;
    println!("| physics rate (Hz) | substeps | simulated s per wall s | largest band difference to 8 kHz × 1, 0–400 Hz |");
    println!("|---|---|---|---|");
    for (rate, iters) in [
        (8000.0, 1),
        (4000.0, 1),
        (4000.0, 2),
        (2000.0, 1),
        (2000.0, 4),
        (1000.0, 1),
        (1000.0, 4),
    ] {
        let g = GaitParams {
            physics_rate_hz: rate,
            solver_iterations: iters,
            ..base
        };
        let t0 = std::time::Instant::now();
        let w = gait::simulate(&fp, &g, 1).map_err(|e| e.to_string())?;
        let wall = t0.elapsed().as_secs_f64();
        let dur = w.truth.last().map(|x| x.t_s).unwrap_or(0.0);
        let sp = spectrum(&w);
        let r: &Vec<f64> = reference.get_or_insert_with(|| sp.clone());
        let worst = sp
            .iter()
            .zip(r)
            .map(|(a, b)| (a - b).abs() / b.max(1e-12))
            .fold(0.0, f64::max);
        println!(
            "| {rate} | {iters} | {:.1} | {:.1} % |",
            dur / wall,
            100.0 * worst
        );
    }
    Ok(())
}
