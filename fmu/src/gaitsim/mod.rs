//! The gait generator and IMU error model as an FMU model, modelIdentifier `GaitSim`: the
//! simulator of `zupt simulate` behind get/set/step, one IMU sample per `doStep`.
//!
//! At `fmi2ExitInitializationMode` it starts the walk as `zupt simulate` does (footprints of
//! the scenario, the rapier3d foot, the IMU model at `1 / sample_period`, the same seeds) and
//! makes its first sample; each `doStep` steps the physics as far as the next IMU sample
//! ([`gait::WalkStream`], [`zupt_gait_sim::imu_model::ImuStream`]), so memory stays flat in
//! the walk's length and its samples are bit for bit those of `zupt simulate`'s `imu.csv` at
//! that rate. A saved FMU state holds the settings, the index and the current sample; a
//! restored one replays the walk up to its index at its next step (rapier's world cannot be
//! copied), which takes the time the walk took so far. Past the last sample the outputs hold
//! it and `doStep` answers Discard with the request to terminate, as for the end of a
//! recording. A physics failure (the shoe leaving its reference at extreme settings) is an
//! Error of the step that meets it.

use serde::{Deserialize, Serialize};
use zupt_gait_sim::gait::{self, FootMotion, GaitKind, GaitParams, Physics};
use zupt_gait_sim::imu_model::{ImuModel, PerAxis};
use zupt_gait_sim::scenario::{self, ScenarioParams};

use crate::instance::{Phase, StepError};
use crate::params::Value;
use params::{Param, PARAMS};

mod params;
use crate::variables::{row, Causality, Field, ValueRef, VarType, Variable};

/// The GUID of the GaitSim FMU (changes when its variables change).
pub const GUID: &str = "{812b1535-c302-4e5c-be2f-543c0901a6c1}";

/// Relative tolerance with which a communication step must equal the sample period.
const STEP_TOLERANCE: f64 = 1e-6;
/// Most strides a walk may have: about 90 minutes of walking, under the simulator's limit of
/// [`gait::MAX_WALK_S`] (memory is flat in the walk's length, so time is the bound).
pub const MAX_STRIDES: i32 = 5000;

/// IMU presets, by their Integer code 1…4.
const IMUS: [&str; 4] = zupt_gait_sim::imu_model::PRESETS;

/// The parameters (what `zupt simulate` takes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Scenario, 1…6 of [`scenario::SCENARIOS`] (default 1, straight).
    pub scenario: i32,
    /// Strides of `straight` and `random`.
    pub strides: i32,
    /// Gait speed (m/s); 0: the default 1.3 m, 1.1 s walk.
    pub speed_m_s: f64,
    /// 1 walk, 2 run.
    pub gait: i32,
    /// 1 planar, 2 natural.
    pub foot_motion: i32,
    /// 1 single rate, 2 multi-rate.
    pub physics: i32,
    /// The sensor's roll, pitch and yaw on the shoe (deg; `GaitParams::mount_tilt_deg`).
    pub mount_roll_deg: f64,
    /// See [`Settings::mount_roll_deg`].
    pub mount_pitch_deg: f64,
    /// See [`Settings::mount_roll_deg`].
    pub mount_yaw_deg: f64,
    /// Heel-strike harshness, 0…1.
    pub harshness: f64,
    /// IMU preset, 1…4 of [`zupt_gait_sim::imu_model::PRESETS`] (default 2, bmi085).
    pub imu: i32,
    /// IMU sample period (s); the communication step.
    pub sample_period_s: f64,
    /// Seed of the walk (and, derived, of the IMU errors).
    pub seed: i32,
    /// The IMU error parameters that matter most for ZUPT navigation, each on all three axes;
    /// negative: the preset's value.
    pub errors: ErrorOverrides,
}

/// IMU error parameters that replace the preset's on all three axes when ≥ 0 (and switch
/// their effect on); −1, the default, keeps the preset's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ErrorOverrides {
    /// Accelerometer white-noise density (m/s²/√Hz).
    pub acc_noise_density: f64,
    /// Gyro white-noise density (rad/s/√Hz).
    pub gyro_noise_density: f64,
    /// σ of the accelerometer turn-on bias (m/s²).
    pub acc_turn_on_bias: f64,
    /// σ of the gyro turn-on bias (rad/s).
    pub gyro_turn_on_bias: f64,
    /// Accelerometer bias instability (m/s²).
    pub acc_bias_instability: f64,
    /// Gyro bias instability (rad/s).
    pub gyro_bias_instability: f64,
    /// Accelerometer range ± (m/s²), where saturation clips.
    #[serde(default = "preset")]
    pub acc_range: f64,
    /// Gyro range ± (rad/s), where saturation clips.
    #[serde(default = "preset")]
    pub gyro_range: f64,
}

fn preset() -> f64 {
    PRESET
}

impl Default for ErrorOverrides {
    fn default() -> Self {
        Self {
            acc_noise_density: PRESET,
            gyro_noise_density: PRESET,
            acc_turn_on_bias: PRESET,
            gyro_turn_on_bias: PRESET,
            acc_bias_instability: PRESET,
            gyro_bias_instability: PRESET,
            acc_range: PRESET,
            gyro_range: PRESET,
        }
    }
}

/// The value of an error parameter that keeps the preset's.
pub const PRESET: f64 = -1.0;

impl Default for Settings {
    fn default() -> Self {
        Self {
            scenario: 1,
            strides: ScenarioParams::default().strides as i32,
            speed_m_s: 0.0,
            gait: 1,
            foot_motion: 1,
            physics: 2,
            mount_roll_deg: 0.0,
            mount_pitch_deg: 0.0,
            mount_yaw_deg: 0.0,
            harshness: GaitParams::default().harshness,
            imu: 2,
            sample_period_s: 0.004,
            seed: 1,
            errors: ErrorOverrides::default(),
        }
    }
}

/// One output sample: the IMU sample and the truth it stands for.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Sample {
    imu: [f64; 6],
    /// Position NED (m), velocity NED (m/s), roll, pitch, yaw (rad).
    truth: [f64; 9],
    stance: bool,
}

/// The model: settings, the current sample and its index once initialised, and the stream
/// that makes the next samples (not part of a saved state: a restored model replays the walk
/// up to its index at its next step).
#[derive(Debug, Default, Serialize, Deserialize)]
pub struct GaitModel {
    settings: Settings,
    /// Index of the current sample.
    index: usize,
    /// The current sample (the outputs); `None` before initialisation.
    current: Option<Sample>,
    #[serde(skip)]
    source: Option<Box<Source>>,
    /// A sample was clipped at the sensor's range and said so (once per walk).
    #[serde(default)]
    clipped_said: bool,
    /// The warning about it, for the glue to log.
    #[serde(skip)]
    warning: Option<String>,
}

impl Clone for GaitModel {
    /// The settings and the current sample; the clone replays the walk to its index when it
    /// steps (rapier's world cannot be copied).
    fn clone(&self) -> Self {
        Self {
            settings: self.settings,
            index: self.index,
            current: self.current,
            source: None,
            clipped_said: self.clipped_said,
            warning: None,
        }
    }
}

/// The walk and its IMU as a stream: physics, truth and IMU model one sample at a time.
struct Source {
    walk: gait::WalkStream,
    imu: zupt_gait_sim::imu_model::ImuStream,
    /// The IMU model, to tell a clipped sample ([`ImuModel::clipped`]).
    model: ImuModel,
}

impl std::fmt::Debug for Source {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Source")
    }
}

impl Source {
    /// The next IMU sample and the truth it stands for; `None` at the end of the walk.
    fn next(&mut self) -> Result<Option<Sample>, String> {
        while let Some(t) = self.walk.next_truth().map_err(|e| e.to_string())? {
            let x = self.imu.push(&zupt_gait_sim::imu_model::TrueImu {
                t_s: t.t_s,
                f_b: t.f_b,
                w_b: t.w_b,
            });
            if let Some(x) = x {
                let e = zupt_core::math::euler_from_dcm(&zupt_core::math::dcm_unit(
                    t.q_nb.quaternion(),
                ));
                let (roll, pitch, yaw) = (e.x, e.y, e.z);
                return Ok(Some(Sample {
                    imu: [
                        x.acc_m_s2.x,
                        x.acc_m_s2.y,
                        x.acc_m_s2.z,
                        x.gyro_rad_s.x,
                        x.gyro_rad_s.y,
                        x.gyro_rad_s.z,
                    ],
                    truth: [
                        t.pos_m.x,
                        t.pos_m.y,
                        t.pos_m.z,
                        t.vel_m_s.x,
                        t.vel_m_s.y,
                        t.vel_m_s.z,
                        roll,
                        pitch,
                        yaw,
                    ],
                    stance: t.foot_flat,
                }));
            }
        }
        Ok(None)
    }
}

/// Output names, in value-reference order from 0.
const OUTPUTS: [(&str, Option<&str>, &str); 15] = [
    (
        "acc_x",
        Some("m/s2"),
        "specific force along IMU body axis x (m/s²)",
    ),
    (
        "acc_y",
        Some("m/s2"),
        "specific force along IMU body axis y (m/s²)",
    ),
    (
        "acc_z",
        Some("m/s2"),
        "specific force along IMU body axis z (m/s²)",
    ),
    (
        "gyro_x",
        Some("rad/s"),
        "angular rate about IMU body axis x (rad/s)",
    ),
    (
        "gyro_y",
        Some("rad/s"),
        "angular rate about IMU body axis y (rad/s)",
    ),
    (
        "gyro_z",
        Some("rad/s"),
        "angular rate about IMU body axis z (rad/s)",
    ),
    ("true_pos_n", Some("m"), "true IMU position, north (m)"),
    ("true_pos_e", Some("m"), "true IMU position, east (m)"),
    ("true_pos_d", Some("m"), "true IMU position, down (m)"),
    ("true_vel_n", Some("m/s"), "true IMU velocity, north (m/s)"),
    ("true_vel_e", Some("m/s"), "true IMU velocity, east (m/s)"),
    ("true_vel_d", Some("m/s"), "true IMU velocity, down (m/s)"),
    (
        "true_roll",
        Some("rad"),
        "true roll of the IMU body frame w.r.t. NED (rad)",
    ),
    ("true_pitch", Some("rad"), "true pitch (rad)"),
    ("true_yaw", Some("rad"), "true yaw (rad)"),
];
/// Value reference of `true_stance`.
const VR_STANCE: usize = OUTPUTS.len();
/// Value reference of the first parameter.
const VR_PARAMS: usize = VR_STANCE + 1;

/// The variable table of the GaitSim FMU.
pub fn variables() -> Vec<Variable> {
    let mut v = Vec::new();
    for (i, (name, unit, d)) in OUTPUTS.iter().enumerate() {
        let vr = i as ValueRef;
        v.push(row(
            vr,
            name,
            VarType::Real,
            Causality::Output,
            *unit,
            Some("0.0".into()),
            d,
            Field::Other(i),
        ));
    }
    v.push(row(
        VR_STANCE as ValueRef,
        "true_stance",
        VarType::Boolean,
        Causality::Output,
        None,
        Some("false".into()),
        "true foot-flat phase of the sample",
        Field::Other(VR_STANCE),
    ));
    let defaults = Settings::default();
    for (k, p) in PARAMS.iter().enumerate() {
        let vr = VR_PARAMS + k;
        let start = (p.get)(&defaults).xml();
        v.push(row(
            vr as ValueRef,
            p.name,
            p.ty,
            Causality::Parameter,
            p.unit,
            Some(start),
            p.description,
            Field::Other(vr),
        ));
    }
    v
}

/// What GaitSim's model descriptions say besides the variables.
fn description() -> crate::variables::Description<'static> {
    crate::variables::Description {
        name: "GaitSim",
        guid: GUID,
        description: "Simulated foot-mounted IMU (zupt-gait-sim: a rapier3d foot and an IMU error model), as zupt simulate: one IMU sample per doStep at sample_period, outputs named as the ZuptEstimator's inputs, and the truth. The outputs at communication time t are the IMU sample over [t, t + sample_period] (stamped t + sample_period in zupt simulate's imu.csv) and the truth at that stamp, so that an estimator stepped from t with them gets the sample of its step.",
        enumeration: None,
        step_s: Settings::default().sample_period_s,
    }
}

/// The model description XML of the GaitSim FMU (FMI 2.0).
pub fn model_description_xml() -> String {
    crate::variables::xml(&description(), &variables())
}

/// The FMI 3.0 model description of the GaitSim FMU, from the same table.
pub fn model_description3_xml() -> String {
    crate::description3::xml(&description(), &variables())
}

fn param_index(vr: usize) -> Option<usize> {
    vr.checked_sub(VR_PARAMS).filter(|k| *k < PARAMS.len())
}

impl GaitModel {
    fn param(vr: usize) -> Option<&'static Param> {
        param_index(vr).map(|k| &PARAMS[k])
    }

    fn param_real(&self, vr: usize) -> Result<f64, String> {
        match Self::param(vr).map(|p| (p.get)(&self.settings)) {
            Some(Value::Real(x)) => Ok(x),
            _ => Err(format!("value reference {vr} is not a Real parameter")),
        }
    }

    fn param_int(&self, vr: usize) -> Result<i32, String> {
        match Self::param(vr).map(|p| (p.get)(&self.settings)) {
            Some(Value::Integer(x)) => Ok(x),
            _ => Err(format!("value reference {vr} is not an Integer parameter")),
        }
    }

    /// Store `v` in parameter `vr` (checked, and only while configuring).
    fn set_param(&mut self, vr: ValueRef, v: Value, phase: Phase) -> Result<(), String> {
        let p = Self::param(vr as usize)
            .ok_or_else(|| format!("value reference {vr} is not a parameter"))?;
        if phase == Phase::Running {
            return Err(format!(
                "{} is a fixed parameter: set it before initialization mode ends",
                p.name
            ));
        }
        let ty = match v {
            Value::Real(_) => VarType::Real,
            Value::Integer(_) => VarType::Integer,
            Value::Boolean(_) => VarType::Boolean,
        };
        p.set_typed(&mut self.settings, ty, v)
    }

    /// The IMU model: the preset at `1 / sample_period`, with the error parameters that are set.
    fn imu_model(&self) -> Result<ImuModel, String> {
        let s = &self.settings;
        let e = |x: zupt_gait_sim::Error| x.to_string();
        let mut imu = ImuModel::preset(IMUS[(s.imu - 1) as usize]).map_err(e)?;
        imu.set_output_rate(1.0 / s.sample_period_s).map_err(e)?;
        let o = &s.errors;
        let fx = &mut imu.effects;
        for (v, target, effect) in [
            (
                o.acc_noise_density,
                &mut imu.acc.noise_density,
                &mut fx.white_noise,
            ),
            (
                o.acc_turn_on_bias,
                &mut imu.acc.turn_on_bias,
                &mut fx.turn_on_bias,
            ),
            (
                o.acc_bias_instability,
                &mut imu.acc.bias_instability,
                &mut fx.bias_instability,
            ),
        ] {
            if v >= 0.0 {
                *target = PerAxis::all(v);
                *effect = true;
            }
        }
        for (v, target, effect) in [
            (
                o.gyro_noise_density,
                &mut imu.gyro.noise_density,
                &mut fx.white_noise,
            ),
            (
                o.gyro_turn_on_bias,
                &mut imu.gyro.turn_on_bias,
                &mut fx.turn_on_bias,
            ),
            (
                o.gyro_bias_instability,
                &mut imu.gyro.bias_instability,
                &mut fx.bias_instability,
            ),
        ] {
            if v >= 0.0 {
                *target = PerAxis::all(v);
                *effect = true;
            }
        }
        for (v, range) in [
            (o.acc_range, &mut imu.acc.range),
            (o.gyro_range, &mut imu.gyro.range),
        ] {
            if v > 0.0 {
                *range = v;
                fx.saturation = true;
            }
        }
        imu.validate().map_err(e)?;
        Ok(imu)
    }

    /// How the world is stepped (`physics`: 2 multi-rate, else single).
    fn physics(&self) -> Physics {
        if self.settings.physics == 2 {
            Physics::MultiRate
        } else {
            Physics::Single
        }
    }

    fn current(&self) -> Option<&Sample> {
        self.current.as_ref()
    }

    /// Note the first sample that sits at the sensor's range: the glue logs it as a warning.
    fn say_if_clipped(&mut self, x: &Sample) {
        let Some(model) = self.source.as_ref().map(|s| &s.model) else {
            return;
        };
        let s = zupt_core::ImuSample::new(
            0.0,
            [x.imu[0], x.imu[1], x.imu[2]],
            [x.imu[3], x.imu[4], x.imu[5]],
        );
        let c = model.clipped(std::slice::from_ref(&s));
        let which = match (c.acc > 0, c.gyro > 0) {
            (true, true) => "accelerometer's and gyro's",
            (true, false) => "accelerometer's",
            (false, true) => "gyro's",
            (false, false) => return,
        };
        self.clipped_said = true;
        let wide =
            ImuModel::preset(IMUS[3]).map_or((f64::NAN, f64::NAN), |m| (m.acc.range, m.gyro.range));
        self.warning = Some(format!(
            "{}: sample {} sits at the {which} range (±{:.1} m/s², ±{:.2} rad/s): the walk drives the sensor past it and the model clips as the sensor would (said once per walk); for a larger range, acc_range and gyro_range, or imu = 4 ({}: ±{:.1} m/s², ±{:.2} rad/s) or 1 (ideal)",
            model.name, self.index, model.acc.range, model.gyro.range, IMUS[3], wide.0, wide.1
        ));
    }

    /// The stream of the walk and its IMU, as `zupt simulate` makes them.
    fn source(&self) -> Result<Source, String> {
        let s = &self.settings;
        let e = |x: zupt_gait_sim::Error| x.to_string();
        let imu = self.imu_model()?;
        let kind = if s.gait == 2 {
            GaitKind::Run
        } else {
            GaitKind::Walk
        };
        let motion = if s.foot_motion == 2 {
            FootMotion::Natural
        } else {
            FootMotion::Planar
        };
        let mut g = GaitParams::default()
            .with_foot_motion(motion)
            .with_physics(self.physics());
        g.mount_tilt_deg = [s.mount_roll_deg, s.mount_pitch_deg, s.mount_yaw_deg];
        g.harshness = s.harshness;
        if s.speed_m_s > 0.0 {
            g = g.at_speed(kind, s.speed_m_s).map_err(e)?;
        } else if kind == GaitKind::Run {
            return Err("gait = 2 (run) needs a speed (2.5–4.0 m/s)".into());
        }
        g.validate().map_err(e)?;
        let sp = ScenarioParams {
            strides: s.strides as usize,
            ..Default::default()
        };
        let seed = s.seed as u64;
        let name = scenario::Scenario::ALL[(s.scenario - 1) as usize];
        let fp = scenario::footprints(name, &sp, &g, seed).map_err(e)?;
        let walk = gait::WalkStream::new(&fp, &g, seed).map_err(e)?;
        let model = imu;
        let imu = zupt_gait_sim::imu_model::ImuStream::new(
            &model,
            walk.rate_hz(),
            gait::imu_seed_of(seed),
        )
        .map_err(e)?;
        Ok(Source { walk, imu, model })
    }

    /// A stream positioned just after the current sample: the existing one, or (after a
    /// restored state) a new one replayed up to the current index.
    fn positioned_source(&mut self) -> Result<&mut Source, String> {
        if self.source.is_none() {
            let mut src = self.source()?;
            // A crafted index past the walk is refused before any physics runs.
            let samples = src.walk.len_hint() / src.imu.truth_per_output() + 1;
            if self.index >= samples {
                return Err(format!(
                    "the restored state's sample {} is past the walk's end (at most {samples} samples)",
                    self.index
                ));
            }
            for k in 0..=self.index {
                let got = src.next()?;
                if got.is_none() {
                    return Err(format!(
                        "the restored state's sample {} is past the walk's end ({k} samples)",
                        self.index
                    ));
                }
                if k == self.index && got != self.current {
                    return Err("the restored state does not match its replayed walk".into());
                }
            }
            self.source = Some(Box::new(src));
        }
        Ok(self.source.as_mut().expect("set above"))
    }
}

impl crate::instance::CoSimModel for GaitModel {
    fn var_type(&self, vr: ValueRef) -> Option<VarType> {
        static TABLE: std::sync::LazyLock<Vec<Variable>> = std::sync::LazyLock::new(variables);
        TABLE.get(vr as usize).map(|v| v.ty)
    }
    fn get_real(&self, vr: ValueRef) -> Result<f64, String> {
        let i = vr as usize;
        if i < OUTPUTS.len() {
            let s = self.current();
            return Ok(s.map_or(0.0, |s| if i < 6 { s.imu[i] } else { s.truth[i - 6] }));
        }
        self.param_real(i)
    }
    fn get_integer(&self, vr: ValueRef) -> Result<i32, String> {
        self.param_int(vr as usize)
    }
    fn get_boolean(&self, vr: ValueRef) -> Result<bool, String> {
        if vr as usize == VR_STANCE {
            return Ok(self.current().is_some_and(|s| s.stance));
        }
        Err(format!("value reference {vr} is not a Boolean variable"))
    }
    fn set_real(&mut self, vr: ValueRef, v: f64, phase: Phase) -> Result<(), String> {
        self.param_real(vr as usize)?;
        self.set_param(vr, Value::Real(v), phase)
    }
    fn set_integer(&mut self, vr: ValueRef, v: i32, phase: Phase) -> Result<(), String> {
        self.param_int(vr as usize)?;
        self.set_param(vr, Value::Integer(v), phase)
    }
    fn set_boolean(&mut self, vr: ValueRef, _v: bool, _phase: Phase) -> Result<(), String> {
        Err(format!("value reference {vr} is not a Boolean parameter"))
    }
    fn exit_initialization(&mut self) -> Result<(), String> {
        let mut src = self.source()?;
        self.warning = self
            .physics()
            .sample_rate_warning(src.model.output_rate_hz, "physics = 1 (single rate)");
        let first = src
            .next()?
            .ok_or_else(|| "the walk gave no IMU sample".to_string())?;
        self.index = 0;
        self.current = Some(first);
        self.source = Some(Box::new(src));
        Ok(())
    }
    fn take_warning(&mut self) -> Option<String> {
        self.warning.take()
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError> {
        let ts = self.settings.sample_period_s;
        if !t.is_finite() || !h.is_finite() {
            return Err(StepError::Error(format!(
                "doStep(t = {t}, h = {h}): time and step must be finite"
            )));
        }
        if (h - ts).abs() > STEP_TOLERANCE * ts {
            return Err(StepError::Error(format!(
                "doStep(h = {h}): the communication step must equal sample_period = {ts} s"
            )));
        }
        if self.current.is_none() {
            return Err(StepError::Error("doStep before initialisation".into()));
        }
        let index = self.index;
        let next = self.positioned_source().and_then(|s| s.next());
        match next {
            Ok(Some(x)) => {
                self.index += 1;
                self.current = Some(x);
                if !self.clipped_said {
                    self.say_if_clipped(&x);
                }
                Ok(())
            }
            Ok(None) => {
                use scenario::Scenario;
                let name = Scenario::ALL[(self.settings.scenario - 1) as usize];
                let longer = if matches!(
                    name,
                    Scenario::Straight | Scenario::Random | Scenario::Corridor
                ) {
                    format!(
                        "for a longer walk set the parameter strides (now {}, at most {MAX_STRIDES}) and instantiate again",
                        self.settings.strides
                    )
                } else {
                    format!("scenario {name} has a fixed length; scenario = 1 (straight) or 4 (random) takes strides")
                };
                Err(StepError::Discard(format!(
                    "doStep(t = {t}): the walk has ended after {} samples: no retry can continue it; {longer}",
                    index + 1
                )))
            }
            Err(e) => {
                // The physics failed: the stream's state is unknown; a retry replays it.
                self.source = None;
                Err(StepError::Error(format!("doStep(t = {t}): {e}")))
            }
        }
    }
    fn to_bytes(&self) -> Vec<u8> {
        let mut b = Vec::new();
        ciborium::into_writer(self, &mut b).expect("model serialises");
        b
    }
    fn from_bytes(b: &[u8]) -> Result<Self, String> {
        let m: GaitModel =
            ciborium::from_reader(b).map_err(|e| format!("corrupt FMU state: {e}"))?;
        // Every setting through its parameter's check, so that a crafted state cannot carry
        // what a setter would refuse.
        let mut fresh = Settings::default();
        for p in &PARAMS {
            (p.set)(&mut fresh, p.name, (p.get)(&m.settings))
                .map_err(|e| format!("corrupt FMU state: {e}"))?;
        }
        if m.current.is_none() && m.index != 0 {
            return Err("corrupt FMU state: an index without a sample".into());
        }
        Ok(m)
    }
}

#[cfg(test)]
mod tests;
