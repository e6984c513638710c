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
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, StandardNormal};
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
            let line = e
                .span()
                .map(|s| text[..s.start.min(text.len())].lines().count().max(1))
                .unwrap_or(1);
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
        self.validate()?;
        let step = truth_rate_hz / self.internal_rate_hz;
        if (step - step.round()).abs() > 1e-9 || step.round() < 1.0 {
            return Err(Error::Config {
                field: "internal_rate_hz".into(),
                message: format!(
                    "{} Hz must divide the truth rate {truth_rate_hz} Hz",
                    self.internal_rate_hz
                ),
            });
        }
        let step = step.round() as usize;
        let d = (self.internal_rate_hz / self.output_rate_hz).round() as usize;
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let e = &self.effects;
        // The bias-instability components beyond the first draw from their own streams, derived
        // from the seed (splitmix64 constants), so that they leave the main stream alone.
        let sub = |k: u64| {
            seed.wrapping_add(k.wrapping_mul(0x9E37_79B9_7F4A_7C15)) ^ 0xBF58_476D_1CE4_E5B9
        };
        let mut acc = TriadState::new(&self.acc, e, self.internal_rate_hz, &mut rng, sub(1));
        let mut gyr = TriadState::new(&self.gyro, e, self.internal_rate_hz, &mut rng, sub(2));
        let gs = if e.g_sensitivity {
            Matrix3::from_fn(|i, _| self.g_sensitivity.0[i] * rng.sample::<f64, _>(StandardNormal))
        } else {
            Matrix3::zeros()
        };
        let mut out = Vec::with_capacity(truth.len() / (step * d) + 1);
        let fir = match &self.decimation {
            Decimation::Fir(t) => Some(t.clone()),
            _ => None,
        };
        let mut hist_a: Vec<Vector3<f64>> = Vec::new();
        let mut hist_g: Vec<Vector3<f64>> = Vec::new();
        let mut block = (Vector3::zeros(), Vector3::zeros(), 0usize);
        for (j, tr) in truth.iter().step_by(step).enumerate() {
            let a = acc.sample(&tr.f_b, Vector3::zeros(), &mut rng);
            let g = gyr.sample(&tr.w_b, gs * tr.f_b, &mut rng);
            let (a, g) = match &fir {
                Some(taps) => {
                    hist_a.insert(0, a);
                    hist_g.insert(0, g);
                    hist_a.truncate(taps.len());
                    hist_g.truncate(taps.len());
                    let fa = hist_a
                        .iter()
                        .zip(taps)
                        .fold(Vector3::zeros(), |s, (x, w)| s + x * *w);
                    let fg = hist_g
                        .iter()
                        .zip(taps)
                        .fold(Vector3::zeros(), |s, (x, w)| s + x * *w);
                    (fa, fg)
                }
                None => (a, g),
            };
            match self.decimation {
                Decimation::Average => {
                    block.0 += a;
                    block.1 += g;
                    block.2 += 1;
                    if block.2 == d {
                        let (sa, sg) = (block.0 / d as f64, block.1 / d as f64);
                        out.push(self.finish(tr.t_s, sa, sg));
                        block = (Vector3::zeros(), Vector3::zeros(), 0);
                    }
                }
                Decimation::Subsample | Decimation::Fir(_) => {
                    if (j + 1) % d == 0 {
                        out.push(self.finish(tr.t_s, a, g));
                    }
                }
            }
        }
        Ok(out)
    }

    fn finish(&self, t: f64, a: Vector3<f64>, g: Vector3<f64>) -> zupt_core::ImuSample {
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

/// The [`PerAxis`] keys of a triad table.
const PER_AXIS_KEYS: [&str; 9] = [
    "turn_on_bias",
    "noise_density",
    "random_walk_density",
    "gm_sigma",
    "gm_tau_s",
    "bias_instability",
    "bias_instability_tau_s",
    "scale_factor",
    "misalignment_rad",
];

/// The line of a dotted field (`gyro.gm_tau_s`) in TOML text: the key inside its `[table]`
/// section (or at the top for an undotted one); line 1 if it is not written there.
fn field_line(text: &str, field: &str) -> usize {
    let (table, key) = field.rsplit_once('.').unwrap_or(("", field));
    let mut current = String::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim();
        if let Some(h) = l.strip_prefix('[').and_then(|h| h.strip_suffix(']')) {
            current = h.trim().to_string();
        } else if current == table
            && l.strip_prefix(key)
                .is_some_and(|r| r.trim_start().starts_with('='))
        {
            return i + 1;
        }
    }
    1
}

/// Every [`PerAxis`] value the user wrote is a number or an array of three numbers.
fn check_per_axis_shapes(user: &toml::Table, text: &str, path: &std::path::Path) -> Result<()> {
    let ok = |v: &toml::Value| match v {
        toml::Value::Float(_) | toml::Value::Integer(_) => true,
        toml::Value::Array(a) => {
            a.len() == 3
                && a.iter()
                    .all(|x| matches!(x, toml::Value::Float(_) | toml::Value::Integer(_)))
        }
        _ => false,
    };
    let mut fields: Vec<(String, &toml::Value)> = Vec::new();
    if let Some(v) = user.get("g_sensitivity") {
        fields.push(("g_sensitivity".into(), v));
    }
    for t in ["acc", "gyro"] {
        if let Some(toml::Value::Table(tab)) = user.get(t) {
            for k in PER_AXIS_KEYS {
                if let Some(v) = tab.get(k) {
                    fields.push((format!("{t}.{k}"), v));
                }
            }
        }
    }
    for (field, v) in fields {
        if !ok(v) {
            return Err(Error::Parse {
                path: path.to_path_buf(),
                line: field_line(text, &field),
                message: format!("{v} is not a number or an array of three numbers (axes x, y, z)"),
                field,
            });
        }
    }
    Ok(())
}

/// Second-order Butterworth low-pass as a biquad (bilinear transform with pre-warping).
#[derive(Debug, Clone, Copy)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
    x: [Vector3<f64>; 2],
    y: [Vector3<f64>; 2],
}

impl Biquad {
    fn new(fc: f64, fs: f64) -> Biquad {
        let k = (std::f64::consts::PI * fc / fs).tan();
        let q = std::f64::consts::FRAC_1_SQRT_2;
        let n = 1.0 / (1.0 + k / q + k * k);
        let b0 = k * k * n;
        Biquad {
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k * k - 1.0) * n, (1.0 - k / q + k * k) * n],
            x: [Vector3::zeros(); 2],
            y: [Vector3::zeros(); 2],
        }
    }
    fn run(&mut self, x: Vector3<f64>) -> Vector3<f64> {
        let y = x * self.b[0] + self.x[0] * self.b[1] + self.x[1] * self.b[2]
            - self.y[0] * self.a[0]
            - self.y[1] * self.a[1];
        self.x = [x, self.x[0]];
        self.y = [y, self.y[0]];
        y
    }
}

/// Decades spanned by the correlation times of the bias-instability processes.
const FLICKER_DECADES: i32 = 3;
/// Number of Gauss-Markov processes that make up the bias instability (two per decade).
pub const FLICKER_COMPONENTS: usize = 2 * FLICKER_DECADES as usize + 1;

/// Allan variance at averaging time `t` of a first-order Gauss-Markov process of unit σ and
/// correlation time `tc`: `(tc/t)² (2t/tc − 3 + 4e^(−t/tc) − e^(−2t/tc))`.
fn gm_allan_variance(t: f64, tc: f64) -> f64 {
    let x = t / tc;
    (2.0 * x - 3.0 + 4.0 * (-x).exp() - (-2.0 * x).exp()) / (x * x)
}

/// Correlation time of bias-instability component `k` relative to `τ_max`.
fn flicker_tau_ratio(k: usize) -> f64 {
    10f64.powf(-(k as f64) / 2.0)
}

/// σ of each bias-instability component per unit of B: the Allan deviation of the sum,
/// averaged (as a variance, over log-spaced times) across `3 τ_min … τ_max/2`, is `0.664 B`.
/// Scale-free, so one number serves every `τ_max`.
pub(crate) fn flicker_sigma_per_b() -> f64 {
    let (lo, hi) = (3.0 * 10f64.powi(-FLICKER_DECADES), 0.5);
    let n = 60;
    let mean = (0..=n)
        .map(|i| {
            let t = lo * (hi / lo).powf(i as f64 / n as f64);
            (0..FLICKER_COMPONENTS)
                .map(|k| gm_allan_variance(t, flicker_tau_ratio(k)))
                .sum::<f64>()
        })
        .sum::<f64>()
        / (n + 1) as f64;
    0.664 / mean.sqrt()
}

struct TriadState {
    p: TriadErrors,
    e: Effects,
    transform: Matrix3<f64>,
    turn_on: Vector3<f64>,
    rw: Vector3<f64>,
    gm: Vector3<f64>,
    /// The bias-instability components; component 0 draws from the main stream, the others
    /// from `flicker_rng`, so the other effects' realisations do not depend on them.
    bi: [Vector3<f64>; FLICKER_COMPONENTS],
    flicker_rng: Option<rand::rngs::StdRng>,
    /// Per-sample σ of the random-walk increment, per axis.
    rw_step: Vector3<f64>,
    /// Per-sample decay and driving σ of the Gauss-Markov and bias-instability processes.
    phi_gm: Vector3<f64>,
    gm_drive: Vector3<f64>,
    phi_bi: [Vector3<f64>; FLICKER_COMPONENTS],
    bi_drive: [Vector3<f64>; FLICKER_COMPONENTS],
    /// Per-sample σ of the white noise, per axis.
    white: Vector3<f64>,
    lpf: Option<Biquad>,
    started: bool,
}

fn randn3(rng: &mut impl Rng) -> Vector3<f64> {
    Vector3::new(
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
        rng.sample(StandardNormal),
    )
}

impl TriadState {
    fn new(p: &TriadErrors, e: &Effects, fs: f64, rng: &mut impl Rng, flicker_seed: u64) -> Self {
        // Draws happen whether or not an effect is on, so switching one effect leaves the
        // realisation of the others unchanged.
        let turn_on = randn3(rng).component_mul(&p.turn_on_bias.vector());
        let sf = randn3(rng).component_mul(&p.scale_factor.vector());
        let mis = Matrix3::from_fn(|i, j| {
            if i == j {
                0.0
            } else {
                p.misalignment_rad.0[i] * Distribution::<f64>::sample(&StandardNormal, rng)
            }
        });
        let gm = randn3(rng).component_mul(&p.gm_sigma.vector());
        let bi_sigma = p.bias_instability.vector() * flicker_sigma_per_b();
        let bi0 = randn3(rng).component_mul(&bi_sigma);
        let mut transform = Matrix3::identity();
        if e.scale_factor {
            transform += Matrix3::from_diagonal(&sf);
        }
        if e.misalignment {
            transform += mis;
        }
        let lpf = if e.low_pass && p.bandwidth_hz.is_finite() && p.bandwidth_hz < fs / 2.0 {
            Some(Biquad::new(p.bandwidth_hz, fs))
        } else {
            None
        };
        let dt = 1.0 / fs;
        // Exact discretisations of the first-order processes, per axis.
        let decay = |tau: &PerAxis| tau.vector().map(|t| (-dt / t).exp());
        let phi_gm = decay(&p.gm_tau_s);
        let drive = |sigma: Vector3<f64>, phi: &Vector3<f64>| {
            sigma.zip_map(phi, |s, f| s * (1.0 - f * f).sqrt())
        };
        let phi_bi: [Vector3<f64>; FLICKER_COMPONENTS] = std::array::from_fn(|k| {
            decay(&PerAxis(
                p.bias_instability_tau_s.0.map(|t| t * flicker_tau_ratio(k)),
            ))
        });
        let flicker_on = e.bias_instability && p.bias_instability.0.iter().any(|&b| b > 0.0);
        let mut flicker_rng = flicker_on.then(|| rand::rngs::StdRng::seed_from_u64(flicker_seed));
        let bi = std::array::from_fn(|k| match (k, flicker_rng.as_mut()) {
            (0, _) => bi0,
            (_, Some(r)) => randn3(r).component_mul(&bi_sigma),
            (_, None) => Vector3::zeros(),
        });
        TriadState {
            p: *p,
            e: *e,
            transform,
            turn_on,
            rw: Vector3::zeros(),
            gm,
            bi,
            rw_step: p.random_walk_density.vector() * dt.sqrt(),
            gm_drive: drive(p.gm_sigma.vector(), &phi_gm),
            bi_drive: std::array::from_fn(|k| drive(bi_sigma, &phi_bi[k])),
            phi_gm,
            phi_bi,
            flicker_rng,
            white: p.noise_density.vector() * fs.sqrt(),
            lpf,
            started: false,
        }
    }

    fn sample(
        &mut self,
        x: &Vector3<f64>,
        extra: Vector3<f64>,
        rng: &mut impl Rng,
    ) -> Vector3<f64> {
        let (p, e) = (&self.p, &self.e);
        // Bias processes advance first (exact discretisations).
        let w_rw = randn3(rng);
        let w_gm = randn3(rng);
        let w_bi = randn3(rng);
        let w_n = randn3(rng);
        self.rw += w_rw.component_mul(&self.rw_step);
        self.gm = self.gm.component_mul(&self.phi_gm) + w_gm.component_mul(&self.gm_drive);
        self.bi[0] =
            self.bi[0].component_mul(&self.phi_bi[0]) + w_bi.component_mul(&self.bi_drive[0]);
        if let Some(r) = self.flicker_rng.as_mut() {
            for k in 1..FLICKER_COMPONENTS {
                let w = randn3(r);
                self.bi[k] =
                    self.bi[k].component_mul(&self.phi_bi[k]) + w.component_mul(&self.bi_drive[k]);
            }
        }
        let mut y = self.transform * x + extra;
        if e.turn_on_bias {
            y += self.turn_on;
        }
        if e.random_walk {
            y += self.rw;
        }
        if e.gauss_markov {
            y += self.gm;
        }
        if e.bias_instability {
            for b in &self.bi {
                y += b;
            }
        }
        if e.white_noise {
            y += w_n.component_mul(&self.white);
        }
        if e.saturation {
            y = y.map(|v| v.clamp(-p.range, p.range));
        }
        if let Some(f) = self.lpf.as_mut() {
            if !self.started {
                // Start the filter in steady state on the first sample (no turn-on transient).
                f.x = [y; 2];
                f.y = [y; 2];
                self.started = true;
            }
            y = f.run(y);
        }
        y
    }
}

/// Overlapping Allan deviation of a rate signal `y` sampled at `fs` Hz, at cluster times `m/fs`.
pub fn allan_deviation(y: &[f64], fs: f64, m: usize) -> f64 {
    let n = y.len();
    assert!(2 * m < n, "record too short");
    let mut c = vec![0.0; n + 1];
    for i in 0..n {
        c[i + 1] = c[i] + y[i];
    }
    let tau = m as f64 / fs;
    let mut s = 0.0;
    let k = n - 2 * m + 1;
    for i in 0..k {
        let d = (c[i + 2 * m] - 2.0 * c[i + m] + c[i]) / m as f64;
        s += d * d;
    }
    let _ = tau;
    (s / (2.0 * k as f64)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn still(n: usize, fs: f64) -> Vec<TrueImu> {
        (0..n)
            .map(|k| TrueImu {
                t_s: k as f64 / fs,
                f_b: Vector3::new(0.0, 0.0, -G0),
                w_b: Vector3::zeros(),
            })
            .collect()
    }

    fn only(e: impl Fn(&mut Effects)) -> Effects {
        let mut x = ImuModel::preset("ideal").unwrap().effects;
        e(&mut x);
        x
    }

    fn model(tr: TriadErrors, effects: Effects, fs: f64) -> ImuModel {
        ImuModel {
            name: "test".into(),
            acc: tr,
            gyro: tr,
            g_sensitivity: PerAxis::all(0.0),
            internal_rate_hz: fs,
            output_rate_hz: fs,
            decimation: Decimation::Subsample,
            effects,
        }
    }

    /// White noise of density N has Allan deviation N/√τ: slope −½, value N at τ = 1 s (IEEE 952).
    #[test]
    fn allan_recovers_white_noise_density() {
        let fs = 100.0;
        let nd = 0.01;
        let m = model(
            TriadErrors {
                noise_density: PerAxis::all(nd),
                ..Default::default()
            },
            only(|e| e.white_noise = true),
            fs,
        );
        let out = m.apply(&still(720_000, fs), fs, 1).unwrap();
        let y: Vec<f64> = out.iter().map(|s| s.gyro_rad_s.x).collect();
        let a1 = allan_deviation(&y, fs, 100);
        let a10 = allan_deviation(&y, fs, 1000);
        assert!((a1 / nd - 1.0).abs() < 0.05, "N read {a1}, set {nd}");
        let slope = (a10 / a1).log10();
        assert!((slope + 0.5).abs() < 0.05, "slope {slope}");
    }

    /// A bias random walk of density K has Allan deviation K·√(τ/3): slope +½, value K at τ = 3 s.
    #[test]
    fn allan_recovers_random_walk_density() {
        let fs = 100.0;
        let k = 1e-3;
        let m = model(
            TriadErrors {
                random_walk_density: PerAxis::all(k),
                ..Default::default()
            },
            only(|e| e.random_walk = true),
            fs,
        );
        let out = m.apply(&still(720_000, fs), fs, 2).unwrap();
        for axis in 0..3 {
            let y: Vec<f64> = out.iter().map(|s| s.gyro_rad_s[axis]).collect();
            let a3 = allan_deviation(&y, fs, 300);
            let a30 = allan_deviation(&y, fs, 3000);
            assert!((a3 / k - 1.0).abs() < 0.05, "K read {a3}, set {k}");
            let slope = (a30 / a3).log10();
            assert!((slope - 0.5).abs() < 0.05, "slope {slope}");
        }
    }

    /// The Gauss-Markov correlation time is recovered from the autocorrelation (lag where it falls to 1/e).
    #[test]
    fn gauss_markov_correlation_time() {
        let fs = 50.0;
        let tau = 2.0;
        let m = model(
            TriadErrors {
                gm_sigma: PerAxis::all(1.0),
                gm_tau_s: PerAxis::all(tau),
                ..Default::default()
            },
            only(|e| e.gauss_markov = true),
            fs,
        );
        let out = m.apply(&still(500_000, fs), fs, 3).unwrap();
        let y: Vec<f64> = out.iter().map(|s| s.acc_m_s2.x + G0 * 0.0).collect();
        let mean = y.iter().sum::<f64>() / y.len() as f64;
        let yc: Vec<f64> = y.iter().map(|v| v - mean).collect();
        let c0: f64 = yc.iter().map(|v| v * v).sum::<f64>();
        // the sample still has the true −g on z only; x is pure GM
        let lag = (1..1000)
            .find(|&l| {
                yc.iter().zip(&yc[l..]).map(|(a, b)| a * b).sum::<f64>() / c0 < (-1.0f64).exp()
            })
            .unwrap();
        let est = lag as f64 / fs;
        assert!((est / tau - 1.0).abs() < 0.1, "τ read {est}, set {tau}");
        assert!(((c0 / y.len() as f64).sqrt() - 1.0).abs() < 0.1);
    }

    /// A sine sweep through the low-pass: the gain falls to 1/√2 at the configured bandwidth.
    #[test]
    fn low_pass_minus_3db_at_bandwidth() {
        let fs = 8000.0;
        let bw = 353.0;
        let m = model(
            TriadErrors {
                bandwidth_hz: bw,
                ..Default::default()
            },
            only(|e| e.low_pass = true),
            fs,
        );
        let gain = |f: f64| {
            let n = 16000;
            let tr: Vec<TrueImu> = (0..n)
                .map(|k| TrueImu {
                    t_s: k as f64 / fs,
                    f_b: Vector3::new(
                        (2.0 * std::f64::consts::PI * f * k as f64 / fs).sin(),
                        0.0,
                        0.0,
                    ),
                    w_b: Vector3::zeros(),
                })
                .collect();
            let out = m.apply(&tr, fs, 4).unwrap();
            out[n / 2..]
                .iter()
                .map(|s| s.acc_m_s2.x.abs())
                .fold(0.0, f64::max)
        };
        // sweep: find where the gain crosses 1/√2
        let mut f3 = 0.0;
        let mut f = 50.0;
        while f < 2000.0 {
            if gain(f) < std::f64::consts::FRAC_1_SQRT_2 {
                f3 = f;
                break;
            }
            f *= 1.02;
        }
        assert!((f3 / bw - 1.0).abs() < 0.05, "−3 dB at {f3} Hz, set {bw}");
        assert!((gain(bw) - std::f64::consts::FRAC_1_SQRT_2).abs() < 0.02);
    }

    #[test]
    fn saturation_clamps_and_quantisation_steps() {
        let fs = 1000.0;
        let m = model(
            TriadErrors {
                range: 5.0,
                lsb: 0.25,
                ..Default::default()
            },
            only(|e| {
                e.saturation = true;
                e.quantization = true;
            }),
            fs,
        );
        let tr: Vec<TrueImu> = (0..1000)
            .map(|k| TrueImu {
                t_s: k as f64 / fs,
                f_b: Vector3::new(10.0 * (k as f64 * 0.01).sin(), 0.1234, 0.0),
                w_b: Vector3::new(-7.0, 0.0, 0.0),
            })
            .collect();
        let out = m.apply(&tr, fs, 5).unwrap();
        assert!(out.iter().all(|s| s.acc_m_s2.x.abs() <= 5.0));
        assert!(
            out.iter().any(|s| s.acc_m_s2.x == 5.0) && out.iter().any(|s| s.acc_m_s2.x == -5.0)
        );
        assert!(out.iter().all(|s| s.gyro_rad_s.x == -5.0));
        assert!(
            out.iter().all(|s| (s.acc_m_s2.y - 0.0).abs() < 1e-12),
            "0.1234 rounds to 0 at LSB 0.25"
        );
        assert!(out
            .iter()
            .all(|s| ((s.acc_m_s2.x / 0.25).round() * 0.25 - s.acc_m_s2.x).abs() < 1e-12));
    }

    /// A 130 Hz tone sampled internally at 1 kHz and output at 100 Hz aliases to 30 Hz under
    /// plain subsampling (full amplitude) and is suppressed by averaging over each block.
    #[test]
    fn tone_above_nyquist_aliases_under_subsampling_not_averaging() {
        let fs = 1000.0;
        let tone = 130.0;
        let tr: Vec<TrueImu> = (0..20000)
            .map(|k| TrueImu {
                t_s: k as f64 / fs,
                f_b: Vector3::new(
                    (2.0 * std::f64::consts::PI * tone * k as f64 / fs).sin(),
                    0.0,
                    0.0,
                ),
                w_b: Vector3::zeros(),
            })
            .collect();
        let mut m = model(TriadErrors::default(), only(|_| {}), fs);
        m.output_rate_hz = 100.0;
        let amp = |m: &ImuModel| {
            m.apply(&tr, fs, 6)
                .unwrap()
                .iter()
                .map(|s| s.acc_m_s2.x.abs())
                .fold(0.0, f64::max)
        };
        let sub = amp(&m);
        m.decimation = Decimation::Average;
        let avg = amp(&m);
        assert!(sub > 0.9, "subsampled alias amplitude {sub}");
        assert!(avg < 0.25, "averaged amplitude {avg}");
        // a FIR of ten equal taps is the averaging filter
        m.decimation = Decimation::Fir(vec![0.1; 10]);
        assert!((amp(&m) - avg).abs() < 1e-9);
    }

    #[test]
    fn ideal_is_point_samples_and_seeds_are_deterministic() {
        let fs = 8000.0;
        let tr: Vec<TrueImu> = (0..800)
            .map(|k| TrueImu {
                t_s: k as f64 / fs,
                f_b: Vector3::new(k as f64, 1.0, 2.0),
                w_b: Vector3::new(0.1, k as f64 * 0.01, 0.3),
            })
            .collect();
        let m = ImuModel::preset("ideal").unwrap();
        let out = m.apply(&tr, fs, 0).unwrap();
        assert_eq!(out.len(), 200);
        assert_eq!(out[0].acc_m_s2, tr[0].f_b);
        assert_eq!(out[1].gyro_rad_s, tr[4].w_b);
        assert_eq!(out[1].t_s, tr[4].t_s);
        let b = ImuModel::preset("bmi085").unwrap();
        assert_eq!(b.apply(&tr, fs, 42).unwrap(), b.apply(&tr, fs, 42).unwrap());
        assert_ne!(b.apply(&tr, fs, 42).unwrap(), b.apply(&tr, fs, 43).unwrap());
        for p in PRESETS {
            ImuModel::preset(p).unwrap().validate().unwrap();
        }
    }

    #[test]
    fn toml_override_and_errors() {
        let p = std::path::Path::new("imu.toml");
        let m = ImuModel::from_toml(
            "preset = \"bmi085\"\noutput_rate_hz = 1000.0\n[gyro]\nnoise_density = 1e-4\n",
            p,
        )
        .unwrap();
        assert_eq!(m.output_rate_hz, 1000.0);
        assert_eq!(m.gyro.noise_density, PerAxis::all(1e-4));
        assert_eq!(m.acc, ImuModel::preset("bmi085").unwrap().acc);
        let e = ImuModel::from_toml("preset = \"bmi085\"\n[gyro]\nnoise = 1e-4\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("imu.toml:3") && e.contains("noise"), "{e}");
        let e = ImuModel::from_toml("preset = \"nope\"\n", p)
            .unwrap_err()
            .to_string();
        assert!(e.contains("imu.toml:1") && e.contains("nope"), "{e}");
    }

    /// Per-axis values: one number for all three axes or an array of three; a wrong shape or
    /// an out-of-range axis is an error naming the file, the line and the field.
    #[test]
    fn per_axis_values_from_toml() {
        let p = std::path::Path::new("imu.toml");
        let m = ImuModel::from_toml(
            "preset = \"bmi085\"\n[acc]\nnoise_density = [1e-3, 2e-3, 3e-3]\n[gyro]\nscale_factor = 0.01\n",
            p,
        )
        .unwrap();
        assert_eq!(m.acc.noise_density, PerAxis([1e-3, 2e-3, 3e-3]));
        assert_eq!(m.gyro.scale_factor, PerAxis::all(0.01));
        assert_eq!(
            m.gyro.noise_density,
            ImuModel::preset("bmi085").unwrap().gyro.noise_density
        );
        let text = "preset = \"bmi085\"\n[acc]\nrange = 50.0\n[gyro]\ngm_tau_s = [1.0, 2.0]\n";
        let e = ImuModel::from_toml(text, p).unwrap_err().to_string();
        assert!(
            e.contains("imu.toml:5") && e.contains("gyro.gm_tau_s"),
            "{e}"
        );
        let text = "[acc]\ngm_tau_s = 5.0\n[gyro]\ngm_tau_s = [1.0, -2.0, 3.0]\n";
        let e = ImuModel::from_toml(text, p).unwrap_err().to_string();
        assert!(
            e.contains("imu.toml:4") && e.contains("gyro.gm_tau_s") && e.contains("axis y"),
            "{e}"
        );
    }

    /// An FIR decimation with no taps, a non-finite tap or no DC gain is refused, naming the
    /// file, line and field (it would write all-zero or all-NaN samples).
    #[test]
    fn bad_fir_taps_are_refused() {
        let p = std::path::Path::new("imu.toml");
        for (taps, what) in [
            ("[]", "0 taps"),
            ("[0.5, nan]", "not finite"),
            ("[1.0, -1.0]", "sum to 0"),
        ] {
            let text = format!("preset = \"bmi085\"\ndecimation = {{ fir = {taps} }}\n");
            let e = ImuModel::from_toml(&text, p).unwrap_err().to_string();
            assert!(
                e.contains("decimation.fir") && e.contains(what),
                "{taps}: {e}"
            );
        }
    }

    /// The bias instability is flicker noise: its Allan deviation is flat at 0.664·B across
    /// the band (within 10 % at 0.5, 1, 2 and 5 s for τ_max = 100 s, from a 3000 s record;
    /// a single Gauss-Markov process with τ = 100 s would rise as √t there, ×3.2 over the
    /// decade).
    #[test]
    fn bias_instability_has_a_flat_allan_floor() {
        let (fs, b) = (100.0, 1e-3);
        let m = model(
            TriadErrors {
                bias_instability: PerAxis::all(b),
                bias_instability_tau_s: PerAxis::all(100.0),
                ..Default::default()
            },
            only(|e| e.bias_instability = true),
            fs,
        );
        let out = m.apply(&still(300_000, fs), fs, 11).unwrap();
        for axis in 0..3 {
            let y: Vec<f64> = out.iter().map(|s| s.gyro_rad_s[axis]).collect();
            for t in [0.5, 1.0, 2.0, 5.0] {
                let a = allan_deviation(&y, fs, (t * fs) as usize);
                assert!(
                    (a / (0.664 * b) - 1.0).abs() < 0.10,
                    "axis {axis}, τ = {t} s: {a:.3e} vs {:.3e}",
                    0.664 * b
                );
            }
        }
    }

    /// Each axis takes its own white-noise density: the per-axis standard deviations of a
    /// stationary record are the configured densities times √f_s (within 3 %, 40 000 samples).
    #[test]
    fn per_axis_noise_densities_apply_per_axis() {
        let fs = 1000.0;
        let nd = [1e-3, 4e-3, 2e-3];
        let m = model(
            TriadErrors {
                noise_density: PerAxis(nd),
                ..Default::default()
            },
            only(|e| e.white_noise = true),
            fs,
        );
        let out = m.apply(&still(40_000, fs), fs, 9).unwrap();
        for (i, want) in nd.iter().enumerate() {
            let y: Vec<f64> = out.iter().map(|s| s.gyro_rad_s[i]).collect();
            let mean = y.iter().sum::<f64>() / y.len() as f64;
            let sd = (y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / y.len() as f64).sqrt();
            let want = want * fs.sqrt();
            assert!((sd / want - 1.0).abs() < 0.03, "axis {i}: {sd} vs {want}");
        }
    }
}
