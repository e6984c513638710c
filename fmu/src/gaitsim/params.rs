//! GaitSim's parameters, each declared once: its row, how it is read from [`Settings`], and
//! how a value is checked and stored.

use super::{Settings, MAX_STRIDES, PRESET};
use crate::params::{int_of, real_of, Value};
use crate::variables::VarType;

/// GaitSim's parameters are rows of the FMUs' one parameter type.
pub(super) type Param = crate::params::Param<Settings>;

/// An Integer parameter in `lo..=hi`.
macro_rules! int {
    ($name:literal, $lo:expr, $hi:expr, $desc:literal, $($field:ident).+) => {
        Param {
            name: $name,
            ty: VarType::Integer,
            unit: None,
            description: $desc,
            get: |s| Value::Integer(s.$($field).+),
            set: |s, n, v| {
                let x = int_of(n, v)?;
                if !($lo..=$hi).contains(&x) {
                    return Err(format!("{n} = {x} refused: out of range {}..={}", $lo, $hi));
                }
                s.$($field).+ = x;
                Ok(())
            },
        }
    };
}

/// A Real parameter whose values pass `$ok`.
macro_rules! real {
    ($name:literal, $unit:expr, $ok:expr, $desc:literal, $($field:ident).+) => {
        Param {
            name: $name,
            ty: VarType::Real,
            unit: $unit,
            description: $desc,
            get: |s| Value::Real(s.$($field).+),
            set: |s, n, v| {
                let x = real_of(n, v)?;
                if !$ok(x) {
                    return Err(format!("{n} = {x} refused: out of range"));
                }
                s.$($field).+ = x;
                Ok(())
            },
        }
    };
}

fn speed_ok(v: f64) -> bool {
    v == 0.0 || (v.is_finite() && v > 0.0)
}
fn tilt_ok(v: f64) -> bool {
    v.is_finite() && v.abs() <= 180.0
}
fn unit_interval(v: f64) -> bool {
    (0.0..=1.0).contains(&v)
}
fn period_ok(v: f64) -> bool {
    v.is_finite() && v > 0.0 && v <= 1.0
}
/// A range: the preset's (−1) or a finite value > 0.
fn range_ok(v: f64) -> bool {
    v == PRESET || (v.is_finite() && v > 0.0)
}
/// An error parameter: the preset's (−1) or a finite value ≥ 0.
fn error_ok(v: f64) -> bool {
    v == PRESET || (v.is_finite() && v >= 0.0)
}

/// The parameters, value references from [`VR_PARAMS`] on, in this order. Adding one is one
/// line here (and a field of [`Settings`]).
#[rustfmt::skip]
pub(super) const PARAMS: [Param; 21] = [
    int!("scenario", 1, 6, "scenario: 1 straight, 2 rectangle, 3 figure8, 4 random, 5 stairs (10 steps of 0.17 m), 6 corridor (out and back, a U-turn on the spot; zupt simulate --scenario)", scenario),
    int!("strides", 1, MAX_STRIDES, "strides of the straight and random scenarios, each way of the corridor (1 to 5000)", strides),
    real!("speed", Some("m/s"), speed_ok, "gait speed (m/s): 0.5-2.0 walking, 2.5-4.0 running; 0 the default 1.3 m, 1.1 s walk", speed_m_s),
    int!("gait", 1, 2, "1 walk, 2 run (running needs a speed)", gait),
    int!("foot_motion", 1, 2, "1 planar, 2 natural (toe-out, inversion, sway, swing yaw, stride variation)", foot_motion),
    real!("harshness", None, unit_interval, "heel-strike harshness, 0 to 1", harshness),
    int!("imu", 1, 4, "IMU preset: 1 ideal, 2 bmi085, 3 adis16465-2, 4 3dm-gx2", imu),
    real!("sample_period", Some("s"), period_ok, "IMU sample period (s); the communication step must equal it", sample_period_s),
    int!("seed", 0, i32::MAX, "seed of the walk and (derived) of the IMU errors, >= 0", seed),
    real!("acc_noise_density", None, error_ok, "accelerometer white-noise density (m/s2/sqrt(Hz)) on all axes; -1: the preset's", errors.acc_noise_density),
    real!("gyro_noise_density", None, error_ok, "gyro white-noise density (rad/s/sqrt(Hz)) on all axes; -1: the preset's", errors.gyro_noise_density),
    real!("acc_turn_on_bias", Some("m/s2"), error_ok, "sigma of the accelerometer turn-on bias (m/s2) on all axes; -1: the preset's", errors.acc_turn_on_bias),
    real!("gyro_turn_on_bias", Some("rad/s"), error_ok, "sigma of the gyro turn-on bias (rad/s) on all axes; -1: the preset's", errors.gyro_turn_on_bias),
    real!("acc_bias_instability", Some("m/s2"), error_ok, "accelerometer bias instability (m/s2) on all axes; -1: the preset's", errors.acc_bias_instability),
    real!("gyro_bias_instability", Some("rad/s"), error_ok, "gyro bias instability (rad/s) on all axes; -1: the preset's", errors.gyro_bias_instability),
    real!("acc_range", Some("m/s2"), range_ok, "accelerometer range +- (m/s2), where it clips, on all axes; -1: the preset's", errors.acc_range),
    real!("gyro_range", Some("rad/s"), range_ok, "gyro range +- (rad/s), where it clips, on all axes; -1: the preset's", errors.gyro_range),
    int!("physics", 1, 2, "1 single rate (8 kHz), 2 multi-rate (8 kHz around heel strike and toe off, 4 kHz between; the default, as zupt simulate --physics)", physics),
    real!("mount_roll_deg", None, tilt_ok, "roll of the sensor's axes on the shoe (deg, within 180; zupt simulate --mount-tilt)", mount_roll_deg),
    real!("mount_pitch_deg", None, tilt_ok, "pitch of the sensor's axes on the shoe (deg, nose up positive, within 180)", mount_pitch_deg),
    real!("mount_yaw_deg", None, tilt_ok, "yaw of the sensor's axes on the shoe (deg, within 180)", mount_yaw_deg),
];
