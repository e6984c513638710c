//! IMU error model, independent of the physics: turns true specific force (m/s²) and angular
//! rate (rad/s) in the IMU body frame into sensor output.
//!
//! Per internal sample (rate [`ImuModel::internal_rate_hz`], point samples of the truth):
//! `y = (I + S + M) x + b + G f` (scale factor S, misalignment M, gyro g-sensitivity G), where the
//! bias b is the turn-on bias plus a random walk, a first-order Gauss-Markov process and
//! flicker (bias-instability) noise, then white noise, then the analog range (saturation); then the
//! sensor's low-pass (second-order Butterworth, −3 dB at the bandwidth) at the internal rate;
//! then output at the output data rate by averaging decimation, plain subsampling (aliasing) or
//! a given FIR; then quantisation (LSB) and the output range. Every effect has its own switch in
//! [`Effects`]; all randomness comes from one seed. Every error parameter of the list in
//! [`TriadErrors`] is per axis ([`PerAxis`]).

use nalgebra::{Matrix3, Vector3};
use rand::distr::Distribution;
use rand::{Rng, SeedableRng};
use zupt_core::portable::Portable;

use crate::normal::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// One true IMU sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrueImu {
    /// Time (s).
    pub t_s: f64,
    /// True specific force, body frame (m/s²).
    pub f_b: Vector3<f64>,
    /// True angular rate, body frame (rad/s).
    pub w_b: Vector3<f64>,
}

/// A parameter with its own value for each sensor axis x, y, z (body frame of the IMU).
///
/// In TOML either one number, which every axis takes, or an array of three: `noise_density =
/// 1e-3` or `noise_density = [1e-3, 1.2e-3, 0.9e-3]`. Serialised as the array.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerAxis(pub [f64; 3]);

impl PerAxis {
    /// The same value on every axis.
    pub const fn all(v: f64) -> Self {
        PerAxis([v; 3])
    }

    /// As a vector (x, y, z).
    pub fn vector(&self) -> Vector3<f64> {
        Vector3::from(self.0)
    }
}

impl From<f64> for PerAxis {
    fn from(v: f64) -> Self {
        PerAxis::all(v)
    }
}

impl Serialize for PerAxis {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        self.0.serialize(s)
    }
}

impl<'de> Deserialize<'de> for PerAxis {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> serde::de::Visitor<'de> for V {
            type Value = PerAxis;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number or an array of three numbers (x, y, z)")
            }
            fn visit_f64<E: serde::de::Error>(self, v: f64) -> std::result::Result<PerAxis, E> {
                Ok(PerAxis::all(v))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> std::result::Result<PerAxis, E> {
                Ok(PerAxis::all(v as f64))
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> std::result::Result<PerAxis, E> {
                Ok(PerAxis::all(v as f64))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> std::result::Result<PerAxis, A::Error> {
                let mut out = [0.0; 3];
                for (i, o) in out.iter_mut().enumerate() {
                    *o = seq
                        .next_element()?
                        .ok_or_else(|| serde::de::Error::invalid_length(i, &self))?;
                }
                if seq.next_element::<f64>()?.is_some() {
                    return Err(serde::de::Error::invalid_length(4, &self));
                }
                Ok(PerAxis(out))
            }
        }
        d.deserialize_any(V)
    }
}

/// Error parameters of one sensor triad. The [`PerAxis`] ones have a value per axis (each axis
/// also draws its own random values); range, LSB and bandwidth are the triad's.
/// Units: those of the sensor (m/s² for the accelerometer, rad/s for the gyro).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TriadErrors {
    /// σ of the turn-on bias drawn per run and axis (unit).
    pub turn_on_bias: PerAxis,
    /// White-noise density N (unit/√Hz): per-sample σ = N·√f_s.
    pub noise_density: PerAxis,
    /// Bias random-walk density K (unit/s/√Hz = unit/√s per √s): `b += K √Δt w`.
    pub random_walk_density: PerAxis,
    /// First-order Gauss-Markov bias σ (unit).
    pub gm_sigma: PerAxis,
    /// Its correlation time τ (s).
    pub gm_tau_s: PerAxis,
    /// Bias instability B (unit): flicker (1/f) bias noise, whose Allan deviation is flat at
    /// `0.664·B`. Modelled as a sum of [`FLICKER_COMPONENTS`] first-order Gauss-Markov
    /// processes with correlation times spaced two per decade from `τ_max/1000` to `τ_max`
    /// ([`TriadErrors::bias_instability_tau_s`]), of equal σ calibrated so that the Allan
    /// deviation is `0.664·B` (within a few per cent) from about `τ_max/300` to `τ_max/2`.
    pub bias_instability: PerAxis,
    /// `τ_max` of the bias instability: the long end of its flat Allan floor (s).
    pub bias_instability_tau_s: PerAxis,
    /// σ of the scale-factor error (fraction, per axis).
    pub scale_factor: PerAxis,
    /// σ of the cross-axis misalignment angles (rad) of each output axis: the two off-diagonal
    /// elements of row i of the misalignment matrix draw with σᵢ.
    pub misalignment_rad: PerAxis,
    /// Measurement range ± (unit); saturation clamps to it.
    pub range: f64,
    /// Quantisation step, one LSB (unit).
    pub lsb: f64,
    /// −3 dB bandwidth of the sensor's low-pass (Hz).
    pub bandwidth_hz: f64,
}

impl Default for TriadErrors {
    fn default() -> Self {
        Self {
            turn_on_bias: PerAxis::all(0.0),
            noise_density: PerAxis::all(0.0),
            random_walk_density: PerAxis::all(0.0),
            gm_sigma: PerAxis::all(0.0),
            gm_tau_s: PerAxis::all(100.0),
            bias_instability: PerAxis::all(0.0),
            bias_instability_tau_s: PerAxis::all(100.0),
            scale_factor: PerAxis::all(0.0),
            misalignment_rad: PerAxis::all(0.0),
            range: f64::INFINITY,
            lsb: 0.0,
            bandwidth_hz: f64::INFINITY,
        }
    }
}

/// On/off switch of every effect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Effects {
    /// Turn-on bias.
    pub turn_on_bias: bool,
    /// White noise.
    pub white_noise: bool,
    /// Bias random walk.
    pub random_walk: bool,
    /// Gauss-Markov bias.
    pub gauss_markov: bool,
    /// Bias instability.
    pub bias_instability: bool,
    /// Scale-factor error.
    pub scale_factor: bool,
    /// Cross-axis misalignment.
    pub misalignment: bool,
    /// Gyro g-sensitivity.
    pub g_sensitivity: bool,
    /// Low-pass at the bandwidth.
    pub low_pass: bool,
    /// Quantisation.
    pub quantization: bool,
    /// Saturation.
    pub saturation: bool,
}

impl Default for Effects {
    fn default() -> Self {
        Self {
            turn_on_bias: true,
            white_noise: true,
            random_walk: true,
            gauss_markov: true,
            bias_instability: true,
            scale_factor: true,
            misalignment: true,
            g_sensitivity: true,
            low_pass: true,
            quantization: true,
            saturation: true,
        }
    }
}

/// How the internal samples become output samples.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Decimation {
    /// Mean of each block of internal samples.
    Average,
    /// Every D-th internal sample (aliases).
    Subsample,
    /// The given FIR taps at the internal rate, then every D-th sample.
    Fir(Vec<f64>),
}

/// A whole IMU.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImuModel {
    /// Preset name this model started from.
    pub name: String,
    /// Accelerometer triad (m/s²).
    pub acc: TriadErrors,
    /// Gyro triad (rad/s).
    pub gyro: TriadErrors,
    /// σ of the elements of row i (gyro axis i) of the g-sensitivity matrix ((rad/s) per (m/s²)).
    pub g_sensitivity: PerAxis,
    /// Internal sample rate (Hz); must divide the truth rate.
    pub internal_rate_hz: f64,
    /// Output data rate (Hz); must divide the internal rate.
    pub output_rate_hz: f64,
    /// Decimation from internal to output rate.
    pub decimation: Decimation,
    /// Effect switches.
    pub effects: Effects,
}

impl Default for ImuModel {
    fn default() -> Self {
        ImuModel::preset("ideal").expect("ideal exists")
    }
}

/// Preset names.
pub const PRESETS: [&str; 4] = ["ideal", "bmi085", "adis16465-2", "3dm-gx2"];

const G0: f64 = 9.80665;
const DEG: f64 = std::f64::consts::PI / 180.0;

impl ImuModel {
    /// A preset by name: `ideal`, `bmi085`, `adis16465-2`, `3dm-gx2`.
    ///
    /// # Errors
    /// [`Error::Config`] for an unknown name.
    pub fn preset(name: &str) -> Result<ImuModel> {
        let none = Effects {
            turn_on_bias: false,
            white_noise: false,
            random_walk: false,
            gauss_markov: false,
            bias_instability: false,
            scale_factor: false,
            misalignment: false,
            g_sensitivity: false,
            low_pass: false,
            quantization: false,
            saturation: false,
        };
        Ok(match name {
            // No error of any kind: point samples of the truth.
            "ideal" => ImuModel {
                name: name.into(),
                acc: TriadErrors::default(),
                gyro: TriadErrors::default(),
                g_sensitivity: PerAxis::all(0.0),
                internal_rate_hz: 2000.0,
                output_rate_hz: 2000.0,
                decimation: Decimation::Subsample,
                effects: none,
            },
            // Bosch BMI085. Ranges and LSBs from the datasheet (±8 g at 4096 LSB/g, ±500 °/s at
            // 65.536 LSB/(°/s)), gyro ODR 2000 Hz with 532 Hz bandwidth, accelerometer bandwidth
            // 353 Hz (paper). Unverified: noise densities (gyro 0.014 °/s/√Hz, accel 140 µg/√Hz),
            // turn-on biases, bias instability, random walk, scale factor, misalignment,
            // g-sensitivity, and the internal rate of 8 kHz.
            "bmi085" => ImuModel {
                name: name.into(),
                acc: TriadErrors {
                    turn_on_bias: PerAxis::all(0.02 * G0),
                    noise_density: PerAxis::all(140e-6 * G0),
                    random_walk_density: PerAxis::all(1e-4),
                    bias_instability: PerAxis::all(40e-6 * G0),
                    scale_factor: PerAxis::all(0.005),
                    misalignment_rad: PerAxis::all(0.5 * DEG),
                    range: 8.0 * G0,
                    lsb: G0 / 4096.0,
                    bandwidth_hz: 353.0,
                    ..Default::default()
                },
                gyro: TriadErrors {
                    turn_on_bias: PerAxis::all(1.0 * DEG),
                    noise_density: PerAxis::all(0.014 * DEG),
                    random_walk_density: PerAxis::all(1e-5),
                    bias_instability: PerAxis::all(3.0 * DEG / 3600.0),
                    scale_factor: PerAxis::all(0.005),
                    misalignment_rad: PerAxis::all(0.5 * DEG),
                    range: 500.0 * DEG,
                    lsb: DEG / 65.536,
                    bandwidth_hz: 532.0,
                    ..Default::default()
                },
                g_sensitivity: PerAxis::all(0.1 * DEG / G0),
                internal_rate_hz: 8000.0,
                output_rate_hz: 2000.0,
                decimation: Decimation::Average,
                effects: Effects::default(),
            },
            // Analog Devices ADIS16465-2: ±500 °/s, ±8 g, ARW 0.15 °/√h, 2000 SPS internal with
            // decimation, 40 LSB/(°/s) and 4000 LSB/g at 16 bit, accelerometer bandwidth ~600 Hz
            // (paper). Unverified: gyro in-run bias stability 2 °/h, accel noise 23 µg/√Hz, gyro
            // bandwidth 550 Hz, turn-on biases, scale factor, misalignment, g-sensitivity.
            "adis16465-2" => ImuModel {
                name: name.into(),
                acc: TriadErrors {
                    turn_on_bias: PerAxis::all(2e-3 * G0),
                    noise_density: PerAxis::all(23e-6 * G0),
                    random_walk_density: PerAxis::all(2e-5),
                    bias_instability: PerAxis::all(3.6e-6 * G0),
                    scale_factor: PerAxis::all(0.001),
                    misalignment_rad: PerAxis::all(0.05 * DEG),
                    range: 8.0 * G0,
                    lsb: G0 / 4000.0,
                    bandwidth_hz: 600.0,
                    ..Default::default()
                },
                gyro: TriadErrors {
                    turn_on_bias: PerAxis::all(0.2 * DEG),
                    noise_density: PerAxis::all(0.15 / 60.0 * DEG),
                    random_walk_density: PerAxis::all(1e-6),
                    bias_instability: PerAxis::all(2.0 * DEG / 3600.0),
                    scale_factor: PerAxis::all(0.001),
                    misalignment_rad: PerAxis::all(0.05 * DEG),
                    range: 500.0 * DEG,
                    lsb: DEG / 40.0,
                    bandwidth_hz: 550.0,
                    ..Default::default()
                },
                g_sensitivity: PerAxis::all(0.01 * DEG / G0),
                internal_rate_hz: 2000.0,
                output_rate_hz: 2000.0,
                decimation: Decimation::Average,
                effects: Effects::default(),
            },
            // MicroStrain 3DM-GX2 as in the OpenShoe recording: 250 Hz output, ±18 g, ±1200 °/s.
            // Unverified: everything else (noise 0.17 °/s and 0.4 mg RMS-equivalent densities,
            // 100 Hz bandwidth, 1 kHz internal rate, 16-bit LSBs over the range).
            "3dm-gx2" => ImuModel {
                name: name.into(),
                acc: TriadErrors {
                    turn_on_bias: PerAxis::all(5e-3 * G0),
                    noise_density: PerAxis::all(80e-6 * G0),
                    random_walk_density: PerAxis::all(5e-5),
                    bias_instability: PerAxis::all(20e-6 * G0),
                    scale_factor: PerAxis::all(0.002),
                    misalignment_rad: PerAxis::all(0.1 * DEG),
                    range: 18.0 * G0,
                    lsb: 36.0 * G0 / 65536.0,
                    bandwidth_hz: 100.0,
                    ..Default::default()
                },
                gyro: TriadErrors {
                    turn_on_bias: PerAxis::all(0.2 * DEG),
                    noise_density: PerAxis::all(0.017 * DEG),
                    random_walk_density: PerAxis::all(5e-6),
                    bias_instability: PerAxis::all(18.0 * DEG / 3600.0),
                    scale_factor: PerAxis::all(0.002),
                    misalignment_rad: PerAxis::all(0.1 * DEG),
                    range: 1200.0 * DEG,
                    lsb: 2400.0 * DEG / 65536.0,
                    bandwidth_hz: 100.0,
                    ..Default::default()
                },
                g_sensitivity: PerAxis::all(0.05 * DEG / G0),
                internal_rate_hz: 1000.0,
                output_rate_hz: 250.0,
                decimation: Decimation::Average,
                effects: Effects::default(),
            },
            _ => {
                return Err(Error::Config {
                    field: "imu".into(),
                    message: format!("unknown preset `{name}` (one of {})", PRESETS.join(", ")),
                })
            }
        })
    }

    /// A model from a TOML file's text: `preset = "NAME"` (default `ideal`) then any key overrides.
    ///
    /// # Errors
    /// [`Error::Parse`] naming the file, line and key.
    pub fn from_toml(text: &str, path: &std::path::Path) -> Result<ImuModel> {
        let perr = |line: usize, field: String, message: String| Error::Parse {
            path: path.to_path_buf(),
            line,
            field,
            message,
        };
        let mut user: toml::Table = toml::from_str(text).map_err(|e: toml::de::Error| {
            let line = zupt_core::toml_lines::line_of_error(text, &e);
            perr(line, "toml".into(), e.message().to_string())
        })?;
        let preset = match user.remove("preset") {
            Some(toml::Value::String(s)) => s,
            Some(v) => {
                return Err(perr(
                    crate::find_key_line(text, "preset"),
                    "preset".into(),
                    format!("{v} is not a preset name"),
                ))
            }
            None => "ideal".into(),
        };
        let base = ImuModel::preset(&preset).map_err(|e| {
            perr(
                crate::find_key_line(text, "preset"),
                "preset".into(),
                e.to_string(),
            )
        })?;
        check_per_axis_shapes(&user, text, path)?;
        let mut merged = toml::Table::try_from(&base).expect("model serialises");
        crate::merge_tables(&mut merged, user);
        let m: ImuModel = toml::from_str(&toml::to_string(&merged).expect("serialises")).map_err(
            |e: toml::de::Error| {
                let msg = e.message().to_string();
                let key = msg.split('`').nth(1).unwrap_or("imu").to_string();
                perr(crate::find_key_line(text, &key), key, msg)
            },
        )?;
        m.validate().map_err(|e| match e {
            Error::Config { field, message } => perr(field_line(text, &field), field, message),
            other => other,
        })?;
        Ok(m)
    }

    /// Set the output rate (Hz), raising the internal rate where the output rate does not
    /// divide it (the decimation takes whole samples).
    ///
    /// # Errors
    /// [`Error::Config`] for a rate that is not finite and positive, or a model that is then
    /// invalid.
    pub fn set_output_rate(&mut self, rate_hz: f64) -> Result<()> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(Error::Config {
                field: "output_rate_hz".into(),
                message: format!("{rate_hz} out of range: must be finite and > 0"),
            });
        }
        self.output_rate_hz = rate_hz;
        let d = self.internal_rate_hz / rate_hz;
        if (d - d.round()).abs() > 1e-9 || d < 1.0 {
            self.internal_rate_hz = rate_hz * (self.internal_rate_hz / rate_hz).ceil().max(1.0);
        }
        self.validate()
    }

    /// Check rates and values.
    ///
    /// # Errors
    /// [`Error::Config`] naming the field.
    pub fn validate(&self) -> Result<()> {
        let bad = |f: &str, m: String| {
            Err(Error::Config {
                field: f.into(),
                message: m,
            })
        };
        if !(self.internal_rate_hz.is_finite() && self.internal_rate_hz > 0.0) {
            return bad(
                "internal_rate_hz",
                format!("{} must be > 0", self.internal_rate_hz),
            );
        }
        if let Decimation::Fir(taps) = &self.decimation {
            if taps.is_empty() || taps.len() > 100_000 {
                return bad(
                    "decimation.fir",
                    format!("{} taps: give 1 to 100000", taps.len()),
                );
            }
            if let Some(t) = taps.iter().find(|t| !t.is_finite()) {
                return bad("decimation.fir", format!("tap {t} is not finite"));
            }
            let sum: f64 = taps.iter().sum();
            if sum.abs() < 1e-6 {
                return bad(
                    "decimation.fir",
                    format!("the taps sum to {sum}: a filter without DC gain outputs zeros"),
                );
            }
        }
        if !(self.output_rate_hz.is_finite() && self.output_rate_hz > 0.0) {
            return bad(
                "output_rate_hz",
                format!("{} must be > 0", self.output_rate_hz),
            );
        }
        let d = self.internal_rate_hz / self.output_rate_hz;
        if (d - d.round()).abs() > 1e-9 || d.round() < 1.0 {
            return bad(
                "output_rate_hz",
                format!(
                    "{} Hz must divide the internal rate {} Hz",
                    self.output_rate_hz, self.internal_rate_hz
                ),
            );
        }
        let axes = ["x", "y", "z"];
        let per_axis = |f: &str, v: &PerAxis, positive: bool| -> Result<()> {
            for (a, x) in axes.iter().zip(v.0) {
                let ok = if positive {
                    !x.is_nan() && x > 0.0
                } else {
                    x.is_finite() && x >= 0.0
                };
                if !ok {
                    let need = if positive { "> 0" } else { "finite and >= 0" };
                    return bad(f, format!("{x} on axis {a} must be {need}"));
                }
            }
            Ok(())
        };
        per_axis("g_sensitivity", &self.g_sensitivity, false)?;
        for (n, t) in [("acc", &self.acc), ("gyro", &self.gyro)] {
            for (k, v) in [
                ("turn_on_bias", &t.turn_on_bias),
                ("noise_density", &t.noise_density),
                ("random_walk_density", &t.random_walk_density),
                ("gm_sigma", &t.gm_sigma),
                ("bias_instability", &t.bias_instability),
                ("scale_factor", &t.scale_factor),
                ("misalignment_rad", &t.misalignment_rad),
            ] {
                per_axis(&format!("{n}.{k}"), v, false)?;
            }
            for (k, v) in [
                ("gm_tau_s", &t.gm_tau_s),
                ("bias_instability_tau_s", &t.bias_instability_tau_s),
            ] {
                per_axis(&format!("{n}.{k}"), v, true)?;
            }
            if !(t.lsb.is_finite() && t.lsb >= 0.0) {
                return bad(
                    &format!("{n}.lsb"),
                    format!("{} must be finite and >= 0", t.lsb),
                );
            }
            for (k, v) in [("range", t.range), ("bandwidth_hz", t.bandwidth_hz)] {
                if v.is_nan() || v <= 0.0 {
                    return bad(&format!("{n}.{k}"), format!("{v} must be > 0"));
                }
            }
        }
        Ok(())
    }

    /// Run the model over truth sampled at `truth_rate_hz` (which the internal rate must divide).
    ///
    /// # Errors
    /// [`Error::Config`] for rates that do not divide, or an invalid model.
    pub fn apply(
        &self,
        truth: &[TrueImu],
        truth_rate_hz: f64,
        seed: u64,
    ) -> Result<Vec<zupt_core::ImuSample>> {
        let mut s = ImuStream::new(self, truth_rate_hz, seed)?;
        let mut out = Vec::with_capacity(truth.len() / s.truth_per_output() + 1);
        out.extend(truth.iter().filter_map(|tr| s.push(tr)));
        Ok(out)
    }

    /// Samples of `samples` (this model's output) that sit at the range of the accelerometer
    /// and of the gyro, on any axis: what its saturation clipped. Zero without saturation.
    pub fn clipped(&self, samples: &[zupt_core::ImuSample]) -> Clipped {
        let mut c = Clipped {
            samples: samples.len(),
            ..Clipped::default()
        };
        if !self.effects.saturation {
            return c;
        }
        let at = |v: &Vector3<f64>, r: f64| v.iter().any(|x| x.abs() >= r);
        for s in samples {
            c.acc += usize::from(at(&s.acc_m_s2, self.acc.range));
            c.gyro += usize::from(at(&s.gyro_rad_s, self.gyro.range));
        }
        c
    }

    /// A warning naming the fix when `c` counts clipped samples, `None` otherwise (the caller
    /// names the sensor).
    pub fn clipped_warning(&self, c: &Clipped) -> Option<String> {
        if c.acc == 0 && c.gyro == 0 {
            return None;
        }
        let pct = |k: usize| 100.0 * k as f64 / c.samples.max(1) as f64;
        let mut parts = Vec::new();
        if c.acc > 0 {
            parts.push(format!(
                "{} samples ({:.2} %) at the accelerometer's ±{:.1} m/s²",
                c.acc,
                pct(c.acc),
                self.acc.range
            ));
        }
        if c.gyro > 0 {
            parts.push(format!(
                "{} ({:.2} %) at the gyro's ±{:.2} rad/s",
                c.gyro,
                pct(c.gyro),
                self.gyro.range
            ));
        }
        Some(format!(
            "the walk drives the sensor past its range, {}: the model clips them as the sensor would; for a larger range, an --imu FILE.toml with `range` under [acc] or [gyro]",
            parts.join(", ")
        ))
    }

    pub(super) fn finish(&self, t: f64, a: Vector3<f64>, g: Vector3<f64>) -> zupt_core::ImuSample {
        let q = |v: Vector3<f64>, t: &TriadErrors| {
            v.map(|x| {
                let mut y = x;
                if self.effects.quantization && t.lsb > 0.0 {
                    y = (y / t.lsb).round() * t.lsb;
                }
                if self.effects.saturation {
                    y = y.clamp(-t.range, t.range);
                }
                y
            })
        };
        zupt_core::ImuSample {
            t_s: t,
            acc_m_s2: q(a, &self.acc),
            gyro_rad_s: q(g, &self.gyro),
        }
    }
}

/// Output samples that saturation clipped ([`ImuModel::clipped`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Clipped {
    /// Samples looked at.
    pub samples: usize,
    /// Samples with an accelerometer axis at its range.
    pub acc: usize,
    /// Samples with a gyro axis at its range.
    pub gyro: usize,
}

mod noise;
mod stream;
mod toml_checks;

pub use noise::*;
pub use stream::ImuStream;
use toml_checks::*;

#[cfg(test)]
mod tests;
