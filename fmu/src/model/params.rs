//! The estimator's parameters, each declared once ([`PARAMS`]): a Real parameter on a field
//! of [`zupt_core::Config`] is one line of the `real!` macro.

use zupt_core::config::{ForceAttitude, HeightHold, ZaruGate};
use zupt_core::detector::DetectorKind;

use super::Model;
use crate::params::{
    count, finite, finite_nonneg, finite_pos, int_of, real_of, time_constant, Param, Value,
};
use crate::variables::VarType;

/// The rolling-foot lever arm: finite, at least 0 and at most a foot's length.
fn lever_arm(name: &str, v: f64) -> Result<f64, String> {
    let v = finite_nonneg(name, v)?;
    if v > 1.0 {
        return Err(format!(
            "{name} = {v} refused: at most 1 m (a foot's length)"
        ));
    }
    Ok(v)
}

/// The code of a detector in the `detector` enumeration.
pub fn detector_code(k: DetectorKind) -> i32 {
    match k {
        DetectorKind::Shoe => 1,
        DetectorKind::Are => 2,
        DetectorKind::Mv => 3,
        DetectorKind::Mag => 4,
        DetectorKind::Adaptive => 5,
        DetectorKind::External => 0,
    }
}

/// A Real parameter on the field `path` of the model's [`zupt_core::Config`], checked by
/// `check` (a `fn(&str, f64) -> Result<f64, String>`).
macro_rules! real {
    ($name:literal, $unit:expr, $check:ident, $desc:literal, $($path:tt)+) => {
        Param {
            name: $name,
            ty: VarType::Real,
            unit: $unit,
            description: $desc,
            get: |m| Value::Real(m.knobs.$($path)+),
            set: |m, n, v| {
                m.knobs.$($path)+ = $check(n, real_of(n, v)?)?;
                Ok(())
            },
        }
    };
}

const M: Option<&str> = Some("m");
const M_S: Option<&str> = Some("m/s");
const M_S2: Option<&str> = Some("m/s2");
const RAD: Option<&str> = Some("rad");
const RAD_S: Option<&str> = Some("rad/s");
const S: Option<&str> = Some("s");

/// Every parameter, in value-reference order (after the inputs and outputs).
pub static PARAMS: &[Param<Model>] = &[
    Param {
        name: "variant",
        ty: VarType::Integer,
        unit: None,
        description: "the paper's software variant, 1 to 7",
        get: |m| Value::Integer(m.variant),
        set: |m, n, v| {
            let v = int_of(n, v)?;
            if !(1..=7).contains(&v) {
                return Err(format!("{n} = {v} refused: must be 1 to 7"));
            }
            m.variant = v;
            Ok(())
        },
    },
    real!("sample_period", S, finite_pos, "IMU sample period Ts (s); the communication step must equal it", sample_period_s),
    real!("gravity", M_S2, finite_pos, "gravity magnitude g (m/s²)", gravity_m_s2),
    Param {
        name: "detector",
        ty: VarType::Enumeration,
        unit: None,
        description: "stance detector: 5 ADAPTIVE (default: SHOE with a threshold from its own distribution), or at the fixed threshold 1 SHOE, 2 ARE, 3 MV, 4 MAG",
        get: |m| Value::Integer(detector_code(m.knobs.detector.kind)),
        set: |m, n, v| {
            m.knobs.detector.kind = match int_of(n, v)? {
                1 => DetectorKind::Shoe,
                2 => DetectorKind::Are,
                3 => DetectorKind::Mv,
                4 => DetectorKind::Mag,
                5 => DetectorKind::Adaptive,
                v => {
                    return Err(format!(
                        "{n} = {v} refused: 1 SHOE, 2 ARE, 3 MV, 4 MAG, 5 ADAPTIVE"
                    ))
                }
            };
            Ok(())
        },
    },
    real!("detector_threshold", None, finite_pos, "fixed detectors' threshold γ (stance when the statistic is below it); the adaptive detector sets its own", detector.threshold),
    Param {
        name: "detector_window",
        ty: VarType::Integer,
        unit: None,
        description: "fixed detectors' window W (samples); outputs lag the inputs by W-1 samples",
        get: |m| Value::Integer(m.knobs.detector.window as i32),
        set: |m, n, v| {
            m.knobs.detector.window = count(n, int_of(n, v)?, zupt_core::detector::MAX_WINDOW)?;
            Ok(())
        },
    },
    real!("detector_window_s", S, finite_nonneg, "adaptive detector's window as a duration (s), W = round(detector_window_s/sample_period); 0 uses detector_window", detector.adaptive.window_s),
    real!("detector_history", S, finite_pos, "adaptive detector's history (s) from which it takes its threshold", detector.adaptive.history_s),
    real!("detector_sigma_acc", M_S2, finite_pos, "detector accelerometer noise σ_a (m/s²)", detector.sigma_acc_m_s2),
    real!("detector_sigma_gyro", RAD_S, finite_pos, "detector gyro noise σ_ω (rad/s)", detector.sigma_gyro_rad_s),
    real!("initial_heading", RAD, finite, "initial heading (rad)", initial_heading_rad),
    Param {
        name: "alignment_samples",
        ty: VarType::Integer,
        unit: None,
        description: "samples averaged for the initial roll and pitch",
        get: |m| Value::Integer(m.knobs.alignment_samples as i32),
        set: |m, n, v| {
            m.knobs.alignment_samples =
                count(n, int_of(n, v)?, zupt_core::config::MAX_ALIGNMENT_SAMPLES)?;
            Ok(())
        },
    },
    real!("process_noise_acc", M_S2, finite_nonneg, "accelerometer process noise σ per sample (m/s²)", process_noise.acc_m_s2),
    real!("process_noise_gyro", RAD_S, finite_nonneg, "gyro process noise σ per sample (rad/s)", process_noise.gyro_rad_s),
    real!("process_noise_acc_bias", M_S2, finite_nonneg, "accelerometer-bias driving noise σ per sample (m/s²)", process_noise.acc_bias_m_s2),
    real!("process_noise_gyro_bias", RAD_S, finite_nonneg, "gyro-bias driving noise σ per sample (rad/s)", process_noise.gyro_bias_rad_s),
    real!("zupt_sigma", M_S, finite_pos, "ZUPT measurement σ per axis (m/s)", zupt_sigma_m_s),
    real!("zaru_sigma", RAD_S, finite_pos, "ZARU measurement σ per axis (rad/s)", zaru_sigma_rad_s),
    real!("initial_sigma_pos", M, finite_nonneg, "initial position σ (m)", initial_sigma.pos_m),
    real!("initial_sigma_vel", M_S, finite_nonneg, "initial velocity σ (m/s)", initial_sigma.vel_m_s),
    real!("initial_sigma_att", RAD, finite_nonneg, "initial roll and pitch σ (rad)", initial_sigma.att_rad),
    real!("initial_sigma_acc_bias", M_S2, finite_nonneg, "initial accelerometer-bias σ (m/s²)", initial_sigma.acc_bias_m_s2),
    real!("initial_sigma_gyro_bias", RAD_S, finite_nonneg, "initial gyro-bias σ (rad/s)", initial_sigma.gyro_bias_rad_s),
    real!("gm_tau_acc_x", S, time_constant, "Gauss-Markov time constant, accelerometer x (s; variants 6, 7)", gm_tau_acc_s[0]),
    real!("gm_tau_acc_y", S, time_constant, "Gauss-Markov time constant, accelerometer y (s; variants 6, 7)", gm_tau_acc_s[1]),
    real!("gm_tau_acc_z", S, time_constant, "Gauss-Markov time constant, accelerometer z (s; variants 6, 7)", gm_tau_acc_s[2]),
    real!("gm_tau_gyro_x", S, time_constant, "Gauss-Markov time constant, gyro x (s; variants 6, 7)", gm_tau_gyro_s[0]),
    real!("gm_tau_gyro_y", S, time_constant, "Gauss-Markov time constant, gyro y (s; variants 6, 7)", gm_tau_gyro_s[1]),
    real!("gm_tau_gyro_z", S, time_constant, "Gauss-Markov time constant, gyro z (s; variants 6, 7)", gm_tau_gyro_s[2]),
    Param {
        name: "openshoe_bias_zeroing",
        ty: VarType::Boolean,
        unit: None,
        description: "OpenShoe's quirk: zero the bias estimates after every time update",
        get: |m| Value::Boolean(m.knobs.openshoe_bias_zeroing),
        set: |m, n, v| match v {
            Value::Boolean(b) => {
                m.knobs.openshoe_bias_zeroing = b;
                Ok(())
            }
            _ => Err(format!("{n} is a Boolean variable")),
        },
    },
    real!("initial_sigma_yaw", RAD, finite_nonneg, "initial yaw σ (rad)", initial_sigma.yaw_rad),
    real!("detector_stance_margin", None, finite_nonneg, "adaptive detector: how far below the split of its history the threshold is put (decades of the statistic)", detector.adaptive.stance_margin_decades),
    Param {
        name: "zaru_gate",
        ty: VarType::Real,
        unit: None,
        description: "ZARU gate (variants 5-7): a stance sample's ZARU is skipped when its innovation's normalised square exceeds this chi-square limit (3 degrees of freedom; 14.16 is 99.7 %); 0: no gate, as the paper's variants",
        get: |m| {
            Value::Real(match m.knobs.zaru_gate {
                ZaruGate::Off => 0.0,
                ZaruGate::Nis(g) => g,
            })
        },
        set: |m, n, v| {
            let g = finite_nonneg(n, real_of(n, v)?)?;
            m.knobs.zaru_gate = if g == 0.0 {
                ZaruGate::Off
            } else {
                ZaruGate::Nis(g)
            };
            Ok(())
        },
    },
    real!("zupt_lever_arm", M, lever_arm, "rolling-foot lever arm L (m): ZUPT variance zupt_sigma² + (L·|ω|)²; 0 is the paper's ZUPT, `zupt run`'s default is 0.1", zupt_lever_arm_m),
    Param {
        name: "height_hold",
        ty: VarType::Integer,
        unit: None,
        description: "stance-to-stance height constraint: 0 off (default), 1 level (every stance at the first one's height), 2 auto (at the previous stance's height unless they differ by height_hold_step)",
        get: |m| {
            Value::Integer(match m.knobs.height_hold.mode {
                HeightHold::Off => 0,
                HeightHold::Level => 1,
                HeightHold::Auto => 2,
            })
        },
        set: |m, n, v| {
            m.knobs.height_hold.mode = match int_of(n, v)? {
                0 => HeightHold::Off,
                1 => HeightHold::Level,
                2 => HeightHold::Auto,
                v => return Err(format!("{n} = {v} refused: 0 off, 1 level, 2 auto")),
            };
            Ok(())
        },
    },
    real!("height_hold_sigma", M, finite_pos, "σ of the stance height of height_hold (m)", height_hold.sigma_m),
    real!("height_hold_step", M, finite_pos, "height_hold auto: smallest height change between stances that is a step (m)", height_hold.step_m),
    Param {
        name: "process_noise_acc_vertical",
        ty: VarType::Real,
        unit: M_S2,
        description: "accelerometer process noise σ per sample on the navigation frame's down axis (m/s²); negative (the default, the paper): process_noise_acc on every axis; `zupt run`'s default is 0.5 with process_noise_acc = 1.5",
        get: |m| Value::Real(m.knobs.process_noise.acc_vertical_m_s2.unwrap_or(-1.0)),
        set: |m, n, v| {
            let v = real_of(n, v)?;
            m.knobs.process_noise.acc_vertical_m_s2 = if v < 0.0 {
                None
            } else {
                Some(finite_nonneg(n, v)?)
            };
            Ok(())
        },
    },
    Param {
        name: "force_attitude",
        ty: VarType::Integer,
        unit: None,
        description: "attitude that rotates each sample's specific force: 0 the end of the interval (default, OpenShoe's and the paper's), 1 its middle (`zupt run`'s default)",
        get: |m| {
            Value::Integer(match m.knobs.force_attitude {
                ForceAttitude::End => 0,
                ForceAttitude::Midpoint => 1,
            })
        },
        set: |m, n, v| {
            m.knobs.force_attitude = match int_of(n, v)? {
                0 => ForceAttitude::End,
                1 => ForceAttitude::Midpoint,
                v => return Err(format!("{n} = {v} refused: 0 end, 1 midpoint")),
            };
            Ok(())
        },
    },
];
