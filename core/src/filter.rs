//! The EKF: state and covariance travel together; one code path for 9 and 15 error states.
//!
//! [`Ekf<N>`] is generic over the error-state size (9: no biases, OpenShoe's default; 15: with
//! biases). The 9-state filter is the 15-state one with the last six entries removed.
//! A step allocates nothing: every matrix is a fixed-size `SMatrix`.

#![allow(non_snake_case)]

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

use crate::config::{
    Architecture, AttitudeCorrection, BiasModel, Config, CovUpdate, HeightHold, Propagation,
    ZaruGate,
};
use crate::covariance;
use crate::error::{Error, Result};
use crate::integrator;
use crate::jacobian::{Linearization, NoiseVariances};
use crate::math;
use crate::mechanization::{self, BiasRates};
use crate::state::{ImuSample, NavState, Origin, ATT, BA, BG, N15, N9, POS, VEL};

/// An extended Kalman filter with `N` error states (9 or 15).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Ekf<const N: usize> {
    cfg: Config,
    x: NavState,
    p: SMatrix<f64, N, N>,
    /// The previous sample: the left end of the next integration interval.
    prev: ImuSample,
    rates: BiasRates,
    /// Per-sample noise variances σ² (OpenShoe's Q).
    q_discrete: NoiseVariancesSer,
    /// Scratch of the covariance step; not part of the filter's state.
    #[serde(skip)]
    work: covariance::Workspace<N>,
    /// The height constraint's memory ([`Config::height_hold`]).
    #[serde(default)]
    hold: Hold,
}

/// What the height constraint remembers between samples.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
struct Hold {
    /// The previous sample had a stance update.
    stance_prev: bool,
    /// This sample has had one.
    stance_now: bool,
    /// The first stance's height (m, d of NED), for `level`.
    first_d_m: Option<f64>,
    /// The last stance sample's height (m, d), for `auto`.
    last_d_m: Option<f64>,
    /// The height the current stance is pulled to (m, d), if any.
    target_d_m: Option<f64>,
}

#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct NoiseVariancesSer {
    acc: f64,
    acc_vertical: f64,
    gyro: f64,
    acc_bias: f64,
    gyro_bias: f64,
}

impl From<NoiseVariancesSer> for NoiseVariances {
    fn from(v: NoiseVariancesSer) -> Self {
        NoiseVariances {
            acc: v.acc,
            acc_vertical: v.acc_vertical,
            gyro: v.gyro,
            acc_bias: v.acc_bias,
            gyro_bias: v.gyro_bias,
        }
    }
}

impl<const N: usize> Ekf<N> {
    /// A filter at state `x0` with the configured initial covariance; `first` is the sample at
    /// which `x0` holds (the left end of the first interval).
    pub fn new(cfg: &Config, x0: NavState, first: ImuSample) -> Self {
        let s = &cfg.initial_sigma;
        let mut p = SMatrix::<f64, N, N>::zeros();
        for i in 0..3 {
            p[(POS + i, POS + i)] = s.pos_m * s.pos_m;
            p[(VEL + i, VEL + i)] = s.vel_m_s * s.vel_m_s;
            let att = if i == 2 { s.yaw_rad } else { s.att_rad };
            p[(ATT + i, ATT + i)] = att * att;
            if N == N15 {
                p[(BA + i, BA + i)] = s.acc_bias_m_s2 * s.acc_bias_m_s2;
                p[(BG + i, BG + i)] = s.gyro_bias_rad_s * s.gyro_bias_rad_s;
            }
        }
        let rates = match cfg.bias_model {
            BiasModel::RandomWalk => BiasRates::default(),
            BiasModel::GaussMarkov => BiasRates {
                acc_per_s: Vector3::from(cfg.gm_tau_acc_s).map(|t| 1.0 / t),
                gyro_per_s: Vector3::from(cfg.gm_tau_gyro_s).map(|t| 1.0 / t),
            },
        };
        let n = &cfg.process_noise;
        Self {
            cfg: *cfg,
            x: x0,
            p,
            prev: first,
            rates,
            q_discrete: NoiseVariancesSer {
                acc: n.acc_m_s2.powi(2),
                acc_vertical: n.acc_vertical_m_s2.unwrap_or(n.acc_m_s2).powi(2),
                gyro: n.gyro_rad_s.powi(2),
                acc_bias: n.acc_bias_m_s2.powi(2),
                gyro_bias: n.gyro_bias_rad_s.powi(2),
            },
            work: covariance::Workspace::default(),
            hold: Hold::default(),
        }
    }

    /// The state estimate.
    pub fn state(&self) -> &NavState {
        &self.x
    }

    /// The error-state covariance.
    pub fn covariance(&self) -> &SMatrix<f64, N, N> {
        &self.p
    }

    fn lin_at(&self, x: &NavState, u: &ImuSample) -> Linearization {
        let r = x.r_nb();
        Linearization {
            r_nb: r,
            f_n: r * (u.acc_m_s2 - x.bias_acc_m_s2),
            rates: self.rates,
        }
    }

    /// Time update over the interval from the previous sample to `u`.
    pub fn propagate(&mut self, u: &ImuSample) {
        self.propagate_inner(u, Origin::Measured, None);
    }

    /// [`Ekf::propagate`] over a sample of the given [`Origin`]: a filled one adds
    /// [`crate::config::FilledSamples`]' noise.
    pub fn propagate_from(&mut self, u: &ImuSample, origin: Origin) {
        self.propagate_inner(u, origin, None);
    }

    /// [`Ekf::propagate`], also writing the error-state transition matrix Φ of the interval
    /// into `phi`: `I + Ts F` for the discrete step, and for the continuous one Φ' = F Φ
    /// integrated with the same method over the same linearizations as the covariance. For the
    /// smoother ([`crate::smoother`]); the filter's own result is unchanged.
    pub fn propagate_with_transition(
        &mut self,
        u: &ImuSample,
        origin: Origin,
        phi: &mut SMatrix<f64, N, N>,
    ) {
        self.propagate_inner(u, origin, Some(phi));
    }

    fn propagate_inner(
        &mut self,
        u: &ImuSample,
        origin: Origin,
        phi: Option<&mut SMatrix<f64, N, N>>,
    ) {
        self.hold.stance_prev = self.hold.stance_now;
        self.hold.stance_now = false;
        let ts = self.cfg.sample_period_s;
        let g = self.cfg.gravity_m_s2;
        let mut qd: NoiseVariances = self.q_discrete.into();
        let c = &self.cfg.clipping;
        let at = |v: &Vector3<f64>, range: f64| v.amax() >= crate::config::CLIP_FRACTION * range;
        // A clipped sample hides part of the motion (the noise is isotropic per triad).
        if at(&u.acc_m_s2, c.acc_range_m_s2) {
            qd.acc += c.acc_sigma_m_s2 * c.acc_sigma_m_s2;
            qd.acc_vertical += c.acc_sigma_m_s2 * c.acc_sigma_m_s2;
        }
        if at(&u.gyro_rad_s, c.gyro_range_rad_s) {
            qd.gyro += c.gyro_sigma_rad_s * c.gyro_sigma_rad_s;
        }
        match self.cfg.propagation {
            Propagation::Discrete => {
                // OpenShoe: Φ = I + Ts F, P ← Φ P Φᵀ + G_d Q G_dᵀ with G_d = Ts G (eqs. 12–13).
                let (mut x, f_n, r_nb) =
                    mechanization::discrete_step(&self.x, u, g, ts, self.cfg.force_attitude);
                for i in 0..3 {
                    x.bias_acc_m_s2[i] *= 1.0 - ts * self.rates.acc_per_s[i];
                    x.bias_gyro_rad_s[i] *= 1.0 - ts * self.rates.gyro_per_s[i];
                }
                // The bias decay leaves the attitude, and so R_nb, as it is.
                let lin = Linearization {
                    r_nb,
                    f_n,
                    rates: self.rates,
                };
                covariance::discrete_step(&mut self.p, &lin, &qd, ts, &mut self.work);
                if let Some(phi) = phi {
                    *phi = SMatrix::<f64, N, N>::identity() + lin.dense::<N>() * ts;
                }
                self.x = x;
            }
            Propagation::Continuous => {
                // Spectral density equivalent to OpenShoe's per-sample Q: Q_c = Ts·σ².
                let qc = qd.scaled(ts);
                let prev = self.prev;
                let rates = self.rates;
                let method = self.cfg.integrator;
                // The state ODE does not depend on P, so the state is stepped first and the
                // linearization of each stage recorded; the covariance then takes the fused step
                // of `covariance` with those.
                let mut lins = [self.lin_at(&self.x, &prev); 7];
                let x = match self.cfg.architecture {
                    // Error state: F frozen at (x̂ᵢ, uᵢ) over the interval.
                    Architecture::ErrorState => {
                        integrator::step_in_place(method, &self.x, ts, |c, s, k| {
                            *k = mechanization::derivative(s, &prev.lerp(u, c), g, &rates);
                        })
                    }
                    // Total state: F re-evaluated at every node, jointly with the state.
                    Architecture::TotalState => {
                        let mut i = 0;
                        integrator::step_in_place(method, &self.x, ts, |c, s, k| {
                            let uc = prev.lerp(u, c);
                            let r = s.r_nb();
                            lins[i] = Linearization {
                                r_nb: r,
                                f_n: r * (uc.acc_m_s2 - s.bias_acc_m_s2),
                                rates,
                            };
                            i += 1;
                            *k = mechanization::derivative_with_dcm(s, &r, &uc, g, &rates);
                        })
                    }
                };
                covariance::step(method, &mut self.p, ts, &qc, &lins, &mut self.work);
                if let Some(phi) = phi {
                    let mut i = 0;
                    let eye = SMatrix::<f64, N, N>::identity();
                    *phi = integrator::step(method, &eye, ts, |_, y| {
                        let k = lins[i].apply(y);
                        i += 1;
                        k
                    });
                }
                // Exactly symmetric by construction (covariance.rs), so no symmetrisation.
                debug_assert_eq!(self.p, self.p.transpose());
                self.x = x;
                self.x.normalize();
            }
        }
        if let Origin::Filled { gap_s } = origin {
            self.add_fill_noise(u, gap_s);
        }
        if self.cfg.openshoe_bias_zeroing {
            self.x.bias_acc_m_s2 = Vector3::zeros();
            self.x.bias_gyro_rad_s = Vector3::zeros();
        }
        self.prev = *u;
    }

    /// The noise of a sample filled in by a straight line across a gap of `gap_s` (s), after
    /// the time update over it: the part of the motion the line misses, along the motion
    /// ([`crate::config::FilledSamples`]). A motion of frequency f and amplitude A departs from
    /// the chord across a gap T by up to A (1 − cos πfT) ≈ A (2πf)² T² / 8, so the missing rate
    /// and kinematic acceleration are that fraction k of the rate and acceleration at the
    /// sample, about their own axes (a swing's missing rotation is about its pitch axis, which
    /// the next stance's ZUPT observes through the tilt, not about the vertical). Added per
    /// sample as [`crate::config::ProcessNoise`] is: σ·Ts on the attitude and the velocity.
    fn add_fill_noise(&mut self, u: &ImuSample, gap_s: f64) {
        let f = &self.cfg.filled_samples;
        let w = std::f64::consts::TAU * f.bandwidth_hz;
        // `min` maps a NaN to 1 (the whole motion missing).
        let k = (w * w * gap_s * gap_s / 8.0).min(1.0);
        if k <= 0.0 {
            return;
        }
        let ts = self.cfg.sample_period_s;
        let r = self.x.r_nb();
        let rate = r * (u.gyro_rad_s - self.x.bias_gyro_rad_s) * (k * ts);
        let acc = (r * (u.acc_m_s2 - self.x.bias_acc_m_s2)
            + mechanization::gravity_ned(self.cfg.gravity_m_s2))
            * (k * ts);
        for (at, n) in [(ATT, rate), (VEL, acc)] {
            let add = n * n.transpose();
            for i in 0..3 {
                for j in 0..3 {
                    self.p[(at + i, at + j)] += add[(i, j)];
                }
            }
        }
    }

    /// Measurement update of the states at `idx` with innovation `y − ŷ` and measurement variances.
    fn update<const M: usize>(
        &mut self,
        idx: [usize; M],
        innov: SVector<f64, M>,
        r_var: SVector<f64, M>,
    ) -> Result<()> {
        let joseph = self.cfg.covariance_update == CovUpdate::Joseph;
        // eqs. (9), (11) or OpenShoe's (I − K H) P; H selects the states `idx`.
        let k =
            covariance::selection_update(&mut self.p, idx, &r_var, joseph).ok_or_else(|| {
                Error::Numerical("innovation covariance H P Hᵀ + R is not positive definite".into())
            })?;
        let dx: SVector<f64, N> = k * innov; // eq. (10)
        self.inject(dx.as_slice());
        Ok(())
    }

    fn inject(&mut self, dx: &[f64]) {
        let v3 = |o: usize| Vector3::new(dx[o], dx[o + 1], dx[o + 2]);
        self.x.pos_m += v3(POS);
        self.x.vel_m_s += v3(VEL);
        let eps = v3(ATT);
        match self.cfg.attitude_correction {
            AttitudeCorrection::Linear => {
                let r = (Matrix3::identity() - math::skew(&eps)) * self.x.r_nb();
                self.x.q_nb = math::quat_from_dcm(&r);
            }
            AttitudeCorrection::Exact => {
                self.x.q_nb = math::quat_exp(&-eps) * self.x.q_nb;
            }
        }
        self.x.normalize();
        if N == N15 {
            self.x.bias_acc_m_s2 += v3(BA);
            self.x.bias_gyro_rad_s += v3(BG);
        }
    }

    /// Aid with the configured stance measurements (ZUPT, ZARU or both) at sample `u`, then
    /// the height hold ([`Config::height_hold`]) if it is on.
    ///
    /// # Errors
    /// [`Error::Numerical`] if an innovation covariance cannot be factorised: the filter is
    /// unchanged when the ZUPT/ZARU update fails, and keeps that update when the height
    /// update fails.
    pub fn stance_update(&mut self, u: &ImuSample) -> Result<()> {
        let zr = self.cfg.zaru_sigma_rad_s.powi(2);
        let v = self.x.vel_m_s;
        let w = u.gyro_rad_s - self.x.bias_gyro_rad_s;
        // The rolling foot (Config::zupt_lever_arm_m); exactly σ² for the paper's L = 0.
        let zv = self.cfg.zupt_sigma_m_s.powi(2) + (self.cfg.zupt_lever_arm_m * w.norm()).powi(2);
        let zupt = self.cfg.zupt;
        let zaru = self.cfg.zaru && N == N15 && self.zaru_passes(&w, zr);
        match (zupt, zaru) {
            (true, false) => {
                self.update([VEL, VEL + 1, VEL + 2], -v, SVector::<f64, 3>::repeat(zv))
            }
            (false, true) => self.update([BG, BG + 1, BG + 2], w, SVector::<f64, 3>::repeat(zr)),
            (true, true) => self.update(
                [VEL, VEL + 1, VEL + 2, BG, BG + 1, BG + 2],
                SVector::<f64, 6>::new(-v.x, -v.y, -v.z, w.x, w.y, w.z),
                SVector::<f64, 6>::new(zv, zv, zv, zr, zr, zr),
            ),
            (false, false) => Ok(()),
        }?;
        self.height_update()
    }

    /// The stance-to-stance height constraint ([`Config::height_hold`]) at a stance sample.
    fn height_update(&mut self) -> Result<()> {
        let hh = self.cfg.height_hold;
        if hh.mode == HeightHold::Off {
            return Ok(());
        }
        let d = self.x.pos_m.z;
        let h = &mut self.hold;
        let onset = !h.stance_prev;
        h.stance_now = true;
        if onset {
            h.target_d_m = match hh.mode {
                HeightHold::Off => None,
                HeightHold::Level => Some(*h.first_d_m.get_or_insert(d)),
                HeightHold::Auto => h.last_d_m.filter(|last| (d - last).abs() < hh.step_m),
            };
        }
        let res = match h.target_d_m {
            Some(t) => self.update(
                [POS + 2],
                SVector::<f64, 1>::new(t - d),
                SVector::<f64, 1>::new(hh.sigma_m * hh.sigma_m),
            ),
            None => Ok(()),
        };
        self.hold.last_d_m = Some(self.x.pos_m.z);
        res
    }

    /// Does the ZARU innovation `w` (rad/s) pass [`Config::zaru_gate`], with ZARU variance
    /// `r_var` ((rad/s)²)? An innovation covariance that cannot be factorised fails the gate.
    fn zaru_passes(&self, w: &Vector3<f64>, r_var: f64) -> bool {
        let ZaruGate::Nis(limit) = self.cfg.zaru_gate else {
            return true;
        };
        let s =
            Matrix3::from_fn(|i, j| self.p[(BG + i, BG + j)] + if i == j { r_var } else { 0.0 });
        s.cholesky().is_some_and(|c| w.dot(&c.solve(w)) <= limit)
    }

    /// One sample: time update, then the stance update if `stance`.
    ///
    /// # Errors
    /// As [`Ekf::stance_update`]; the time update has happened by then.
    pub fn step(&mut self, u: &ImuSample, stance: bool) -> Result<()> {
        self.step_from(u, Origin::Measured, stance)
    }

    /// [`Ekf::step`] over a sample of the given [`Origin`].
    ///
    /// # Errors
    /// As [`Ekf::step`].
    pub fn step_from(&mut self, u: &ImuSample, origin: Origin, stance: bool) -> Result<()> {
        self.propagate_from(u, origin);
        if stance {
            self.stance_update(u)?;
        }
        Ok(())
    }
}

/// A filter with 9 or 15 error states, chosen by [`Config::bias_states`].
#[derive(Debug, Clone, Serialize, Deserialize)]
#[allow(clippy::large_enum_variant)] // boxing would put the filter state behind a pointer on the hot path
pub enum Filter {
    /// No bias states.
    Nine(Ekf<N9>),
    /// With bias states.
    Fifteen(Ekf<N15>),
}

impl Filter {
    /// A filter for `cfg` at `x0`, which holds at sample `first`.
    pub fn new(cfg: &Config, x0: NavState, first: ImuSample) -> Self {
        if cfg.bias_states {
            Filter::Fifteen(Ekf::new(cfg, x0, first))
        } else {
            Filter::Nine(Ekf::new(cfg, x0, first))
        }
    }

    /// One sample: time update, then the stance update if `stance`.
    ///
    /// # Errors
    /// [`Error::Numerical`] if a measurement update fails.
    #[inline]
    pub fn step(&mut self, u: &ImuSample, stance: bool) -> Result<()> {
        self.step_from(u, Origin::Measured, stance)
    }

    /// [`Filter::step`] over a sample of the given [`Origin`]: a filled one adds
    /// [`crate::config::FilledSamples`]' noise in the time update.
    ///
    /// # Errors
    /// As [`Filter::step`].
    #[inline]
    pub fn step_from(&mut self, u: &ImuSample, origin: Origin, stance: bool) -> Result<()> {
        match self {
            Filter::Nine(f) => f.step_from(u, origin, stance),
            Filter::Fifteen(f) => f.step_from(u, origin, stance),
        }
    }

    /// The state estimate.
    pub fn state(&self) -> &NavState {
        match self {
            Filter::Nine(f) => f.state(),
            Filter::Fifteen(f) => f.state(),
        }
    }

    /// The covariance as 15×15 (zero rows and columns for absent bias states).
    pub fn covariance15(&self) -> SMatrix<f64, N15, N15> {
        match self {
            Filter::Nine(f) => {
                let mut p = SMatrix::<f64, N15, N15>::zeros();
                p.fixed_view_mut::<N9, N9>(0, 0).copy_from(f.covariance());
                p
            }
            Filter::Fifteen(f) => *f.covariance(),
        }
    }

    /// Standard deviations of position N, E, D (m) and of yaw (rad).
    pub fn sigmas(&self) -> (Vector3<f64>, f64) {
        let d = |i: usize| match self {
            Filter::Nine(f) => f.covariance()[(i, i)],
            Filter::Fifteen(f) => f.covariance()[(i, i)],
        };
        (
            Vector3::new(d(POS).sqrt(), d(POS + 1).sqrt(), d(POS + 2).sqrt()),
            d(ATT + 2).sqrt(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrator::Method;
    use crate::portable::Portable;

    fn moving_sample() -> ImuSample {
        ImuSample::new(0.004, [0.3, -0.2, -9.7], [0.1, -0.3, 0.2])
    }

    /// Over one step with F = 0 (zero specific force, random-walk biases) the continuous Riccati
    /// equation integrated with Euler adds exactly the covariance that OpenShoe's discrete step
    /// (variant 2) adds: `Ts · (Ts σ²) = Ts² σ²` (equal up to rounding, relative 1e-14).
    /// Clipping-aware propagation: a sample at the accelerometer's range adds the configured
    /// noise to the velocity covariance (Ts² σ² per axis, as the process noise), one below it
    /// adds nothing, and the default (infinite ranges) never does.
    #[test]
    fn a_clipped_sample_adds_its_noise() {
        let mut cfg = Config::variant(2).unwrap();
        let x0 = NavState::default();
        let u0 = ImuSample::new(0.0, [0.0, 0.0, -9.8], [0.0; 3]);
        let vel_var = |cfg: &Config, acc_x: f64| {
            let mut f = Ekf::<15>::new(cfg, x0, u0);
            f.propagate(&ImuSample::new(
                cfg.sample_period_s,
                [acc_x, 0.0, -9.8],
                [0.0; 3],
            ));
            f.covariance()[(VEL + 1, VEL + 1)]
        };
        let plain = vel_var(&cfg, 78.0);
        cfg.clipping.acc_range_m_s2 = 78.0;
        cfg.clipping.acc_sigma_m_s2 = 50.0;
        let clipped = vel_var(&cfg, 78.0);
        let ts = cfg.sample_period_s;
        assert!(
            ((clipped - plain) - ts * ts * 2500.0).abs() < 1e-12,
            "{plain} {clipped}"
        );
        assert_eq!(
            vel_var(&cfg, 70.0),
            vel_var(&Config::variant(2).unwrap(), 70.0)
        );
    }

    /// A filled sample's noise lies along the motion: a level foot pitching at 5 rad/s about
    /// its y axis across a 0.1 s gap gets attitude variance about the pitch axis only,
    /// (Ts k |ω|)² with k = (2π·3 Hz)² (0.1 s)² / 8, and none about the vertical (yaw stays as
    /// a measured sample leaves it); the kinematic acceleration's variance lies along it. A
    /// measured sample, a zero gap and a zero bandwidth add nothing.
    #[test]
    fn a_filled_sample_adds_noise_along_the_motion() {
        let cfg = Config::variant(1).unwrap();
        let x0 = NavState::default();
        let g = cfg.gravity_m_s2;
        let u0 = ImuSample::new(0.0, [0.0, 0.0, -g], [0.0; 3]);
        let ts = cfg.sample_period_s;
        // Pitching at 5 rad/s; then 2 m/s² forward (north) on top of gravity, not turning.
        let pitching = ImuSample::new(ts, [0.0, 0.0, -g], [0.0, 5.0, 0.0]);
        let speeding = ImuSample::new(ts, [2.0, 0.0, -g], [0.0; 3]);
        let p_after = |cfg: &Config, u: &ImuSample, origin: Origin| {
            let mut f = Ekf::<9>::new(cfg, x0, u0);
            f.propagate_from(u, origin);
            *f.covariance()
        };
        let gap = Origin::Filled { gap_s: 0.1 };
        let w = std::f64::consts::TAU * 3.0;
        let k = w * w * 0.01 / 8.0;
        let tol = 1e-15;
        let d = p_after(&cfg, &pitching, gap) - p_after(&cfg, &pitching, Origin::Measured);
        assert!(
            (d[(ATT + 1, ATT + 1)] - (ts * k * 5.0).powi(2)).abs() < tol,
            "{d}"
        );
        assert!(
            d[(ATT, ATT)].abs() < tol && d[(ATT + 2, ATT + 2)].abs() < tol,
            "{d}"
        );
        let measured = p_after(&cfg, &speeding, Origin::Measured);
        let d = p_after(&cfg, &speeding, gap) - measured;
        assert!((d[(VEL, VEL)] - (ts * k * 2.0).powi(2)).abs() < tol, "{d}");
        assert!(d[(VEL + 1, VEL + 1)].abs() < tol && d[(VEL + 2, VEL + 2)].abs() < tol);
        assert!(
            d.fixed_view::<3, 3>(ATT, ATT).abs().max() < tol,
            "no rate, no attitude noise"
        );
        assert_eq!(
            p_after(&cfg, &speeding, Origin::Filled { gap_s: 0.0 }),
            measured
        );
        let mut off = cfg;
        off.filled_samples.bandwidth_hz = 0.0;
        assert_eq!(p_after(&off, &speeding, gap), measured);
    }

    #[test]
    fn discrete_continuous_noise_equivalence() {
        let mut d = Config::variant(2).unwrap();
        d.gravity_m_s2 = 9.81;
        let mut c = d;
        c.propagation = Propagation::Continuous;
        c.integrator = Method::Euler;
        let x0 = NavState::default();
        // f̃ = 0 and ω̃ = 0 ⇒ f_n = 0, so F has only the identity and R blocks; zero P makes F P = 0.
        let u0 = ImuSample::new(0.0, [0.0; 3], [0.0; 3]);
        let u1 = ImuSample::new(0.004, [0.0; 3], [0.0; 3]);
        let mut cfg0 = d;
        cfg0.initial_sigma = crate::config::InitialSigma {
            pos_m: 0.0,
            vel_m_s: 0.0,
            att_rad: 0.0,
            yaw_rad: 0.0,
            acc_bias_m_s2: 0.0,
            gyro_bias_rad_s: 0.0,
        };
        let mut c0 = c;
        c0.initial_sigma = cfg0.initial_sigma;
        let mut fd = Ekf::<15>::new(&cfg0, x0, u0);
        let mut fc = Ekf::<15>::new(&c0, x0, u0);
        fd.propagate(&u1);
        fc.propagate(&u1);
        let (pd, pc) = (fd.covariance(), fc.covariance());
        assert!(pd.norm() > 0.0);
        assert!((pd - pc).norm() <= 1e-14 * pd.norm(), "{pd}\n{pc}");
    }

    /// After any update P stays symmetric positive semi-definite and q stays a unit quaternion,
    /// for every variant.
    #[test]
    fn covariance_stays_spd_and_quaternion_unit() {
        for n in 1..=7 {
            let cfg = Config::variant(n).unwrap();
            let mut f = Filter::new(&cfg, NavState::default(), ImuSample::default());
            for k in 1..400 {
                let mut u = moving_sample();
                u.t_s = k as f64 * cfg.sample_period_s;
                u.gyro_rad_s *= (k as f64 * 0.05).psin();
                f.step(&u, k % 3 == 0).unwrap();
            }
            let p = f.covariance15();
            assert!((p - p.transpose()).norm() == 0.0);
            let eig = p.symmetric_eigenvalues();
            assert!(eig.min() > -1e-12 * eig.max(), "variant {n}: {eig}");
            assert!((f.state().q_nb.norm() - 1.0).abs() < 1e-12);
        }
    }

    /// The ZUPT pulls velocity towards zero and shrinks its variance.
    #[test]
    fn zupt_reduces_velocity() {
        let cfg = Config::variant(4).unwrap();
        let mut f = Ekf::<15>::new(
            &cfg,
            NavState {
                vel_m_s: Vector3::new(0.5, 0.0, 0.0),
                ..Default::default()
            },
            ImuSample::default(),
        );
        f.p[(VEL, VEL)] = 1.0;
        let p0 = f.p[(VEL, VEL)];
        f.stance_update(&ImuSample::default()).unwrap();
        assert!(f.x.vel_m_s.x.abs() < 0.01);
        assert!(f.p[(VEL, VEL)] < p0 * 1e-3);
    }

    /// The ZARU gate (χ² on the innovation ω − b̂_ω): a stance sample turning at 0.05 rad/s
    /// (ν ≈ 0.25 with σ_ZARU = 0.1 rad/s) aids the gyro bias as the ungated ZARU does; one turning
    /// at 1 rad/s (ν ≈ 100, a foot rolling over) leaves the bias untouched, and its ZUPT still
    /// stops the velocity.
    #[test]
    fn the_zaru_gate_skips_a_turning_foot_only() {
        let bias_after = |gate: ZaruGate, rate: f64| {
            let mut cfg = Config::variant(5).unwrap();
            cfg.zaru_gate = gate;
            let x0 = NavState {
                vel_m_s: Vector3::new(0.5, 0.0, 0.0),
                ..Default::default()
            };
            let mut f = Ekf::<15>::new(&cfg, x0, ImuSample::default());
            f.p[(VEL, VEL)] = 1.0;
            f.stance_update(&ImuSample::new(0.0, [0.0, 0.0, -9.8], [0.0, rate, 0.0]))
                .unwrap();
            assert!(f.x.vel_m_s.x.abs() < 0.01, "ZUPT applied");
            f.x.bias_gyro_rad_s.y
        };
        let gate = ZaruGate::Nis(14.16);
        assert_eq!(bias_after(gate, 0.05), bias_after(ZaruGate::Off, 0.05));
        assert!(bias_after(gate, 0.05) > 0.0);
        assert_eq!(bias_after(gate, 1.0), 0.0);
        assert!(bias_after(ZaruGate::Off, 1.0) > 0.0);
    }
}
