//! Strapdown mechanization in the NED frame: the ODE of eq. (2) and OpenShoe's discrete step.

use nalgebra::{Matrix3, Quaternion, Vector3};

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
    let f = u.acc_m_s2 - x.bias_acc_m_s2;
    let w = u.gyro_rad_s - x.bias_gyro_rad_s;
    let mut out = *x;
    out.q_nb = x.q_nb * math::quat_exp(&(w * ts_s));
    out.normalize();
    // Normalised just above, so R comes straight from it.
    let r_nb = math::dcm_unit(&out.q_nb);
    let f_n = r_nb * f;
    let a = f_n + gravity_ned(g_m_s2);
    out.pos_m = x.pos_m + x.vel_m_s * ts_s + a * (0.5 * ts_s * ts_s);
    out.vel_m_s = x.vel_m_s + a * ts_s;
    (out, f_n, r_nb)
}
