//! The gait generator and IMU error model as an FMU model, modelIdentifier `GaitSim`: the
//! simulator of `zupt simulate` behind get/set/step, one IMU sample per `doStep`.
//!
//! At `fmi2ExitInitializationMode` it simulates the whole walk as `zupt simulate` does
//! (footprints of the scenario, the rapier3d foot, the IMU model at `1 / sample_period`, the
//! same seeds), so its samples are bit for bit those of `zupt simulate`'s `imu.csv` at that
//! rate. The physics is not streamed: initialisation holds the whole walk's truth at the
//! physics rate (about 2.5 MB per simulated second at peak: `zupt simulate --strides 100`, a
//! 114 s walk, peaks at 292 MB, `/usr/bin/time`), then keeps 136 B per IMU sample. After initialisation the outputs are sample
//! 0; each `doStep` advances one sample; past the last sample the outputs hold it and
//! `fmi2DoStep` answers fmi2Discard with fmi2Terminated, as for the end of a recording.

use serde::{Deserialize, Serialize};
use zupt_core::ImuSample;
use zupt_gait_sim::gait::{self, FootMotion, GaitKind, GaitParams};
use zupt_gait_sim::imu_model::ImuModel;
use zupt_gait_sim::scenario::{self, ScenarioParams};

use crate::instance::{Phase, StepError};
use crate::variables::{row, Causality, Field, ValueRef, VarType, Variable};

/// The GUID of the GaitSim FMU (changes when its variables change).
pub const GUID: &str = "{b7d3f0a4-2c61-4e8e-9f35-6a0c1d9e4b27}";

/// Relative tolerance with which a communication step must equal the sample period.
const STEP_TOLERANCE: f64 = 1e-6;
/// Most strides a walk may have: about 550 s of walking, 1.4 GB at the peak of initialisation
/// (the simulator's own limit, 7,200 s, would be far more than a host process should take).
pub const MAX_STRIDES: i32 = 500;

/// IMU presets, by their Integer code 1…4.
const IMUS: [&str; 4] = zupt_gait_sim::imu_model::PRESETS;

/// The parameters (what `zupt simulate` takes).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Settings {
    /// Scenario, 1…4 of [`scenario::SCENARIOS`] (default 1, straight).
    pub scenario: i32,
    /// Strides of `straight` and `random`.
    pub strides: i32,
    /// Gait speed (m/s); 0: the default 1.3 m, 1.1 s walk.
    pub speed_m_s: f64,
    /// 1 walk, 2 run.
    pub gait: i32,
    /// 1 planar, 2 natural.
    pub foot_motion: i32,
    /// Heel-strike harshness, 0…1.
    pub harshness: f64,
    /// IMU preset, 1…4 of [`zupt_gait_sim::imu_model::PRESETS`] (default 2, bmi085).
    pub imu: i32,
    /// IMU sample period (s); the communication step.
    pub sample_period_s: f64,
    /// Seed of the walk (and, derived, of the IMU errors).
    pub seed: i32,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            scenario: 1,
            strides: ScenarioParams::default().strides as i32,
            speed_m_s: 0.0,
            gait: 1,
            foot_motion: 1,
            harshness: GaitParams::default().harshness,
            imu: 2,
            sample_period_s: 0.004,
            seed: 1,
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

/// The model: settings, the simulated samples once initialised, and the current index.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct GaitModel {
    settings: Settings,
    samples: Vec<Sample>,
    index: usize,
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

/// Parameters: name, type, unit, description; value references from [`VR_PARAMS`] on.
const PARAMS: [(&str, VarType, Option<&str>, &str); 9] = [
    (
        "scenario",
        VarType::Integer,
        None,
        "scenario: 1 straight, 2 rectangle, 3 figure8, 4 random (zupt simulate --scenario)",
    ),
    (
        "strides",
        VarType::Integer,
        None,
        "strides of the straight and random scenarios (1 to 500)",
    ),
    (
        "speed",
        VarType::Real,
        Some("m/s"),
        "gait speed (m/s): 0.5-2.0 walking, 2.5-4.0 running; 0 the default 1.3 m, 1.1 s walk",
    ),
    (
        "gait",
        VarType::Integer,
        None,
        "1 walk, 2 run (running needs a speed)",
    ),
    (
        "foot_motion",
        VarType::Integer,
        None,
        "1 planar, 2 natural (toe-out, inversion, sway, swing yaw, stride variation)",
    ),
    (
        "harshness",
        VarType::Real,
        None,
        "heel-strike harshness, 0 to 1",
    ),
    (
        "imu",
        VarType::Integer,
        None,
        "IMU preset: 1 ideal, 2 bmi085, 3 adis16465-2, 4 3dm-gx2",
    ),
    (
        "sample_period",
        VarType::Real,
        Some("s"),
        "IMU sample period (s); the communication step must equal it",
    ),
    (
        "seed",
        VarType::Integer,
        None,
        "seed of the walk and (derived) of the IMU errors, >= 0",
    ),
];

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
    let m = GaitModel::default();
    for (k, (name, ty, unit, d)) in PARAMS.iter().enumerate() {
        let vr = VR_PARAMS + k;
        let start = match ty {
            VarType::Real => crate::variables::real(m.param_real(vr).expect("a Real")),
            _ => m.param_int(vr).expect("an Integer").to_string(),
        };
        v.push(row(
            vr as ValueRef,
            name,
            *ty,
            Causality::Parameter,
            *unit,
            Some(start),
            d,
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
        description: "Simulated foot-mounted IMU (zupt-gait-sim: a rapier3d foot and an IMU error model), as zupt simulate: one IMU sample per doStep at sample_period, outputs named as the ZuptEstimator's inputs, and the truth.",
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
    fn param_real(&self, vr: usize) -> Result<f64, String> {
        let s = &self.settings;
        match param_index(vr).map(|k| PARAMS[k].0) {
            Some("speed") => Ok(s.speed_m_s),
            Some("harshness") => Ok(s.harshness),
            Some("sample_period") => Ok(s.sample_period_s),
            _ => Err(format!("value reference {vr} is not a Real parameter")),
        }
    }

    fn param_int(&self, vr: usize) -> Result<i32, String> {
        let s = &self.settings;
        match param_index(vr).map(|k| PARAMS[k].0) {
            Some("scenario") => Ok(s.scenario),
            Some("strides") => Ok(s.strides),
            Some("gait") => Ok(s.gait),
            Some("foot_motion") => Ok(s.foot_motion),
            Some("imu") => Ok(s.imu),
            Some("seed") => Ok(s.seed),
            _ => Err(format!("value reference {vr} is not an Integer parameter")),
        }
    }

    fn current(&self) -> Option<&Sample> {
        self.samples.get(self.index)
    }

    /// The walk and its IMU, as `zupt simulate` makes them.
    fn simulate(&self) -> Result<Vec<Sample>, String> {
        let s = &self.settings;
        let e = |x: zupt_gait_sim::Error| x.to_string();
        let mut imu = ImuModel::preset(IMUS[(s.imu - 1) as usize]).map_err(e)?;
        imu.set_output_rate(1.0 / s.sample_period_s).map_err(e)?;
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
        let mut g = GaitParams::default().with_foot_motion(motion);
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
        let name = scenario::SCENARIOS[(s.scenario - 1) as usize];
        let fp = scenario::footprints(name, &sp, &g, seed).map_err(e)?;
        let walk = gait::simulate(&fp, &g, seed).map_err(e)?;
        let out: Vec<ImuSample> = imu
            .apply(&walk.true_imu(), walk.rate_hz, gait::imu_seed_of(seed))
            .map_err(e)?;
        Ok(out
            .iter()
            .map(|x| {
                let t = walk.truth_for(x.t_s);
                let (roll, pitch, yaw) = t.q_nb.euler_angles();
                Sample {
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
                }
            })
            .collect())
    }
}

fn refuse_running(vr: ValueRef, phase: Phase) -> Result<(), String> {
    if phase == Phase::Running {
        let name = param_index(vr as usize).map_or("?", |k| PARAMS[k].0);
        return Err(format!(
            "{name} is a fixed parameter: set it before initialization mode ends"
        ));
    }
    Ok(())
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
        refuse_running(vr, phase)?;
        let s = &mut self.settings;
        match param_index(vr as usize).map(|k| PARAMS[k].0) {
            Some("speed") if v == 0.0 || (v.is_finite() && v > 0.0) => s.speed_m_s = v,
            Some("harshness") if (0.0..=1.0).contains(&v) => s.harshness = v,
            Some("sample_period") if v.is_finite() && v > 0.0 && v <= 1.0 => s.sample_period_s = v,
            Some(n) => return Err(format!("{n} = {v} refused: out of range")),
            None => unreachable!("checked above"),
        }
        Ok(())
    }
    fn set_integer(&mut self, vr: ValueRef, v: i32, phase: Phase) -> Result<(), String> {
        self.param_int(vr as usize)?;
        refuse_running(vr, phase)?;
        let s = &mut self.settings;
        let ok = |lo: i32, hi: i32| (lo..=hi).contains(&v);
        match param_index(vr as usize).map(|k| PARAMS[k].0) {
            Some("scenario") if ok(1, 4) => s.scenario = v,
            Some("strides") if ok(1, MAX_STRIDES) => s.strides = v,
            Some("gait") if ok(1, 2) => s.gait = v,
            Some("foot_motion") if ok(1, 2) => s.foot_motion = v,
            Some("imu") if ok(1, 4) => s.imu = v,
            Some("seed") if v >= 0 => s.seed = v,
            Some(n) => return Err(format!("{n} = {v} refused: out of range")),
            None => unreachable!("checked above"),
        }
        Ok(())
    }
    fn set_boolean(&mut self, vr: ValueRef, _v: bool, _phase: Phase) -> Result<(), String> {
        Err(format!("value reference {vr} is not a Boolean parameter"))
    }
    fn exit_initialization(&mut self) -> Result<(), String> {
        self.samples = self.simulate()?;
        self.index = 0;
        if self.samples.is_empty() {
            return Err("the walk gave no IMU sample".into());
        }
        Ok(())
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
        if self.index + 1 >= self.samples.len() {
            return Err(StepError::Discard(format!(
                "doStep(t = {t}): the walk has ended ({} samples)",
                self.samples.len()
            )));
        }
        self.index += 1;
        Ok(())
    }
    fn to_bytes(&self) -> Vec<u8> {
        let mut b = Vec::new();
        ciborium::into_writer(self, &mut b).expect("model serialises");
        b
    }
    fn from_bytes(b: &[u8]) -> Result<Self, String> {
        let m: GaitModel =
            ciborium::from_reader(b).map_err(|e| format!("corrupt FMU state: {e}"))?;
        if m.index > m.samples.len() {
            return Err("corrupt FMU state: index past the samples".into());
        }
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instance::CoSimModel;

    /// The checked-in `modelDescription/GaitSim.xml` is the one the table generates.
    #[test]
    fn checked_in_model_description_is_current() {
        let p = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../modelDescription/GaitSim.xml"
        );
        let on_disk = std::fs::read_to_string(p).expect("modelDescription/GaitSim.xml");
        assert!(
            on_disk == model_description_xml(),
            "{p} is stale: run `cargo xtask model-description`"
        );
    }

    /// Value references are the row indices; every parameter reads back its start value and
    /// refuses an out-of-range value, and no parameter can be set once running.
    #[test]
    fn table_matches_the_model_and_ranges_are_checked() {
        let mut m = GaitModel::default();
        for (i, v) in variables().iter().enumerate() {
            assert_eq!(v.vr as usize, i);
            if v.causality != Causality::Parameter {
                continue;
            }
            let start = v.start.clone().unwrap();
            match v.ty {
                VarType::Real => {
                    let got = m.get_real(v.vr).unwrap();
                    assert_eq!(crate::variables::real(got), start, "{}", v.name);
                    assert!(m.set_real(v.vr, f64::NAN, Phase::Configuring).is_err());
                    assert!(m.set_real(v.vr, got, Phase::Running).is_err());
                }
                _ => {
                    let got = m.get_integer(v.vr).unwrap();
                    assert_eq!(got.to_string(), start, "{}", v.name);
                    assert!(m.set_integer(v.vr, -1, Phase::Configuring).is_err());
                    assert!(m.set_integer(v.vr, got, Phase::Running).is_err());
                }
            }
        }
        // Running needs a speed.
        let vr = |n: &str| variables().iter().find(|v| v.name == n).unwrap().vr;
        m.set_integer(vr("gait"), 2, Phase::Configuring).unwrap();
        assert!(m
            .exit_initialization()
            .unwrap_err()
            .contains("needs a speed"));
        // More strides than the bound are refused when set, before any simulation.
        let mut long = GaitModel::default();
        assert!(long
            .set_integer(vr("strides"), MAX_STRIDES + 1, Phase::Configuring)
            .is_err());
    }
}
