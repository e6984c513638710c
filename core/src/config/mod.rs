//! One configuration type for every knob of the estimator, the seven variants as presets of it.
//!
//! Defaults are OpenShoe's `settings.m`. Noise sigmas follow OpenShoe's per-sample
//! semantics: the discrete filter adds `G_d Q G_dᵀ` with `G_d = Ts·G_c` and `Q = diag(σ²)`;
//! the continuous Riccati equation uses the spectral density `Ts·σ²` that adds the same
//! covariance per step (the paper: "Q had to be replaced by Q/Δt").

use serde::{Deserialize, Serialize};

mod detector;

pub use detector::{AdaptiveParams, DetectorConfig, MIN_STANCE_S_DEFAULT};

use crate::error::{Error, Result};
use crate::integrator::Method;

/// Time propagation: OpenShoe's discrete step (eqs. 12–13) or the continuous-discrete filter (eqs. 2, 4, 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Propagation {
    /// OpenShoe's discrete step: closed-form quaternion update, `p += Ts v + Ts²/2 a`, `Φ = I + Ts F`.
    Discrete,
    /// Continuous-discrete: the ODEs (2) and (7) integrated with [`Config::integrator`].
    Continuous,
}

/// Filter structure of the paper's Fig. 1 or Fig. 2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Architecture {
    /// Fig. 1: nominal state plus a linear error model whose linearization reference (x̂, u) is
    /// held at the start of each sample interval while (4) and (7) are integrated.
    ErrorState,
    /// Fig. 2: one EKF on the total state; F is re-evaluated at every Runge-Kutta node along the
    /// propagated state and the interpolated input; corrections `x_corr = K (y − ŷ)` (eq. 10).
    TotalState,
}

/// Covariance measurement update.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CovUpdate {
    /// Joseph form, eq. (11).
    Joseph,
    /// OpenShoe's `P ← (I − K H) P`.
    Simple,
}

/// How an attitude correction ε (rad) is applied.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AttitudeCorrection {
    /// OpenShoe: `R ← (I − [ε×]) R`, not re-orthonormalised, then back to a quaternion.
    Linear,
    /// Exact rotation: `q ← exp(−ε/2) ⊗ q`.
    Exact,
}

/// Bias process model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BiasModel {
    /// Random walk, eq. (18).
    RandomWalk,
    /// First-order Gauss-Markov, eq. (19), time constants [`Config::gm_tau_acc_s`], [`Config::gm_tau_gyro_s`].
    GaussMarkov,
}

/// Which stance samples the ZARU (eq. 17) aids.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ZaruGate {
    /// Every stance sample, as the paper's variants 5–7 do.
    Off,
    /// Only a stance sample whose ZARU innovation ω − b̂_ω is consistent with the filter: its
    /// normalised innovation squared ν = (ω − b̂_ω)ᵀ (P_bω + σ²_ZARU I)⁻¹ (ω − b̂_ω) at most this
    /// value (a χ² quantile with 3 degrees of freedom: 14.16 is 99.7 %, the "3σ" of three
    /// axes; 7.81 is 95 %). A foot that rolls over inside a detected stance turns at tenths of a
    /// rad/s, which the ZARU would otherwise book to the gyro bias. The ZUPT of the sample is
    /// applied either way. In TOML: `zaru_gate = { nis = 14.16 }`.
    Nis(f64),
}

/// Which attitude rotates a sample's specific force into NED in the discrete step
/// ([`Propagation::Discrete`]).
///
/// The gyro sample turns the attitude from `R(t₀)` to `R(t₀ + Ts)` over the interval, while
/// the accelerometer sample stands for the whole interval. OpenShoe rotates it with the end
/// attitude, so the velocity increment is taken with an attitude half a sample ahead of the
/// force: an error `½ Ts (ω × f)` per sample that does not average out, because a foot's pitch
/// rate and its specific force keep their phase relation stride after stride. In the swing
/// (ω ≈ 5–10 rad/s, |f| ≈ 10–30 m/s², Ts = 4 ms) it is of the order of 0.1–0.6 m/s² in the
/// sagittal plane, which the ZUPT sees only as a drift and books partly to the height.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ForceAttitude {
    /// The attitude at the end of the interval (OpenShoe's `Navigation_equations.m`, the
    /// paper's variants).
    #[default]
    End,
    /// The attitude at the middle of the interval, `R(t₀) exp(½ Ts ω)`: the second-order
    /// (midpoint) rule for `∫ R f dt` with the force held over the interval.
    Midpoint,
}

/// Where the gyro-bias state starts (the paper is silent; OpenShoe starts it at zero).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum GyroBiasInit {
    /// Zero (OpenShoe, the paper's variants, the default).
    #[default]
    Zero,
    /// The mean angular rate of the record's initial stand: from the alignment window on,
    /// while the RMS rate over every 0.1 s stays at most 0.1 rad/s, up to 5 s
    /// ([`crate::stand::stand_bias`]). Used when the stand lasts at least 0.5 s. Right for a
    /// sensor whose bias is stable over the walk and that starts at rest; wrong for one whose
    /// bias drifts after power-on (docs/RESULTS.md, "Other rates, gyro biases, and the gyro at
    /// rest"). The 9-state filter keeps it as a constant correction, the 15-state filters start
    /// their estimate there.
    Stand,
}

impl std::str::FromStr for GyroBiasInit {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "zero" => Ok(GyroBiasInit::Zero),
            "stand" => Ok(GyroBiasInit::Stand),
            _ => Err(Error::Config {
                field: "gyro_bias_init".into(),
                message: format!("`{s}` is not one of zero, stand"),
            }),
        }
    }
}

/// A stance-to-stance height constraint: a pseudo-measurement of the height in stance,
/// applied at every stance sample with the σ [`HeightHoldConfig::sigma_m`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum HeightHold {
    /// No constraint (the paper's filter): the height is the filter's own.
    #[default]
    Off,
    /// Every stance is pulled to the height of the first one (one floor, as gaitmap's
    /// `level_walking`); wrong on stairs and ramps.
    Level,
    /// A stance is pulled to the previous stance's height when the two differ by less than
    /// [`HeightHoldConfig::step_m`] at its onset; a larger difference is a step (a stair, a
    /// kerb) and is kept.
    Auto,
}

impl std::str::FromStr for HeightHold {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "off" => Ok(HeightHold::Off),
            "level" => Ok(HeightHold::Level),
            "auto" => Ok(HeightHold::Auto),
            _ => Err(Error::Config {
                field: "height_hold".into(),
                message: format!("`{s}` is not one of off, level, auto"),
            }),
        }
    }
}

/// The height constraint's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HeightHoldConfig {
    /// Which constraint. Default [`HeightHold::Off`].
    pub mode: HeightHold,
    /// σ of the stance height (m). Default 0.01 m: a floor's unevenness under one foot.
    pub sigma_m: f64,
    /// `auto`: the smallest height change that is a step (m). Default 0.075 m, half the
    /// lowest stair riser (0.15–0.20 m), and about ten strides' vertical drift of the
    /// filter. A ramp that climbs less than this per stride is held flat.
    pub step_m: f64,
}

impl Default for HeightHoldConfig {
    fn default() -> Self {
        Self {
            mode: HeightHold::Off,
            sigma_m: 0.01,
            step_m: 0.075,
        }
    }
}

/// Per-sample process-noise standard deviations (OpenShoe semantics; see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ProcessNoise {
    /// Accelerometer noise σ (m/s²): on all three axes, or on the navigation frame's north
    /// and east axes when `acc_vertical_m_s2` is set.
    pub acc_m_s2: f64,
    /// Accelerometer noise σ on the navigation frame's down axis (m/s²); `None` (the paper, and
    /// every [`Config::variant`]): `acc_m_s2`, the same on every axis. In TOML a number, or
    /// `"acc_m_s2"` for `None`.
    #[serde(with = "same_as_acc")]
    pub acc_vertical_m_s2: Option<f64>,
    /// Gyro noise σ (rad/s).
    pub gyro_rad_s: f64,
    /// Accelerometer-bias driving noise σ (m/s²).
    pub acc_bias_m_s2: f64,
    /// Gyro-bias driving noise σ (rad/s).
    pub gyro_bias_rad_s: f64,
}

/// `acc_vertical_m_s2` in TOML: a σ (m/s²), or the string `"acc_m_s2"` for the same σ as
/// `acc_m_s2` (`None`), so that a written configuration reads back to itself over any base.
mod same_as_acc {
    use serde::{de::Error as _, Deserialize, Deserializer, Serializer};

    /// What the key says for `None`.
    const SAME: &str = "acc_m_s2";

    pub fn serialize<S: Serializer>(v: &Option<f64>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            None => s.serialize_str(SAME),
            Some(x) => s.serialize_f64(*x),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<f64>, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Value {
            Sigma(f64),
            Name(String),
        }
        match Value::deserialize(d)? {
            Value::Sigma(x) => Ok(Some(x)),
            Value::Name(n) if n == SAME => Ok(None),
            Value::Name(n) => Err(D::Error::custom(format!(
                "`{n}`: a σ in m/s², or \"{SAME}\" for the same σ as acc_m_s2"
            ))),
        }
    }
}

impl Default for ProcessNoise {
    fn default() -> Self {
        Self {
            acc_m_s2: 0.5,
            acc_vertical_m_s2: None,
            gyro_rad_s: 0.5f64.to_radians(),
            acc_bias_m_s2: 1e-7,
            gyro_bias_rad_s: 1e-7f64.to_radians(),
        }
    }
}

/// Clipping-aware propagation: a sample at a sensor's range has lost an unknown part of the
/// motion, so the time update over it adds more noise. Off by default (infinite ranges).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Clipping {
    /// Accelerometer range ± (m/s²): a sample with an axis at [`CLIP_FRACTION`] of it or more
    /// counts as clipped. Default ∞ (never).
    pub acc_range_m_s2: f64,
    /// Gyro range ± (rad/s). Default ∞.
    pub gyro_range_rad_s: f64,
    /// Accelerometer noise σ (m/s², per sample as [`ProcessNoise`]) added over a clipped sample.
    pub acc_sigma_m_s2: f64,
    /// Gyro noise σ (rad/s, per sample) added over a clipped sample.
    pub gyro_sigma_rad_s: f64,
}

impl Default for Clipping {
    fn default() -> Self {
        Self {
            acc_range_m_s2: f64::INFINITY,
            gyro_range_rad_s: f64::INFINITY,
            acc_sigma_m_s2: 0.0,
            gyro_sigma_rad_s: 0.0,
        }
    }
}

/// Propagation over samples the reader filled in ([`crate::gaps`]): a lost sample replaced by
/// the straight line between its neighbours has lost the part of the motion that bent away from
/// that line, as a clipped sample has, so the time update over it adds noise along the motion
/// (`Ekf`'s `add_fill_noise`). A motion of frequency f departs from the chord across a gap T
/// by up to the fraction k = (2πf)² T² / 8 of its size (capped at 1): 1 % over a 16 ms gap,
/// 44 % over 0.1 s at 3 Hz. So a logger's short losses change little and a swing's missing
/// tenth of a second is mostly left to the next ZUPT, instead of being taken for a tilt that
/// costs height stride after stride (docs/RESULTS.md, "Lost samples").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FilledSamples {
    /// The highest frequency of the foot's motion the noise assumes (Hz); 0 adds none.
    /// Default [`FILLED_BANDWIDTH_HZ`].
    pub bandwidth_hz: f64,
}

/// Default [`FilledSamples::bandwidth_hz`]: 3 Hz. A physical value, not fitted: a walking
/// stride lasts about 1.1 s and its swing 0.4 s, so the swing's rate and acceleration are a
/// few half-waves of 2–4 Hz; the heel strike's higher frequencies fall in a stance, where the
/// ZUPT takes any error back.
pub const FILLED_BANDWIDTH_HZ: f64 = 3.0;

impl Default for FilledSamples {
    fn default() -> Self {
        Self {
            bandwidth_hz: FILLED_BANDWIDTH_HZ,
        }
    }
}

/// Share of the range at which a sample counts as clipped: averaging decimation puts a block
/// that clipped only in part just below the range.
pub const CLIP_FRACTION: f64 = 0.99;

/// Initial standard deviations of the error state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InitialSigma {
    /// Position σ (m).
    pub pos_m: f64,
    /// Velocity σ (m/s).
    pub vel_m_s: f64,
    /// Roll and pitch σ (rad).
    pub att_rad: f64,
    /// Yaw σ (rad). Default 0.1°, as roll and pitch: the track is expressed relative to the
    /// initial heading, so the heading error at the start is only the alignment's.
    pub yaw_rad: f64,
    /// Accelerometer-bias σ (m/s²).
    pub acc_bias_m_s2: f64,
    /// Gyro-bias σ (rad/s).
    pub gyro_bias_rad_s: f64,
}

impl Default for InitialSigma {
    fn default() -> Self {
        Self {
            pos_m: 1e-5,
            vel_m_s: 1e-5,
            att_rad: 0.1f64.to_radians(),
            yaw_rad: 0.1f64.to_radians(),
            acc_bias_m_s2: 0.3,
            gyro_bias_rad_s: 0.3f64.to_radians(),
        }
    }
}

/// Every knob of the estimator. Deserialises from TOML; missing keys take the defaults.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Config {
    /// Sample period Ts (s) used by the filter.
    pub sample_period_s: f64,
    /// Gravity magnitude g (m/s²); the NED gravity vector is `[0, 0, g]`.
    pub gravity_m_s2: f64,
    /// Estimate the six bias states (15 error states) or not (9).
    pub bias_states: bool,
    /// Discrete (OpenShoe) or continuous-discrete propagation.
    pub propagation: Propagation,
    /// Which attitude rotates the specific force in the discrete step (default
    /// [`ForceAttitude::End`], OpenShoe's and the paper's; [`ForceAttitude::Midpoint`] in
    /// [`Config::recommended`]).
    pub force_attitude: ForceAttitude,
    /// Integration method for continuous-discrete propagation.
    pub integrator: Method,
    /// Error-state (Fig. 1) or total-state (Fig. 2) filter; only with continuous propagation.
    pub architecture: Architecture,
    /// Covariance measurement update form.
    pub covariance_update: CovUpdate,
    /// How attitude corrections are applied.
    pub attitude_correction: AttitudeCorrection,
    /// Bias process model.
    pub bias_model: BiasModel,
    /// Gauss-Markov time constants of the accelerometer biases x, y, z (s).
    pub gm_tau_acc_s: [f64; 3],
    /// Gauss-Markov time constants of the gyro biases x, y, z (s).
    pub gm_tau_gyro_s: [f64; 3],
    /// Zero-velocity update in stance.
    pub zupt: bool,
    /// Zero-angular-rate update in stance (eq. 17).
    pub zaru: bool,
    /// ZUPT measurement σ per axis (m/s).
    pub zupt_sigma_m_s: f64,
    /// Lever arm L (m) of the rolling foot: a ZUPT at angular rate ω (rad/s, bias removed)
    /// has the variance `zupt_sigma_m_s² + (L·|ω|)²` per axis. A foot that rolls over its
    /// heel or its ball moves the sensor at ω × r, r the vector from the contact point to the
    /// sensor, and the detector's window lets a stance begin and end while it rolls: a ZUPT
    /// there holds a moving sensor at rest, and what the filter is told is the swing's drift
    /// is the foot's motion. Default 0 (the paper's ZUPT, §II.C); [`Config::recommended`]
    /// uses [`ROLLING_LEVER_ARM_M`].
    pub zupt_lever_arm_m: f64,
    /// The stance-to-stance height constraint (off by default).
    pub height_hold: HeightHoldConfig,
    /// ZARU measurement σ per axis (rad/s). Default 0.1 rad/s: of the order of a foot's residual
    /// rotation in a detected stance phase (OpenShoe's detector admits RMS rates up to
    /// σ_ω·√γ ≈ 0.3 rad/s); not tuned to any data set.
    pub zaru_sigma_rad_s: f64,
    /// Which stance samples the ZARU aids. Default [`ZaruGate::Off`] (the paper's variants).
    pub zaru_gate: ZaruGate,
    /// Process noise.
    pub process_noise: ProcessNoise,
    /// Initial error-state σ.
    pub initial_sigma: InitialSigma,
    /// Clipping-aware propagation (off by default).
    pub clipping: Clipping,
    /// Propagation over samples the reader filled in (on by default; it changes nothing on a
    /// record without lost samples).
    pub filled_samples: FilledSamples,
    /// Initial heading (rad, from North towards East).
    pub initial_heading_rad: f64,
    /// Number of samples whose mean specific force gives the initial roll and pitch.
    pub alignment_samples: usize,
    /// Where the gyro-bias state starts (default [`GyroBiasInit::Zero`]).
    pub gyro_bias_init: GyroBiasInit,
    /// OpenShoe's quirk: zero the bias estimates after every time update. Off by default.
    pub openshoe_bias_zeroing: bool,
    /// Stance detector.
    pub detector: DetectorConfig,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            sample_period_s: 1.0 / 250.0,
            gravity_m_s2: crate::gravity::normal_gravity(58.0, 100.0),
            bias_states: false,
            propagation: Propagation::Discrete,
            force_attitude: ForceAttitude::End,
            integrator: Method::Euler,
            architecture: Architecture::ErrorState,
            covariance_update: CovUpdate::Simple,
            attitude_correction: AttitudeCorrection::Linear,
            bias_model: BiasModel::RandomWalk,
            gm_tau_acc_s: [100.0; 3],
            gm_tau_gyro_s: [100.0; 3],
            zupt: true,
            zaru: false,
            zupt_sigma_m_s: 0.01,
            zupt_lever_arm_m: 0.0,
            height_hold: HeightHoldConfig::default(),
            zaru_sigma_rad_s: 0.1,
            zaru_gate: ZaruGate::Off,
            process_noise: ProcessNoise::default(),
            initial_sigma: InitialSigma::default(),
            clipping: Clipping::default(),
            filled_samples: FilledSamples::default(),
            initial_heading_rad: 0.0,
            alignment_samples: 20,
            gyro_bias_init: GyroBiasInit::Zero,
            openshoe_bias_zeroing: false,
            detector: DetectorConfig::default(),
        }
    }
}

/// Distance (m) from a sole- or instep-mounted sensor to the point the foot rolls over, heel
/// or ball: about half a foot's length (a 25 cm foot, the sensor near its middle). A physical
/// value, not fitted to any recording.
pub const ROLLING_LEVER_ARM_M: f64 = 0.1;

/// Accelerometer process-noise σ (m/s²) of [`Config::recommended`]: fitted on the eight PyShoe
/// training trials (`../shared/data/pyshoe-vicon-train`), the grid 1, 1.5, 2, 3, 5 m/s² with
/// [`ROLLING_LEVER_ARM_M`] and the default detector; 1.5 had the lowest median ARMSE ratio
/// (docs/RESULTS.md, "The default estimate"). OpenShoe's 0.5 m/s² models the sensor, not the
/// foot's unmodelled motion between ZUPTs (heel strike, vibration), which the ZUPT must
/// attribute to the swing as a velocity random walk.
pub const RECOMMENDED_ACC_NOISE_M_S2: f64 = 1.5;

/// Vertical accelerometer process-noise σ (m/s², the navigation frame's down axis) of
/// [`Config::recommended`]. [`RECOMMENDED_ACC_NOISE_M_S2`] was fitted on a horizontal measure
/// (the 2-D ARMSE), which cannot see the vertical; this one was fitted on the same eight PyShoe
/// training trials' vertical RMSE against the Vicon truth, the grid 0.05, 0.1, 0.2, 0.3, 0.5,
/// 0.75, 1.0, 1.5 m/s² (docs/DESIGN.md, "The default estimate"). The best, 0.5 m/s², is
/// OpenShoe's own value.
pub const RECOMMENDED_ACC_VERTICAL_NOISE_M_S2: f64 = 0.5;

/// The variant `zupt run` and the FMU use when none is given: No. 1, OpenShoe's 9-state filter.
/// It holds best on walks nobody tuned for: on the PyShoe trials with their stance labels its
/// median ARMSE ratio to PyShoe's is 0.97 (worst 1.07) against 0.99–1.14 (worst 1.9–2.7) for
/// Nos. 2–4, and on OpenShoe walks other than the one in this repository the bias-estimating
/// variants drift (docs/RESULTS.md, "Default variant").
pub const DEFAULT_VARIANT: u8 = 1;

/// Most alignment samples accepted: 100,000 (400 s at 250 Hz); they are buffered before the
/// filter starts, so the bound keeps a configuration from asking for gigabytes.
pub const MAX_ALIGNMENT_SAMPLES: usize = 100_000;

/// One line per variant: number and what the paper changes (Section IV.A).
pub const VARIANTS: [(u8, &str); 7] = [
    (
        1,
        "OpenShoe as published: 9 error states, discrete-discrete EKF, Euler (eqs. 12-13), (I-KH)P",
    ),
    (
        2,
        "No. 1 plus accelerometer and gyro biases: 15 error states",
    ),
    (
        3,
        "No. 2 with RK4 (eq. 16) for eqs. 2, 4, 7 (continuous-discrete), Joseph update (eq. 11)",
    ),
    (
        4,
        "No. 3 rewritten as a total-state filter (Fig. 2, eq. 10), exact attitude correction",
    ),
    (5, "No. 4 plus ZARU (eq. 17)"),
    (
        6,
        "No. 5 with first-order Gauss-Markov biases (eq. 19) instead of random walk (eq. 18)",
    ),
    (
        7,
        "No. 6 with Butcher's 6th-order 7-stage Runge-Kutta instead of RK4",
    ),
];

impl Config {
    /// The estimator `zupt run` uses when no variant is given: the paper's No. 1 (OpenShoe's
    /// 9-state filter) with the adaptive detector, the rolling-foot ZUPT
    /// ([`ROLLING_LEVER_ARM_M`]) and an accelerometer process noise of
    /// [`RECOMMENDED_ACC_NOISE_M_S2`] horizontally and [`RECOMMENDED_ACC_VERTICAL_NOISE_M_S2`]
    /// vertically, with the specific force rotated at the mid-interval attitude
    /// ([`ForceAttitude::Midpoint`]). [`Config::variant`] keeps the paper's variants exact.
    pub fn recommended() -> Config {
        Config {
            force_attitude: ForceAttitude::Midpoint,
            zupt_lever_arm_m: ROLLING_LEVER_ARM_M,
            process_noise: ProcessNoise {
                acc_m_s2: RECOMMENDED_ACC_NOISE_M_S2,
                acc_vertical_m_s2: Some(RECOMMENDED_ACC_VERTICAL_NOISE_M_S2),
                ..ProcessNoise::default()
            },
            ..Config::default()
        }
    }

    /// The paper's variant `n` (1–7) on the default settings.
    ///
    /// # Errors
    /// [`Error::Config`] when `n` is not in 1..=7.
    pub fn variant(n: u8) -> Result<Config> {
        let mut c = Config::default();
        if !(1..=7).contains(&n) {
            return Err(Error::Config {
                field: "variant".into(),
                message: format!("{n} is not a variant (1 to 7)"),
            });
        }
        if n >= 2 {
            c.bias_states = true;
        }
        if n >= 3 {
            c.propagation = Propagation::Continuous;
            c.integrator = Method::Rk4;
            c.covariance_update = CovUpdate::Joseph;
        }
        if n >= 4 {
            c.architecture = Architecture::TotalState;
            c.attitude_correction = AttitudeCorrection::Exact;
        }
        if n >= 5 {
            c.zaru = true;
        }
        if n >= 6 {
            c.bias_model = BiasModel::GaussMarkov;
        }
        if n >= 7 {
            c.integrator = Method::Rk6;
        }
        Ok(c)
    }

    /// Check every value against its range.
    ///
    /// # Errors
    /// [`Error::Config`] naming the first offending key.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, message: String| {
            Err(Error::Config {
                field: field.into(),
                message,
            })
        };
        let pos = |field: &str, v: f64| -> Result<()> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                bad(field, format!("{v} must be finite and > 0"))
            }
        };
        let nonneg = |field: &str, v: f64| -> Result<()> {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                bad(field, format!("{v} must be finite and >= 0"))
            }
        };
        pos("sample_period_s", self.sample_period_s)?;
        pos("gravity_m_s2", self.gravity_m_s2)?;
        pos("zupt_sigma_m_s", self.zupt_sigma_m_s)?;
        nonneg("zupt_lever_arm_m", self.zupt_lever_arm_m)?;
        pos("height_hold.sigma_m", self.height_hold.sigma_m)?;
        pos("height_hold.step_m", self.height_hold.step_m)?;
        if self.zupt_lever_arm_m > 1.0 {
            return bad(
                "zupt_lever_arm_m",
                format!(
                    "{} m is longer than a foot (at most 1 m)",
                    self.zupt_lever_arm_m
                ),
            );
        }
        pos("zaru_sigma_rad_s", self.zaru_sigma_rad_s)?;
        if let ZaruGate::Nis(g) = self.zaru_gate {
            pos("zaru_gate.nis", g)?;
        }
        for (k, v) in self
            .gm_tau_acc_s
            .iter()
            .chain(&self.gm_tau_gyro_s)
            .enumerate()
        {
            let f = if k < 3 {
                "gm_tau_acc_s"
            } else {
                "gm_tau_gyro_s"
            };
            if v.is_nan() || *v <= 0.0 {
                return bad(f, format!("{v} must be > 0 (inf for a random walk)"));
            }
        }
        let n = &self.process_noise;
        nonneg("process_noise.acc_m_s2", n.acc_m_s2)?;
        if let Some(v) = n.acc_vertical_m_s2 {
            nonneg("process_noise.acc_vertical_m_s2", v)?;
        }
        nonneg("process_noise.gyro_rad_s", n.gyro_rad_s)?;
        nonneg("process_noise.acc_bias_m_s2", n.acc_bias_m_s2)?;
        nonneg("process_noise.gyro_bias_rad_s", n.gyro_bias_rad_s)?;
        let s = &self.initial_sigma;
        nonneg("initial_sigma.pos_m", s.pos_m)?;
        nonneg("initial_sigma.vel_m_s", s.vel_m_s)?;
        nonneg("initial_sigma.att_rad", s.att_rad)?;
        nonneg("initial_sigma.yaw_rad", s.yaw_rad)?;
        let c = &self.clipping;
        for (field, v) in [
            ("clipping.acc_range_m_s2", c.acc_range_m_s2),
            ("clipping.gyro_range_rad_s", c.gyro_range_rad_s),
        ] {
            if v.is_nan() || v <= 0.0 {
                return bad(field, format!("{v} must be > 0 (inf for no clipping)"));
            }
        }
        nonneg("clipping.acc_sigma_m_s2", c.acc_sigma_m_s2)?;
        nonneg("clipping.gyro_sigma_rad_s", c.gyro_sigma_rad_s)?;
        nonneg(
            "filled_samples.bandwidth_hz",
            self.filled_samples.bandwidth_hz,
        )?;
        nonneg("initial_sigma.acc_bias_m_s2", s.acc_bias_m_s2)?;
        nonneg("initial_sigma.gyro_bias_rad_s", s.gyro_bias_rad_s)?;
        if !self.initial_heading_rad.is_finite() {
            return bad("initial_heading_rad", "must be finite".into());
        }
        if self.alignment_samples == 0 || self.alignment_samples > MAX_ALIGNMENT_SAMPLES {
            return bad(
                "alignment_samples",
                format!(
                    "{} must be in 1..={MAX_ALIGNMENT_SAMPLES}",
                    self.alignment_samples
                ),
            );
        }
        let d = &self.detector;
        if d.window == 0 || d.window > crate::detector::MAX_WINDOW {
            return bad(
                "detector.window",
                format!(
                    "{} must be in 1..={}",
                    d.window,
                    crate::detector::MAX_WINDOW
                ),
            );
        }
        pos("detector.threshold", d.threshold)?;
        pos("detector.sigma_acc_m_s2", d.sigma_acc_m_s2)?;
        pos("detector.sigma_gyro_rad_s", d.sigma_gyro_rad_s)?;
        let a = &d.adaptive;
        nonneg("detector.adaptive.window_s", a.window_s)?;
        if a.window_s / self.sample_period_s > crate::detector::MAX_WINDOW as f64 {
            return bad(
                "detector.adaptive.window_s",
                format!(
                    "{} s is more than {} samples at {} s",
                    a.window_s,
                    crate::detector::MAX_WINDOW,
                    self.sample_period_s
                ),
            );
        }
        pos("detector.adaptive.history_s", a.history_s)?;
        if a.history_s / self.sample_period_s > crate::detector::adaptive::MAX_HISTORY as f64 {
            return bad(
                "detector.adaptive.history_s",
                format!(
                    "{} s is more than {} samples at {} s",
                    a.history_s,
                    crate::detector::adaptive::MAX_HISTORY,
                    self.sample_period_s
                ),
            );
        }
        pos(
            "detector.adaptive.min_separation_decades",
            a.min_separation_decades,
        )?;
        pos("detector.adaptive.max_foot_flat_s", a.max_foot_flat_s)?;
        pos("detector.adaptive.max_swing_s", a.max_swing_s)?;
        nonneg("detector.adaptive.min_stance_s", a.min_stance_s)?;
        if a.min_stance_s / self.sample_period_s > crate::detector::MAX_MIN_STANCE as f64 {
            return bad(
                "detector.adaptive.min_stance_s",
                format!(
                    "{} s is more than {} samples",
                    a.min_stance_s,
                    crate::detector::MAX_MIN_STANCE
                ),
            );
        }
        if a.max_swing_s / self.sample_period_s > crate::detector::adaptive::MAX_HISTORY as f64 {
            return bad(
                "detector.adaptive.max_swing_s",
                format!("{} s is too many samples", a.max_swing_s),
            );
        }

        nonneg(
            "detector.adaptive.stance_margin_decades",
            a.stance_margin_decades,
        )?;
        if !(a.floor_quantile > 0.0 && a.floor_quantile < 1.0) {
            return bad(
                "detector.adaptive.floor_quantile",
                format!("{} must be in (0, 1)", a.floor_quantile),
            );
        }
        if self.zaru && !self.bias_states {
            return bad(
                "zaru",
                "ZARU observes the gyro bias and needs bias_states = true".into(),
            );
        }
        if self.propagation == Propagation::Discrete
            && self.architecture == Architecture::TotalState
        {
            return bad(
                "architecture",
                "total_state needs propagation = \"continuous\" (the discrete step is OpenShoe's error-state filter)".into(),
            );
        }
        Ok(())
    }

    /// Parse a TOML text on top of `base`: keys given replace the base's, the rest stay.
    /// A top-level `variant = N` first replaces the base by that preset.
    ///
    /// # Errors
    /// [`Error::Parse`] naming `path`, the line and the key, for bad TOML, unknown keys or wrong types;
    /// [`Error::Config`] for out-of-range values.
    pub fn from_toml_over(base: &Config, text: &str, path: &std::path::Path) -> Result<Config> {
        let perr = |line: usize, field: String, message: String| Error::Parse {
            path: path.to_path_buf(),
            line,
            field,
            message,
        };
        let mut user: toml::Table = toml::from_str(text).map_err(|e: toml::de::Error| {
            perr(
                crate::toml_lines::line_of_error(text, &e),
                "toml".into(),
                e.message().to_string(),
            )
        })?;
        let mut start = *base;
        if let Some(v) = user.remove("variant") {
            let n = v
                .as_integer()
                .filter(|n| (1..=7).contains(n))
                .ok_or_else(|| {
                    perr(
                        find_key_line(text, "variant"),
                        "variant".into(),
                        format!("{v} is not a variant (1 to 7)"),
                    )
                })?;
            start = Config::variant(n as u8)?;
        }
        let mut merged = toml::Table::try_from(start).expect("config serialises");
        merge(&mut merged, user);
        let merged_text = toml::to_string(&merged).expect("table serialises");
        let cfg: Config = toml::from_str(&merged_text).map_err(|e: toml::de::Error| {
            let msg = e.message().trim_end().to_string();
            // A wrong type: the span points at the value in the merged text; name its key and
            // find the user's line that set it.
            if let Some((table, key)) = e
                .span()
                .and_then(|s| crate::toml_lines::key_at(&merged_text, s.start))
            {
                if let Some(line) = crate::toml_lines::find_key_in_table(text, &table, &key) {
                    let field = if table.is_empty() {
                        key
                    } else {
                        format!("{table}.{key}")
                    };
                    return perr(line, field, msg);
                }
            }
            let key = msg
                .split('`')
                .nth(1)
                .map(str::to_string)
                .unwrap_or_else(|| "config".into());
            perr(find_key_line(text, &key), key, msg)
        })?;
        cfg.validate().map_err(|e| match e {
            Error::Config { field, message } => {
                let leaf = field.rsplit('.').next().unwrap_or(&field).to_string();
                perr(find_key_line(text, &leaf), field, message)
            }
            other => other,
        })?;
        Ok(cfg)
    }
}

fn merge(base: &mut toml::Table, user: toml::Table) {
    for (k, v) in user {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(u)) => merge(b, u),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

pub use crate::toml_lines::find_key_line;

#[cfg(test)]
mod tests;
