//! `--filter-noise openshoe|matched`: where the filter's noise values come from.
//!
//! `openshoe` keeps OpenShoe's hand-tuned values (the paper's variants as published).
//! `matched` derives them from the simulated IMU's error model
//! ([`match_sensor`], from the pieces of [`TriadNoise`]) and the ZUPT and ZARU measurement noise from
//! the simulator's residual stance motion: on calibration walks of the same gait, sensor and
//! rate, with seeds of their own (never the walks evaluated), the detector's stance samples are
//! compared with the truth. The ZUPT σ is the RMS true velocity (per axis) in those samples;
//! the ZARU σ the RMS true angular rate, with the gyro's white noise in quadrature (the ZARU
//! innovation is the measured rate).

use crate::error::Result;
use clap::ValueEnum;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use zupt_core::config::BiasModel;
use zupt_core::detector::{self, DetectorKind};
use zupt_core::{mechanization, Config, NavState};
use zupt_gait_sim::filter_noise::TriadNoise;
use zupt_gait_sim::imu_model::ImuModel;

use crate::seed::mix;
use crate::simulate::{self, SimSpec};

/// Source of the filter's noise values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, ValueEnum)]
#[serde(rename_all = "snake_case")]
pub enum FilterNoise {
    /// OpenShoe's values, as the paper's variants use them.
    #[default]
    Openshoe,
    /// From the simulated IMU's error model and the simulator's residual stance motion.
    Matched,
    /// `matched`, with clipping-aware propagation: the sensor's ranges, and extra noise over a
    /// clipped sample ([`zupt_core::config::Clipping`]) instead of clipping in the white
    /// equivalent.
    MatchedClipping,
}

/// Calibration walks per gait, sensor and rate.
pub const CALIBRATION_WALKS: u64 = 2;
/// Seed salt of the calibration walks, so they never coincide with evaluated ones.
const CALIBRATION_SALT: u64 = 0x6361_6c69_6272_6174;

/// Residual motion of the foot in the detector's stance samples.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StanceResidual {
    /// RMS true velocity per axis (m/s).
    pub vel_rms_m_s: f64,
    /// RMS true angular rate per axis (rad/s).
    pub rate_rms_rad_s: f64,
    /// Stance samples it was measured on.
    pub samples: usize,
    /// Equivalent white accelerometer noise of the strapdown integration itself (m/s², per
    /// sample): see [`stance_residual`].
    pub mechanization_acc_m_s2: f64,
    /// Equivalent white gyro noise of the strapdown integration itself (rad/s, per sample).
    pub mechanization_gyro_rad_s: f64,
}

/// Measure the residual stance motion on [`CALIBRATION_WALKS`] walks of `spec` (its gait,
/// scenario and IMU; seeds derived from `spec.seed` and a salt), with `kind` as detector (or
/// the truth's foot-flat flags for [`DetectorKind::External`]).
///
/// It also measures what the sensor model cannot know: the error of the discrete strapdown
/// integration (OpenShoe's step) at the output rate, through heel strike and swing. The same
/// sensor with every error switched off (its rates and decimation kept) is integrated from the
/// true state at each stance end through the swing to the next stance; a white noise of σ per
/// sample would give a velocity error of variance `σ² Ts T` over a swing of T seconds, so
/// `σ² = Σ|δv|²/3 / (Ts Σ T)`, and the same for the attitude error and the gyro.
///
/// # Errors
/// A simulation error, or no stance sample at all.
pub fn stance_residual(
    spec: &SimSpec,
    kind: DetectorKind,
    noise: FilterNoise,
) -> Result<StanceResidual> {
    let mut cfg = Config::default();
    cfg.detector.kind = kind;
    let ts = 1.0 / spec.imu.output_rate_hz;
    let (mut v2, mut w2, mut n) = (0.0, 0.0, 0usize);
    let (mut dv2, mut dth2, mut swing_s) = (0.0, 0.0, 0.0);
    let mut clean = spec.imu.clone();
    // The bias processes are the filter's states (and with `matched-clipping` so is clipping,
    // through `Config::clipping`); everything else is not.
    if noise == FilterNoise::MatchedClipping {
        clean.effects.saturation = false;
    }
    clean.effects.turn_on_bias = false;
    clean.effects.random_walk = false;
    clean.effects.gauss_markov = false;
    clean.effects.bias_instability = false;
    for c in 0..CALIBRATION_WALKS {
        let s = SimSpec {
            seed: mix(spec.seed ^ CALIBRATION_SALT, c),
            imu_seed: mix(spec.imu_seed ^ CALIBRATION_SALT, c),
            stats: None,
            ..spec.clone()
        };
        let walk = simulate::walk(&s)?;
        let (samples, truth_stance) = simulate::imu_of(&walk, &s.imu, s.imu_seed)?;
        let flags = if kind == DetectorKind::External {
            truth_stance.clone()
        } else {
            detector::detect(&samples, &cfg.detector, s.gravity_m_s2, ts).0
        };
        let dt = 1.0 / walk.rate_hz;
        let truth_at = |t: f64| {
            &walk.truth[((t / dt).round() as usize)
                .saturating_sub(1)
                .min(walk.truth.len() - 1)]
        };
        let (ideal, _) = simulate::imu_of(&walk, &clean, s.imu_seed)?;
        let mut k = 1;
        while k < ideal.len() {
            if truth_stance[k] || !truth_stance[k - 1] {
                k += 1;
                continue;
            }
            // k: first swing sample after a stance; integrate to the next stance sample.
            let t0 = truth_at(ideal[k - 1].t_s);
            let mut x = NavState {
                pos_m: t0.pos_m,
                vel_m_s: t0.vel_m_s,
                q_nb: t0.q_nb.into_inner(),
                ..Default::default()
            };
            let mut j = k;
            while j < ideal.len() {
                x = mechanization::openshoe_step(&x, &ideal[j], s.gravity_m_s2, ts).0;
                if truth_stance[j] {
                    break;
                }
                j += 1;
            }
            if j < ideal.len() {
                let t1 = truth_at(ideal[j].t_s);
                dv2 += (x.vel_m_s - t1.vel_m_s).norm_squared();
                let e = x.r_nb() * t1.q_nb.to_rotation_matrix().matrix().transpose();
                let th = Vector3::new(
                    e[(2, 1)] - e[(1, 2)],
                    e[(0, 2)] - e[(2, 0)],
                    e[(1, 0)] - e[(0, 1)],
                ) * 0.5;
                dth2 += th.norm_squared();
                swing_s += ideal[j].t_s - ideal[k - 1].t_s;
            }
            k = j + 1;
        }
        for (u, &f) in samples.iter().zip(&flags) {
            if !f {
                continue;
            }
            let k = ((u.t_s / dt).round() as usize)
                .saturating_sub(1)
                .min(walk.truth.len() - 1);
            let x = &walk.truth[k];
            v2 += x.vel_m_s.norm_squared();
            w2 += x.w_b.norm_squared();
            n += 1;
        }
    }
    if n == 0 {
        return Err("matched filter noise: the calibration walks have no stance sample".into());
    }
    let per_sample = |e2: f64| {
        if swing_s > 0.0 {
            (e2 / 3.0 / (ts * swing_s)).sqrt()
        } else {
            0.0
        }
    };
    Ok(StanceResidual {
        vel_rms_m_s: (v2 / (3 * n) as f64).sqrt(),
        rate_rms_rad_s: (w2 / (3 * n) as f64).sqrt(),
        samples: n,
        mechanization_acc_m_s2: per_sample(dv2),
        mechanization_gyro_rad_s: per_sample(dth2),
    })
}

/// Apply `noise` to `cfg` for walks like `spec` (sample period and gravity set first).
/// `residual` is [`stance_residual`]'s result for `matched` (unused for `openshoe`).
pub fn apply(noise: FilterNoise, spec: &SimSpec, residual: &StanceResidual, cfg: &mut Config) {
    if noise == FilterNoise::Openshoe {
        return;
    }
    match_sensor(&spec.imu, cfg);
    if noise == FilterNoise::MatchedClipping {
        match_clipping(&spec.imu, cfg);
    }
    let n = &mut cfg.process_noise;
    n.acc_m_s2 = n.acc_m_s2.max(residual.mechanization_acc_m_s2);
    n.gyro_rad_s = n.gyro_rad_s.max(residual.mechanization_gyro_rad_s);
    let gyro = TriadNoise::of(&spec.imu.gyro, &spec.imu, 1.0 / cfg.sample_period_s);
    cfg.zupt_sigma_m_s = residual.vel_rms_m_s.max(1e-6);
    cfg.zaru_sigma_rad_s = residual.rate_rms_rad_s.hypot(gyro.white).max(1e-6);
}

/// Set `cfg`'s process noise, bias model parameters, initial bias and attitude σ from `imu`,
/// at `cfg.sample_period_s` and `cfg.gravity_m_s2` (set those first). The bias model (random
/// walk or Gauss-Markov) stays the variant's; the measurement noises are the caller's (they
/// come from the motion, not the sensor).
pub fn match_sensor(imu: &ImuModel, cfg: &mut Config) {
    let fs = 1.0 / cfg.sample_period_s;
    let g = cfg.gravity_m_s2;
    let acc = TriadNoise::of(&imu.acc, imu, fs);
    let gyro = TriadNoise::of(&imu.gyro, imu, fs);
    let n = &mut cfg.process_noise;
    n.acc_m_s2 = acc.white;
    // The sensor's noise is the same on every axis.
    n.acc_vertical_m_s2 = None;
    n.gyro_rad_s = gyro.white;
    match cfg.bias_model {
        BiasModel::RandomWalk => {
            n.acc_bias_m_s2 = (acc.random_walk_density() * fs).sqrt();
            n.gyro_bias_rad_s = (gyro.random_walk_density() * fs).sqrt();
        }
        BiasModel::GaussMarkov => {
            let (ta, qa) = acc.gauss_markov();
            let (tg, qg) = gyro.gauss_markov();
            n.acc_bias_m_s2 = (qa * fs).sqrt();
            n.gyro_bias_rad_s = (qg * fs).sqrt();
            cfg.gm_tau_acc_s = [ta; 3];
            cfg.gm_tau_gyro_s = [tg; 3];
        }
    }
    // Processes that never move (all densities zero) keep a tiny drive, as OpenShoe's 1e-7,
    // so the bias covariance stays positive definite.
    n.acc_bias_m_s2 = n.acc_bias_m_s2.max(1e-9);
    n.gyro_bias_rad_s = n.gyro_bias_rad_s.max(1e-9);
    let s = &mut cfg.initial_sigma;
    let g_sens = if imu.effects.g_sensitivity {
        let v = imu.g_sensitivity.0;
        v[0].max(v[1]).max(v[2]) * g
    } else {
        0.0
    };
    s.acc_bias_m_s2 = acc.initial_bias().max(1e-9);
    s.gyro_bias_rad_s = gyro.initial_bias().hypot(g_sens).max(1e-9);
    let m = cfg.alignment_samples.max(1) as f64;
    s.att_rad = (acc.initial_bias().powi(2) + acc.white.powi(2) / m).sqrt() / g;
}

/// Set `cfg.clipping` from `imu`'s ranges (when its saturation is on): a clipped sample adds a
/// per-sample σ of the range on its triad.
pub fn match_clipping(imu: &ImuModel, cfg: &mut Config) {
    if imu.effects.saturation {
        let sigma = |r: f64| if r.is_finite() { r } else { 0.0 };
        cfg.clipping = zupt_core::config::Clipping {
            acc_range_m_s2: imu.acc.range,
            gyro_range_rad_s: imu.gyro.range,
            acc_sigma_m_s2: sigma(imu.acc.range),
            gyro_sigma_rad_s: sigma(imu.gyro.range),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A white noise of density N at f_s has per-sample σ N·√f_s (the variance of its
    /// integral over Ts is N² Ts); quantisation adds LSB²/12.
    #[test]
    fn white_noise_is_density_times_root_rate() {
        let mut imu = ImuModel::preset("bmi085").unwrap();
        imu.effects.quantization = false;
        let mut cfg = Config::variant(2).unwrap();
        cfg.sample_period_s = 1.0 / 2000.0;
        match_sensor(&imu, &mut cfg);
        let n = imu.gyro.noise_density.0[0];
        assert!((cfg.process_noise.gyro_rad_s - n * 2000f64.sqrt()).abs() < 1e-15);
        imu.effects.quantization = true;
        match_sensor(&imu, &mut cfg);
        let q = imu.gyro.lsb / 12f64.sqrt();
        let want = (n * n * 2000.0 + q * q).sqrt();
        assert!((cfg.process_noise.gyro_rad_s - want).abs() < 1e-15);
    }

    /// A Gauss-Markov filter takes the simulated τ and a drive whose stationary σ,
    /// √(density·τ/2), is the simulated one.
    #[test]
    fn gauss_markov_keeps_sigma_and_tau() {
        let mut imu = ImuModel::preset("ideal").unwrap();
        imu.effects.gauss_markov = true;
        imu.gyro.gm_sigma = zupt_gait_sim::imu_model::PerAxis::all(0.01);
        imu.gyro.gm_tau_s = zupt_gait_sim::imu_model::PerAxis::all(50.0);
        let mut cfg = Config::variant(6).unwrap();
        cfg.sample_period_s = 0.004;
        match_sensor(&imu, &mut cfg);
        assert_eq!(cfg.gm_tau_gyro_s, [50.0; 3]);
        let density = cfg.process_noise.gyro_bias_rad_s.powi(2) * 0.004;
        assert!(((density * 50.0 / 2.0).sqrt() - 0.01).abs() < 1e-12);
        assert!((cfg.initial_sigma.gyro_bias_rad_s - 0.01).abs() < 1e-12);
    }

    /// The turn-on bias is the initial bias σ, and the alignment turns a horizontal
    /// accelerometer bias into tilt: σ_tilt ≥ σ_b / g.
    #[test]
    fn turn_on_bias_sets_initial_sigmas() {
        let imu = ImuModel::preset("bmi085").unwrap();
        let mut cfg = Config::variant(2).unwrap();
        match_sensor(&imu, &mut cfg);
        let b = imu.acc.turn_on_bias.0[0];
        assert!(cfg.initial_sigma.acc_bias_m_s2 >= b);
        assert!(cfg.initial_sigma.att_rad >= b / cfg.gravity_m_s2);
        assert!(cfg.initial_sigma.gyro_bias_rad_s >= imu.gyro.turn_on_bias.0[0]);
        cfg.validate().unwrap();
    }
}
