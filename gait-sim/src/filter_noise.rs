//! An IMU error model's noise, in the pieces a filter's settings are made of: what a filter
//! would be told if it knew the sensor as well as the simulator does. The estimator's
//! configuration is written from them by the application (`zupt`'s `filter_noise`), so this
//! crate does not depend on the estimator's settings.
//!
//! A filter's noise values are per-sample σ in OpenShoe's semantics (see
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
//! - **Clipping** (optional): the filter learns the ranges, and a sample at
//!   a range adds a per-sample σ equal to the range on that triad (the part of a heel strike
//!   beyond a ±8 g range is of the order of the range itself; [`zupt_core::config::Clipping`]).
//!
//! Per-axis values are combined by taking the largest axis. Scale factor, misalignment and the
//! g-sensitivity in motion are not in the filter's state and are left out: they act in
//! proportion to the motion, not as white noise (docs/DESIGN.md).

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
