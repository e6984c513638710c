//! The navigation state (eq. 1b), its error-state offsets, and IMU samples (eq. 1a).

use nalgebra::{Matrix3, Quaternion, Vector3};

use crate::integrator::OdeState;
use crate::math;

/// Offset of the position error δr (m, NED) in the error state and covariance.
pub const POS: usize = 0;
/// Offset of the velocity error δv (m/s, NED).
pub const VEL: usize = 3;
/// Offset of the attitude error ε (rad, NED small angles; `R_true = (I − [ε×]) R̂`).
pub const ATT: usize = 6;
/// Offset of the accelerometer-bias error δb_a (m/s², body frame).
pub const BA: usize = 9;
/// Offset of the gyro-bias error δb_ω (rad/s, body frame).
pub const BG: usize = 12;
/// Error-state size without biases (OpenShoe's default model).
pub const N9: usize = 9;
/// Error-state size with both bias triads.
pub const N15: usize = 15;

/// Names of the 15 error states, in offset order (as the observability JSON keys).
pub const STATE_NAMES: [&str; 15] = [
    "r_n", "r_e", "r_d", "v_n", "v_e", "v_d", "roll", "pitch", "yaw", "b_ax", "b_ay", "b_az",
    "b_gx", "b_gy", "b_gz",
];

/// One IMU sample: time and the two body-frame triads.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ImuSample {
    /// Time stamp (s).
    pub t_s: f64,
    /// Specific force in the IMU body frame (m/s²).
    pub acc_m_s2: Vector3<f64>,
    /// Angular rate of the body frame w.r.t. the navigation frame, in the body frame (rad/s).
    pub gyro_rad_s: Vector3<f64>,
}

impl ImuSample {
    /// A sample from time (s), specific force (m/s²) and angular rate (rad/s).
    pub fn new(t_s: f64, acc_m_s2: [f64; 3], gyro_rad_s: [f64; 3]) -> Self {
        Self {
            t_s,
            acc_m_s2: Vector3::from(acc_m_s2),
            gyro_rad_s: Vector3::from(gyro_rad_s),
        }
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.t_s.is_finite()
            && self.acc_m_s2.iter().all(|v| v.is_finite())
            && self.gyro_rad_s.iter().all(|v| v.is_finite())
    }

    /// Linear interpolation `self + c (next − self)` of the triads, for Runge-Kutta nodes (paper, Remark 2).
    #[inline]
    pub fn lerp(&self, next: &ImuSample, c: f64) -> ImuSample {
        ImuSample {
            t_s: self.t_s + c * (next.t_s - self.t_s),
            acc_m_s2: self.acc_m_s2 + (next.acc_m_s2 - self.acc_m_s2) * c,
            gyro_rad_s: self.gyro_rad_s + (next.gyro_rad_s - self.gyro_rad_s) * c,
        }
    }
}

/// Where a sample came from: the sensor, or the reader's interpolation over lost samples.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub enum Origin {
    /// Read from the sensor.
    #[default]
    Measured,
    /// Interpolated by the reader across a gap of lost samples ([`crate::gaps`]); the filter
    /// adds [`crate::config::FilledSamples`]' noise over it.
    Filled {
        /// The gap between the two rows read on either side (s).
        gap_s: f64,
    },
}

/// The total navigation state x of eq. (1b).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct NavState {
    /// Position in NED (m).
    pub pos_m: Vector3<f64>,
    /// Velocity in NED (m/s).
    pub vel_m_s: Vector3<f64>,
    /// Attitude quaternion rotating body vectors into NED (Hamilton, scalar first).
    pub q_nb: Quaternion<f64>,
    /// Accelerometer bias, body frame (m/s²): measured = true + bias.
    pub bias_acc_m_s2: Vector3<f64>,
    /// Gyro bias, body frame (rad/s): measured = true + bias.
    pub bias_gyro_rad_s: Vector3<f64>,
}

impl Default for NavState {
    fn default() -> Self {
        Self {
            pos_m: Vector3::zeros(),
            vel_m_s: Vector3::zeros(),
            q_nb: Quaternion::identity(),
            bias_acc_m_s2: Vector3::zeros(),
            bias_gyro_rad_s: Vector3::zeros(),
        }
    }
}

impl NavState {
    /// R_nb of the attitude.
    #[inline]
    pub fn r_nb(&self) -> Matrix3<f64> {
        math::dcm(&self.q_nb)
    }

    /// Roll, pitch, yaw (rad).
    pub fn euler_rad(&self) -> Vector3<f64> {
        math::euler_from_dcm(&self.r_nb())
    }

    /// Normalise the quaternion (after integration or a correction).
    #[inline]
    pub fn normalize(&mut self) {
        let n = self.q_nb.norm();
        if n > 0.0 {
            self.q_nb /= n;
        }
    }

    /// `self ⊞ δx`: add an error-state vector (`R ← Exp(−ε) R`, exact rotation).
    pub fn boxplus(&self, dx: &[f64]) -> NavState {
        let v3 = |o: usize| Vector3::new(dx[o], dx[o + 1], dx[o + 2]);
        let mut out = *self;
        out.pos_m += v3(POS);
        out.vel_m_s += v3(VEL);
        out.q_nb = math::quat_exp(&-v3(ATT)) * self.q_nb;
        if dx.len() >= N15 {
            out.bias_acc_m_s2 += v3(BA);
            out.bias_gyro_rad_s += v3(BG);
        }
        out.normalize();
        out
    }

    /// `self ⊟ other`: the error state δx with `self = other ⊞ δx` (15 entries).
    pub fn boxminus(&self, other: &NavState) -> [f64; N15] {
        let mut dx = [0.0; N15];
        let put = |dx: &mut [f64; N15], o: usize, v: Vector3<f64>| {
            dx[o] = v.x;
            dx[o + 1] = v.y;
            dx[o + 2] = v.z;
        };
        put(&mut dx, POS, self.pos_m - other.pos_m);
        put(&mut dx, VEL, self.vel_m_s - other.vel_m_s);
        let d = self.q_nb.normalize() * other.q_nb.normalize().conjugate();
        put(&mut dx, ATT, -crate::math::quat_log(&d));
        put(&mut dx, BA, self.bias_acc_m_s2 - other.bias_acc_m_s2);
        put(&mut dx, BG, self.bias_gyro_rad_s - other.bias_gyro_rad_s);
        dx
    }
}

impl OdeState for NavState {
    #[inline]
    fn add_scaled(&self, terms: &[(f64, &Self)]) -> Self {
        let mut o = *self;
        for &(a, d) in terms {
            if a != 0.0 {
                o.pos_m += d.pos_m * a;
                o.vel_m_s += d.vel_m_s * a;
                o.q_nb.coords += d.q_nb.coords * a;
                o.bias_acc_m_s2 += d.bias_acc_m_s2 * a;
                o.bias_gyro_rad_s += d.bias_gyro_rad_s * a;
            }
        }
        o
    }
}

impl crate::integrator::OdeStateInPlace for NavState {
    #[inline]
    fn axpy(&mut self, a: f64, d: &Self) {
        self.pos_m += d.pos_m * a;
        self.vel_m_s += d.vel_m_s * a;
        self.q_nb.coords += d.q_nb.coords * a;
        self.bias_acc_m_s2 += d.bias_acc_m_s2 * a;
        self.bias_gyro_rad_s += d.bias_gyro_rad_s * a;
    }
    #[inline]
    fn set_axpy(&mut self, base: &Self, a: f64, d: &Self) {
        *self = *base;
        self.axpy(a, d);
    }
}
