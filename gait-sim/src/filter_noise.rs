//! Filter settings matched to an IMU error model: what a filter would be told if it knew the
//! sensor as well as the simulator does.
//!
//! The filter's noise values are per-sample σ in OpenShoe's semantics (see
//! [`zupt_core::config`]): each time update adds `Ts² σ²` to the velocity (attitude, bias)
//! variance. A white rate noise of density N (unit/√Hz) integrates to a random walk of variance
//! `N² Ts` per step, so `σ = N/√Ts = N·√f_s` (noise density × √rate).
//!
//! - **Band limit.** The sensor's low-pass and the averaging decimation lower the per-sample σ
//!   of the output below `N·√f_s`, but not its density below the band edge, and the filter
//!   integrates: the velocity random walk stays `N² Ts` per step. So the band limit does not
//!   enter σ; it makes successive samples correlated, which the filter does not model.
//! - **Quantisation** adds white noise of σ `LSB/√12` per sample, in quadrature.
//! - **Bias.** The simulated bias is a turn-on bias, a random walk of density K, a
//!   Gauss-Markov process (σ_GM, τ_GM) and the bias instability, a sum of
//!   [`FLICKER_COMPONENTS`] Gauss-Markov processes whose
//!   total σ is σ_BI and whose longest τ is τ_BI. A Gauss-Markov process of σ and τ drives its
//!   state with spectral density `2σ²/τ`.
//!   - Random-walk filters (variants 2–5): density `K² + 2σ_GM²/τ_GM + 2σ_BI²/τ_BI` (each
//!     Gauss-Markov process as the random walk it is for times short against τ), per-sample
//!     σ = √(density·f_s).
//!   - Gauss-Markov filters (variants 6, 7): τ of the larger of the two correlated processes,
//!     σ² their summed variance, density `2σ²/τ + K²`.
//! - **Initial bias σ**: the turn-on bias with the stationary processes (σ_GM, σ_BI) and, for
//!   the gyro, the g-sensitivity at rest (σ_G·g), in quadrature.
//! - **Initial roll and pitch σ**: the initial accelerometer-bias σ over g (the alignment takes
//!   a horizontal bias for tilt), with the white noise averaged over the alignment samples.
//!
//! - **Clipping** ([`match_clipping`], optional): the filter learns the ranges, and a sample at
//!   a range adds a per-sample σ equal to the range on that triad (the part of a heel strike
//!   beyond a ±8 g range is of the order of the range itself; [`zupt_core::config::Clipping`]).
//!
//! Per-axis values are combined by taking the largest axis. Scale factor, misalignment and the
//! g-sensitivity in motion are not in the filter's state and are left out: they act in
//! proportion to the motion, not as white noise (docs/DESIGN.md).

use zupt_core::config::{BiasModel, Config};

use crate::imu_model::{flicker_sigma_per_b, ImuModel, TriadErrors, FLICKER_COMPONENTS};

/// Largest value of three.
fn max3(v: [f64; 3]) -> f64 {
    v[0].max(v[1]).max(v[2])
}

/// The pieces of one triad's error model, in the triad's unit, each the largest axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriadNoise {
    /// Per-sample white-noise σ at the output rate, quantisation included (unit).
    pub white: f64,
    /// Random-walk density K (unit/√s).
    pub random_walk: f64,
    /// Gauss-Markov σ and τ (unit, s).
    pub gm: (f64, f64),
    /// Bias instability: total σ of its processes and its longest τ (unit, s).
    pub bias_instability: (f64, f64),
    /// Turn-on bias σ (unit).
    pub turn_on: f64,
}

impl TriadNoise {
    /// The effective pieces of `t` under the model's effect switches, at output rate `fs` (Hz).
    pub fn of(t: &TriadErrors, imu: &ImuModel, fs: f64) -> Self {
        let e = &imu.effects;
        let on = |b: bool, v: f64| if b { v } else { 0.0 };
        let white = on(e.white_noise, max3(t.noise_density.0) * fs.sqrt());
        let quant = on(e.quantization, t.lsb / 12f64.sqrt());
        let bi_sigma =
            max3(t.bias_instability.0) * flicker_sigma_per_b() * (FLICKER_COMPONENTS as f64).sqrt();
        TriadNoise {
            white: white.hypot(quant),
            random_walk: on(e.random_walk, max3(t.random_walk_density.0)),
            gm: (on(e.gauss_markov, max3(t.gm_sigma.0)), max3(t.gm_tau_s.0)),
            bias_instability: (
                on(e.bias_instability, bi_sigma),
                max3(t.bias_instability_tau_s.0),
            ),
            turn_on: on(e.turn_on_bias, max3(t.turn_on_bias.0)),
        }
    }

    /// Spectral density of the bias drive for a random-walk filter ((unit)²/s).
    pub fn random_walk_density(&self) -> f64 {
        let gm = |(s, tau): (f64, f64)| if s > 0.0 { 2.0 * s * s / tau } else { 0.0 };
        self.random_walk.powi(2) + gm(self.gm) + gm(self.bias_instability)
    }

    /// τ (s) and spectral density ((unit)²/s) of the bias drive for a Gauss-Markov filter.
    pub fn gauss_markov(&self) -> (f64, f64) {
        let (sg, tg) = self.gm;
        let (sb, tb) = self.bias_instability;
        let tau = if sg >= sb { tg } else { tb };
        let var = sg * sg + sb * sb;
        (tau, 2.0 * var / tau + self.random_walk.powi(2))
    }

    /// σ of the bias at the start (unit): turn-on and the stationary processes.
    pub fn initial_bias(&self) -> f64 {
        (self.turn_on.powi(2) + self.gm.0.powi(2) + self.bias_instability.0.powi(2)).sqrt()
    }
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
        max3(imu.g_sensitivity.0) * g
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
        imu.gyro.gm_sigma = crate::imu_model::PerAxis::all(0.01);
        imu.gyro.gm_tau_s = crate::imu_model::PerAxis::all(50.0);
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
