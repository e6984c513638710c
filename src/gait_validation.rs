//! The simulated gait against real walks: mean stride profiles and peak levels.
//!
//! Both walks are brought to [`RATE_HZ`] (the simulation through its IMU model's decimation,
//! an ideal sensor averaged over each output interval), cut into strides at the onsets of stance (the simulator's foot-flat truth;
//! a recording's stance column, PyShoe's `zv_shoe_opt`), and every stride of a plausible
//! duration ([`STRIDE_RANGE_S`]) is resampled to [`PROFILE_POINTS`] points over its duration.
//! The mean over the strides is the walk's profile of each channel ([`CHANNELS`], body frame
//! of the IMU, m/s² and rad/s). Two walks compare by the correlation of their mean profiles
//! and by the ratio of each channel's [`PERCENTILE`] of |value| over the whole walk.
//!
//! The channels are taken in each file's own sensor axes: PyShoe's z points down as the
//! simulator's does; that its x points forward is assumed (its README does not say). A
//! flipped axis would show as a negative correlation.

use zupt_core::ImuSample;

/// Common rate of the comparison (Hz): PyShoe's.
pub const RATE_HZ: f64 = 200.0;
/// Points per resampled stride.
pub const PROFILE_POINTS: usize = 100;
/// The channels, in the order of every array here.
pub const CHANNELS: [&str; 7] = ["‖f‖", "f_x", "f_y", "f_z", "ω_x", "ω_y", "ω_z"];
/// Stride durations kept (s): walking strides last about 0.9–1.5 s, running ones 0.6–0.8 s;
/// longer spans between stance onsets are stops or turns on the spot.
pub const STRIDE_RANGE_S: (f64, f64) = (0.5, 2.5);
/// The peak level compared: this quantile of |value| (robust to a single spike).
pub const PERCENTILE: f64 = 0.995;

/// A walk's mean stride and peak levels.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    /// Mean resampled stride per channel.
    pub mean: [Vec<f64>; 7],
    /// Strides averaged.
    pub strides: usize,
    /// Mean stride duration (s).
    pub stride_s: f64,
    /// [`PERCENTILE`] of |value| per channel over the whole walk.
    pub peak: [f64; 7],
}

fn channel(s: &ImuSample, c: usize) -> f64 {
    match c {
        0 => s.acc_m_s2.norm(),
        1..=3 => s.acc_m_s2[c - 1],
        _ => s.gyro_rad_s[c - 4],
    }
}

/// The profile of `samples` (SI units, body frame) cut at the onsets of `stance`; `None`
/// without a stride of plausible duration.
pub fn profile(samples: &[ImuSample], stance: &[bool]) -> Option<Profile> {
    let n = samples.len().min(stance.len());
    let onsets: Vec<usize> = (1..n).filter(|&k| stance[k] && !stance[k - 1]).collect();
    let mut mean: [Vec<f64>; 7] = Default::default();
    for m in &mut mean {
        *m = vec![0.0; PROFILE_POINTS];
    }
    let (mut strides, mut total_s) = (0usize, 0.0);
    for w in onsets.windows(2) {
        let (a, b) = (w[0], w[1]);
        let dur = samples[b].t_s - samples[a].t_s;
        if !(STRIDE_RANGE_S.0..=STRIDE_RANGE_S.1).contains(&dur) {
            continue;
        }
        strides += 1;
        total_s += dur;
        let mut k = a;
        for j in 0..PROFILE_POINTS {
            let tau = samples[a].t_s + dur * j as f64 / PROFILE_POINTS as f64;
            while k + 1 < b && samples[k + 1].t_s <= tau {
                k += 1;
            }
            let (s0, s1) = (&samples[k], &samples[k + 1]);
            let u = ((tau - s0.t_s) / (s1.t_s - s0.t_s)).clamp(0.0, 1.0);
            for (c, m) in mean.iter_mut().enumerate() {
                m[j] += channel(s0, c) * (1.0 - u) + channel(s1, c) * u;
            }
        }
    }
    if strides == 0 {
        return None;
    }
    for m in &mut mean {
        for x in m.iter_mut() {
            *x /= strides as f64;
        }
    }
    let mut peak = [0.0; 7];
    for (c, p) in peak.iter_mut().enumerate() {
        let mut v: Vec<f64> = samples[..n].iter().map(|s| channel(s, c).abs()).collect();
        v.sort_by(f64::total_cmp);
        *p = v[((PERCENTILE * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)];
    }
    Some(Profile {
        mean,
        strides,
        stride_s: total_s / strides as f64,
        peak,
    })
}

/// Pearson correlation of two equally long series (NaN if either is constant).
pub fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len()) as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    sab / (saa * sbb).sqrt()
}

/// A simulated walk against a real one, per channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// Correlation of the mean stride profiles.
    pub correlation: [f64; 7],
    /// Simulated peak level over the real one.
    pub peak_ratio: [f64; 7],
}

/// Compare `sim` with `real`.
pub fn compare(sim: &Profile, real: &Profile) -> Comparison {
    let mut c = Comparison {
        correlation: [0.0; 7],
        peak_ratio: [0.0; 7],
    };
    for k in 0..7 {
        c.correlation[k] = correlation(&sim.mean[k], &real.mean[k]);
        c.peak_ratio[k] = sim.peak[k] / real.peak[k];
    }
    c
}

/// Goals for the default walk against a real one: the correlation each channel should reach
/// (≥ 0.8 for |f|, f_x, f_z and the pitch rate ω_y, ≥ 0.5 for f_y, ω_x and ω_z) and the band
/// of the peak ratio (0.67–1.5).
pub const GOAL_CORRELATION: [f64; 7] = [0.8, 0.8, 0.5, 0.8, 0.5, 0.8, 0.5];
/// See [`GOAL_CORRELATION`].
pub const GOAL_PEAK_RATIO: (f64, f64) = (0.67, 1.5);

/// The simulated walk compared: `zupt simulate --scenario straight --imu ideal --rate 200
/// --seed 1` with the gait `gait` (`GaitParams::default()` for the default walk; its speed,
/// foot motion or mounting tilt for the others), the ideal sensor's samples averaged over
/// each output interval (`decimation = "average"`) instead of point samples; its IMU samples
/// and foot-flat truth.
///
/// # Errors
/// A gait that does not validate, or the simulator's error.
pub fn simulated(
    gait: zupt_gait_sim::gait::GaitParams,
) -> crate::error::Result<(Vec<ImuSample>, Vec<bool>)> {
    let mut imu = crate::simulate::load_imu("ideal")?;
    crate::simulate::set_rate(&mut imu, 200.0)?;
    // Averaged over each output interval, as a sensor's decimation does: point samples would
    // let the heel strike's content above 100 Hz alias into the 200 Hz record.
    imu.decimation = zupt_gait_sim::imu_model::Decimation::Average;
    gait.validate()?;
    let seed = 1;
    let spec = crate::simulate::SimSpec {
        scenario: zupt_gait_sim::scenario::Scenario::Straight,
        seed,
        imu_seed: zupt_gait_sim::gait::imu_seed_of(seed),
        gravity_m_s2: zupt_gait_sim::gait::GRAVITY,
        gait,
        scenario_params: zupt_gait_sim::scenario::ScenarioParams::default(),
        imu,
        stats: None,
    };
    let run = crate::simulate::run_spec(&spec)?;
    Ok((run.imu, run.stance))
}

/// The sensor's tilt on the shoe (deg: roll, pitch, yaw) measured from a walk's first 0.5 s
/// at rest: the specific force there is gravity's reaction in the sensor's axes, so roll =
/// atan2(−f_y, −f_z) and pitch = atan2(f_x, √(f_y² + f_z²)) (nose up positive, the
/// convention of `GaitParams::mount_tilt_deg`). Gravity says nothing about the yaw: 0. A
/// property of the recording (the shoe's own heel-to-toe drop included), not a fit. `None`
/// when the record is shorter than 0.5 s.
pub fn mount_tilt_of(samples: &[ImuSample]) -> Option<[f64; 3]> {
    let t0 = samples.first()?.t_s;
    let rest: Vec<&ImuSample> = samples.iter().take_while(|x| x.t_s - t0 < 0.5).collect();
    if samples.last()?.t_s - t0 < 0.5 || rest.is_empty() {
        return None;
    }
    let f = rest
        .iter()
        .map(|x| x.acc_m_s2)
        .sum::<nalgebra::Vector3<f64>>()
        / rest.len() as f64;
    Some([
        (-f.y).atan2(-f.z).to_degrees(),
        f.x.atan2(f.y.hypot(f.z)).to_degrees(),
        0.0,
    ])
}

/// A recording's samples and stance column (PyShoe's CSV, or any format with one).
///
/// # Errors
/// The reader's error, or a file without a stance column.
pub fn recorded(path: &std::path::Path) -> crate::error::Result<(Vec<ImuSample>, Vec<bool>)> {
    let format = zupt_core::io::sniff(path)?;
    let rec = zupt_core::io::read(path, format)?;
    let stance = rec
        .stance
        .ok_or_else(|| format!("{}: no stance column", path.display()))?;
    Ok((rec.samples, stance))
}

/// Markdown tables of the comparisons (`rows`: a name, the real walk's profile, the
/// comparison): the correlations, then the peak ratios, each with the real walk's mean stride.
pub fn tables(sim: &Profile, rows: &[(String, Profile, Comparison)]) -> String {
    let head = |what: &str| {
        let mut h = format!("| walk | strides | stride (s) | {what} ");
        for c in CHANNELS {
            h += &format!("| {c} ");
        }
        h += "|\n|---|---|---|---";
        h += &"|---".repeat(CHANNELS.len());
        h + "|\n"
    };
    let mut s = head("correlation");
    let line = |name: &str, p: &Profile, what: &str, v: &[f64; 7]| {
        let mut l = format!("| {name} | {} | {:.2} | {what} ", p.strides, p.stride_s);
        for x in v {
            l += &format!("| {x:.2} ");
        }
        l + "|\n"
    };
    s += &line("goal (the simulated walk)", sim, "≥", &GOAL_CORRELATION);
    for (name, p, c) in rows {
        s += &line(name, p, "", &c.correlation);
    }
    s += "\n";
    s += &head("peak ratio");
    s += &line("simulated peak (m/s², rad/s)", sim, "", &sim.peak);
    for (name, p, c) in rows {
        s += &line(name, p, "", &c.peak_ratio);
    }
    s
}
