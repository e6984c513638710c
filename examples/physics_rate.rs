//! The simulator's speed against its fidelity at lower physics rates with more solver
//! substeps: for each (rate, substeps), the wall time of the default straight walk and its
//! heel-strike spectrum against the 8 kHz single-step reference (25 Hz bands up to 400 Hz of
//! |f| − g from 10 ms before to 100 ms after each first contact, magnitudes averaged over the
//! heel strikes), and the RMS difference of the whole walk's specific force and rate to it,
//! sample by sample; then the same for multi-rate physics (`GaitParams::coarse_physics_rate_hz`).
//! A row at 7992 Hz, 0.1 % off, shows the spread of the band measure itself. Prints Markdown
//! tables.
//!
//! `cargo run --release --example physics_rate` (`-- --multi-rate-only` skips the lower
//! single rates)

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

/// The walk over `fp` with gait `g` (seed 1), its simulated seconds per wall second and its
/// heel-strike band magnitudes.
fn timed_walk(
    fp: &[gait::Footprint],
    g: &GaitParams,
) -> Result<(gait::Walk, f64, Vec<f64>), Box<dyn std::error::Error>> {
    let t0 = std::time::Instant::now();
    let w = gait::simulate(fp, g, 1).map_err(|e| e.to_string())?;
    let wall = t0.elapsed().as_secs_f64();
    let dur = w.truth.last().map(|x| x.t_s).unwrap_or(0.0);
    let sp = spectrum(&w);
    Ok((w, dur / wall, sp))
}

/// The largest relative difference of band magnitudes `sp` to the reference's `r`.
fn largest_band_difference(sp: &[f64], r: &[f64]) -> f64 {
    sp.iter()
        .zip(r)
        .map(|(a, b)| (a - b).abs() / b.max(1e-12))
        .fold(0.0, f64::max)
}

/// RMS over the walk of the difference of two walks' specific force (m/s²) and angular rate
/// (rad/s), sample by sample at the physics rate, and each as a fraction of the reference's
/// own RMS (|f| − g and |ω|).
fn profile_difference(a: &gait::Walk, b: &gait::Walk) -> (f64, f64, f64, f64) {
    // The sample of `b` at each sample's time of `a` (b at a rate m times a's).
    let m = ((b.rate_hz / a.rate_hz).round() as usize).max(1);
    let n = a.truth.len().min(b.truth.len() / m);
    let (mut df, mut dw, mut rf, mut rw) = (0.0, 0.0, 0.0, 0.0);
    for k in 0..n {
        let (x, y) = (&a.truth[k], &b.truth[(k + 1) * m - 1]);
        df += (x.f_b - y.f_b).norm_squared();
        dw += (x.w_b - y.w_b).norm_squared();
        rf += (y.f_b.norm() - GRAVITY).powi(2);
        rw += y.w_b.norm_squared();
    }
    let m = n.max(1) as f64;
    (
        (df / m).sqrt(),
        (df / rf.max(1e-300)).sqrt(),
        (dw / m).sqrt(),
        (dw / rw.max(1e-300)).sqrt(),
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The uniform rates against 8 kHz throughout: the single-rate world (the default is
    // multi-rate, measured in the second table).
    let base = GaitParams::default().with_physics(gait::Physics::Single);
    let fp = scenario::footprints(
        scenario::Scenario::Straight,
        &ScenarioParams::default(),
        &base,
        1,
    )
    .map_err(|e| e.to_string())?;
    let mut reference: Option<(Vec<f64>, gait::Walk)> = None;
    println!("| physics rate (Hz) | substeps | simulated s per wall s | largest band difference to 8 kHz × 1, 0–400 Hz | RMS difference of f to 8 kHz × 1 (m/s², of RMS \\|f\\| − g) | of ω (rad/s, of RMS \\|ω\\|) |");
    println!("|---|---|---|---|---|---|");
    // `-- --multi-rate-only`: the 8 kHz reference and the multi-rate rows.
    let multi_only = std::env::args().any(|a| a == "--multi-rate-only");
    for (rate, iters) in [
        (8000.0, 1),
        // The measure's own spread: a rate 0.1 % off changes nothing physical.
        (7992.0, 1),
        (4000.0, 1),
        (4000.0, 2),
        (2000.0, 1),
        (2000.0, 4),
        (1000.0, 1),
        (1000.0, 4),
    ] {
        if multi_only && rate < 7900.0 {
            continue;
        }
        let g = GaitParams {
            physics_rate_hz: rate,
            solver_iterations: iters,
            ..base
        };
        let (w, speed, sp) = timed_walk(&fp, &g)?;
        let (r, single) = reference.get_or_insert_with(|| (sp.clone(), w.clone()));
        let worst = largest_band_difference(&sp, r);
        // Sample by sample only where the samples share their times.
        let profile = if (8000.0 / rate) % 1.0 == 0.0 {
            let (df, rf, dw, rw) = profile_difference(&w, single);
            format!(
                "{df:.3} ({:.1} %) | {dw:.3} ({:.1} %)",
                100.0 * rf,
                100.0 * rw
            )
        } else {
            "– | –".to_string()
        };
        println!(
            "| {rate} | {iters} | {:.1} | {:.1} % | {profile} |",
            speed,
            100.0 * worst,
        );
    }
    let (r, single) = reference.as_ref().ok_or("no reference walk")?;
    println!();
    println!("Multi-rate: 8 kHz in the impact windows, the coarse rate elsewhere (`GaitParams::coarse_physics_rate_hz`, `heel_strike_window_s`, `toe_off_window_s`), against 8 kHz throughout:");
    println!();
    println!("| coarse rate (Hz) | heel-strike window (s) | toe-off window (s) | simulated s per wall s | largest band difference, 0–400 Hz | RMS difference of f (m/s², of RMS \\|f\\| − g) | of ω (rad/s, of RMS \\|ω\\|) |");
    println!("|---|---|---|---|---|---|---|");
    for (coarse, hs, to) in [
        (4000.0, base.heel_strike_window_s, base.toe_off_window_s),
        (2000.0, base.heel_strike_window_s, base.toe_off_window_s),
        (2000.0, [0.02, 0.04], [0.03, 0.01]),
        (1000.0, base.heel_strike_window_s, base.toe_off_window_s),
        (1000.0, [0.03, 0.17], [0.05, 0.05]),
        (1000.0, [0.05, 0.1], [0.05, 0.03]),
    ] {
        let g = GaitParams {
            coarse_physics_rate_hz: Some(coarse),
            heel_strike_window_s: hs,
            toe_off_window_s: to,
            ..base
        };
        let (w, speed, sp) = timed_walk(&fp, &g)?;
        let worst = largest_band_difference(&sp, r);
        let (df, rf, dw, rw) = profile_difference(&w, single);
        println!(
            "| {coarse} | {hs:?} | {to:?} | {:.1} | {:.1} % | {df:.3} ({:.1} %) | {dw:.3} ({:.1} %) |",
            speed,
            100.0 * worst,
            100.0 * rf,
            100.0 * rw
        );
    }
    Ok(())
}
