//! Strapdown mechanization in the NED frame: the ODE of eq. (2) and OpenShoe's discrete step.

use nalgebra::{Matrix3, Quaternion, Vector3};

use crate::config::ForceAttitude;
use crate::math;
use crate::state::{ImuSample, NavState};

/// Gravity vector in NED (m/s²) for a magnitude `g_m_s2`.
#[inline]
pub fn gravity_ned(g_m_s2: f64) -> Vector3<f64> {
    Vector3::new(0.0, 0.0, g_m_s2)
}

/// Bias-model rates `1/τ` (1/s) per body axis; zero for a random walk.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct BiasRates {
    /// Accelerometer axes x, y, z (1/s).
    pub acc_per_s: Vector3<f64>,
    /// Gyro axes x, y, z (1/s).
    pub gyro_per_s: Vector3<f64>,
}

/// The time derivative `ẋ = f(x, u)` of eq. (2) with the bias models of eqs. (18)/(19):
/// `ṙ = v`, `v̇ = R_nb (f̃ − b_a) + g_n`, `q̇ = ½ q ⊗ (ω̃ − b_ω)`, `ḃ = −b/τ`.
#[inline]
pub fn derivative(x: &NavState, u: &ImuSample, g_m_s2: f64, rates: &BiasRates) -> NavState {
    derivative_with_dcm(x, &x.r_nb(), u, g_m_s2, rates)
}

/// [`derivative`] with `R_nb` of `x` already computed (`r_nb`), for callers that need it too.
#[inline]
pub fn derivative_with_dcm(
    x: &NavState,
    r_nb: &Matrix3<f64>,
    u: &ImuSample,
    g_m_s2: f64,
    rates: &BiasRates,
) -> NavState {
    let f = u.acc_m_s2 - x.bias_acc_m_s2;
    let w = u.gyro_rad_s - x.bias_gyro_rad_s;
    let qdot = x.q_nb * Quaternion::from_imag(w) * 0.5;
    NavState {
        pos_m: x.vel_m_s,
        vel_m_s: r_nb * f + gravity_ned(g_m_s2),
        q_nb: qdot,
        bias_acc_m_s2: -x.bias_acc_m_s2.component_mul(&rates.acc_per_s),
        bias_gyro_rad_s: -x.bias_gyro_rad_s.component_mul(&rates.gyro_per_s),
    }
}

/// OpenShoe's discrete navigation step for one sample (OpenShoe's `Navigation_equations.m`): compensate the sample with the
/// bias estimates, rotate the quaternion by the closed-form exponential of `ω Ts`, take R from the
/// new quaternion, `a = R f + g`, `p += Ts v + Ts²/2 a`, `v += Ts a`. Biases are held.
///
/// Returns the new state, the specific force in NED `R f` (m/s²) and the new `R_nb`, the last
/// two for the Jacobian.
#[inline]
pub fn openshoe_step(
    x: &NavState,
    u: &ImuSample,
    g_m_s2: f64,
    ts_s: f64,
) -> (NavState, Vector3<f64>, Matrix3<f64>) {
    discrete_step(x, u, g_m_s2, ts_s, ForceAttitude::End)
}

/// The discrete step of [`openshoe_step`] with the specific force rotated into NED by the
/// attitude `at` picks: [`ForceAttitude::End`] is OpenShoe's step exactly.
///
/// Returns the new state, the specific force in NED (m/s²) and the `R_nb` that rotated it.
#[inline]
pub fn discrete_step(
    x: &NavState,
    u: &ImuSample,
    g_m_s2: f64,
    ts_s: f64,
    at: ForceAttitude,
) -> (NavState, Vector3<f64>, Matrix3<f64>) {
    let f = u.acc_m_s2 - x.bias_acc_m_s2;
    let w = u.gyro_rad_s - x.bias_gyro_rad_s;
    let mut out = *x;
    out.q_nb = x.q_nb * math::quat_exp(&(w * ts_s));
    out.normalize();
    let r_nb = match at {
        // Normalised just above, so R comes straight from it.
        ForceAttitude::End => math::dcm_unit(&out.q_nb),
        ForceAttitude::Midpoint => {
            let mut mid = *x;
            mid.q_nb = x.q_nb * math::quat_exp(&(w * (0.5 * ts_s)));
            mid.normalize();
            math::dcm_unit(&mid.q_nb)
        }
    };
    let f_n = r_nb * f;
    let a = f_n + gravity_ned(g_m_s2);
    out.pos_m = x.pos_m + x.vel_m_s * ts_s + a * (0.5 * ts_s * ts_s);
    out.vel_m_s = x.vel_m_s + a * ts_s;
    (out, f_n, r_nb)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::portable::Portable;

    /// A body turning at a constant rate ω about its z axis under a constant body-frame force
    /// f (no gravity) gains the velocity `∫ R(t) f dt = (|f|/ω)(sin ωT, 1 − cos ωT, 0)`.
    /// OpenShoe's end-attitude rule is first order in Ts: its error leads by ½ Ts ω × f per
    /// step. The midpoint rule is second order: halving Ts quarters its error.
    #[test]
    fn midpoint_force_attitude_is_second_order() {
        let (w, f, t_end): (f64, f64, f64) = (8.0, 20.0, 0.5);
        let exact = Vector3::new((w * t_end).psin(), 1.0 - (w * t_end).pcos(), 0.0) * (f / w);
        let err = |n: usize, at: ForceAttitude| {
            let ts = t_end / n as f64;
            let u = ImuSample {
                t_s: 0.0,
                acc_m_s2: Vector3::new(f, 0.0, 0.0),
                gyro_rad_s: Vector3::new(0.0, 0.0, w),
            };
            let mut x = NavState::default();
            for _ in 0..n {
                x = discrete_step(&x, &u, 0.0, ts, at).0;
            }
            (x.vel_m_s - exact).norm()
        };
        let (end1, end2) = (err(125, ForceAttitude::End), err(250, ForceAttitude::End));
        let (mid1, mid2) = (
            err(125, ForceAttitude::Midpoint),
            err(250, ForceAttitude::Midpoint),
        );
        // First order: the error halves with Ts. The lead ½ Ts ω × f turns with the body, so it
        // sums to ½ Ts ω |f| |∫R dt| = Ts |f| sin(ωT/2): 0.073 m/s at Ts = 4 ms.
        assert!((end1 / end2 - 2.0).abs() < 0.05, "{end1} {end2}");
        let lead = 0.004 * f * (0.5 * w * t_end).psin();
        assert!((end1 - lead).abs() < 0.01 * lead, "{end1} {lead}");
        // Second order, and far smaller.
        assert!((mid1 / mid2 - 4.0).abs() < 0.1, "{mid1} {mid2}");
        assert!(mid1 < end1 / 100.0, "{mid1} {end1}");
    }
}
