//! The estimator as an FMU model: parameters, inputs, outputs and one step per sample.
//! It knows the estimator only as "configure, push a sample, read the latest output".

pub mod params;
pub mod table;

use serde::{Deserialize, Serialize};
use zupt_core::{Config, ImuSample, Navigator, Output};

use crate::instance::{CoSimModel, Phase, StepError};
use crate::params::Value;
use crate::variables::{Field, OutputField, ValueRef, VarType, OUTPUT_REALS};
use params::PARAMS;

/// Relative tolerance with which a communication step must equal the sample period.
pub const STEP_TOLERANCE: f64 = 1e-6;

/// What the model holds: everything needed to continue bit-identically (serialisable by value).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Model {
    pub(crate) variant: i32,
    /// Knob values; the structural fields are replaced by the variant's preset at initialisation.
    pub(crate) knobs: Config,
    /// Inputs as bit patterns (so that a NaN set by the host survives serialisation).
    input_bits: [u64; 6],
    nav: Option<Navigator>,
    latest: Option<OutputSer>,
}

/// The fields of [`Output`] the FMU reports: the Real outputs flat, in the order of
/// [`crate::variables::OutputField::real_slot`], and the stance flag.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct OutputSer {
    reals: [f64; OUTPUT_REALS],
    stance: bool,
}

impl From<&Output> for OutputSer {
    fn from(o: &Output) -> Self {
        let s = &o.state;
        let triads = [
            s.pos_m,
            s.vel_m_s,
            o.euler_rad,
            s.bias_acc_m_s2,
            s.bias_gyro_rad_s,
            o.pos_std_m,
        ];
        let mut reals = [0.0; OUTPUT_REALS];
        for (t, v) in triads.iter().enumerate() {
            reals[3 * t..3 * t + 3].copy_from_slice(v.as_slice());
        }
        reals[OUTPUT_REALS - 1] = o.yaw_std_rad;
        OutputSer {
            reals,
            stance: o.stance,
        }
    }
}

impl Default for Model {
    fn default() -> Self {
        Self {
            variant: crate::variables::DEFAULT_VARIANT,
            knobs: Config::default(),
            input_bits: [0f64.to_bits(); 6],
            nav: None,
            latest: None,
        }
    }
}

impl Model {
    /// The configuration the filter runs with: the variant's preset with the knobs applied.
    ///
    /// # Errors
    /// A message naming the first invalid value.
    pub fn config(&self) -> Result<Config, String> {
        let mut c = Config::variant(
            u8::try_from(self.variant)
                .map_err(|_| format!("variant = {} refused: must be 1 to 7", self.variant))?,
        )
        .map_err(|e| e.to_string())?;
        let k = &self.knobs;
        c.sample_period_s = k.sample_period_s;
        c.gravity_m_s2 = k.gravity_m_s2;
        c.detector = k.detector;
        c.initial_heading_rad = k.initial_heading_rad;
        c.alignment_samples = k.alignment_samples;
        c.process_noise = k.process_noise;
        c.zupt_sigma_m_s = k.zupt_sigma_m_s;
        c.zupt_lever_arm_m = k.zupt_lever_arm_m;
        c.force_attitude = k.force_attitude;
        c.height_hold = k.height_hold;
        c.zaru_sigma_rad_s = k.zaru_sigma_rad_s;
        c.zaru_gate = k.zaru_gate;
        c.initial_sigma = k.initial_sigma;
        c.gm_tau_acc_s = k.gm_tau_acc_s;
        c.gm_tau_gyro_s = k.gm_tau_gyro_s;
        c.openshoe_bias_zeroing = k.openshoe_bias_zeroing;
        c.validate().map_err(|e| e.to_string())?;
        Ok(c)
    }

    /// Start the filter (at the end of initialisation).
    ///
    /// # Errors
    /// A message naming an invalid parameter.
    pub fn initialize(&mut self) -> Result<(), String> {
        let cfg = self.config()?;
        self.nav = Some(Navigator::new(&cfg).map_err(|e| e.to_string())?);
        self.latest = None;
        Ok(())
    }

    /// Is the filter running?
    pub fn initialized(&self) -> bool {
        self.nav.is_some()
    }

    /// Real output `slot` of the latest output record (zero before the first output).
    #[inline]
    fn output_real(&self, slot: usize) -> f64 {
        self.latest.as_ref().map_or(0.0, |o| o.reals[slot])
    }

    /// Real value of `field` (Real variables only).
    #[inline]
    pub fn get_real(&self, field: Field) -> Result<f64, String> {
        Ok(match field {
            Field::Input(i) => f64::from_bits(self.input_bits[i]),
            Field::Output(of) => match of.real_slot() {
                Some(s) => self.output_real(s),
                None => return Err("not a Real variable".into()),
            },
            Field::Param(i) => match (PARAMS[i].get)(self) {
                Value::Real(x) => x,
                _ => return Err("not a Real variable".into()),
            },
            Field::Other(_) => return Err("not a variable of this model".into()),
        })
    }

    /// Set a Real variable. Inputs take any value (checked at `doStep`); parameters are range-checked here.
    pub fn set_real(&mut self, field: Field, name: &str, v: f64) -> Result<(), String> {
        match field {
            Field::Input(i) => self.input_bits[i] = v.to_bits(),
            Field::Output(_) => return Err(format!("{name} is an output")),
            Field::Param(i) => return self.set_param(i, VarType::Real, Value::Real(v)),
            Field::Other(_) => return Err(format!("{name} is not a variable of this model")),
        }
        Ok(())
    }

    /// Set parameter `i` of [`PARAMS`] to `v`, which must be of type `ty`.
    fn set_param(&mut self, i: usize, ty: VarType, v: Value) -> Result<(), String> {
        PARAMS[i].set_typed(self, ty, v)
    }

    /// Integer (or enumeration) value of `field`.
    pub fn get_integer(&self, field: Field) -> Result<i32, String> {
        match field {
            Field::Output(OutputField::Samples) => Ok(self
                .nav
                .as_ref()
                .map(|n| n.processed().min(i32::MAX as u64) as i32)
                .unwrap_or(0)),
            Field::Param(i) => match (PARAMS[i].get)(self) {
                Value::Integer(x) => Ok(x),
                _ => Err("not an Integer variable".into()),
            },
            _ => Err("not an Integer variable".into()),
        }
    }

    /// Set an Integer (or enumeration) parameter, range-checked.
    pub fn set_integer(&mut self, field: Field, name: &str, v: i32) -> Result<(), String> {
        match field {
            Field::Param(i) => self.set_param(i, VarType::Integer, Value::Integer(v)),
            Field::Output(_) => Err(format!("{name} is an output")),
            _ => Err(format!("{name} is not an Integer variable")),
        }
    }

    /// Boolean value of `field`.
    pub fn get_boolean(&self, field: Field) -> Result<bool, String> {
        match field {
            Field::Output(OutputField::Stance) => {
                Ok(self.latest.map(|o| o.stance).unwrap_or(false))
            }
            Field::Param(i) => match (PARAMS[i].get)(self) {
                Value::Boolean(b) => Ok(b),
                _ => Err("not a Boolean variable".into()),
            },
            _ => Err("not a Boolean variable".into()),
        }
    }

    /// Set a Boolean parameter.
    pub fn set_boolean(&mut self, field: Field, name: &str, v: bool) -> Result<(), String> {
        match field {
            Field::Param(i) => self.set_param(i, VarType::Boolean, Value::Boolean(v)),
            Field::Output(_) => Err(format!("{name} is an output")),
            _ => Err(format!("{name} is not a Boolean variable")),
        }
    }

    /// One communication step `[t, t + h]`: consumes the inputs set at its start as the sample at time `t`.
    ///
    /// # Errors
    /// [`StepError::Error`] for a step size other than the sample period or a non-finite time;
    /// [`StepError::Discard`] for non-finite inputs or a time that does not increase (the model is unchanged).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError> {
        let nav = self
            .nav
            .as_mut()
            .ok_or_else(|| StepError::Error("not initialised".into()))?;
        let ts = nav.config().sample_period_s;
        if !t.is_finite() || !h.is_finite() {
            return Err(StepError::Error(format!(
                "doStep(t = {t}, h = {h}): time and step must be finite"
            )));
        }
        if (h - ts).abs() > STEP_TOLERANCE * ts {
            return Err(StepError::Error(format!(
                "doStep(h = {h}): the communication step must equal sample_period = {ts} s (canHandleVariableCommunicationStepSize = false)"
            )));
        }
        let u: [f64; 6] = self.input_bits.map(f64::from_bits);
        if u.iter().any(|v| !v.is_finite()) {
            return Err(StepError::Discard(format!("doStep(t = {t}): input not finite: acc = {:?}, gyro = {:?}; sample skipped, filter unchanged (the same input cannot succeed on a retry; a corrected input can)", &u[..3], &u[3..])));
        }
        let s = ImuSample::new(t, [u[0], u[1], u[2]], [u[3], u[4], u[5]]);
        let mut latest = self.latest;
        nav.push(s, None, |o| latest = Some(o.into()))
            .map_err(|e| {
                StepError::Discard(format!(
                    "doStep(t = {t}): {e} (the same input cannot succeed on a retry; a corrected input can)"
                ))
            })?;
        self.latest = latest;
        Ok(())
    }

    /// The state as bytes: CBOR, which keeps every float exactly (INF and NaN included); the
    /// instance frames it with a version, a length and a checksum.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut b = Vec::new();
        ciborium::into_writer(self, &mut b).expect("model serialises");
        b
    }

    /// A model from [`Model::to_bytes`], checked as a configuration from the host would be.
    ///
    /// # Errors
    /// A message if the bytes do not decode, or decode to settings out of range.
    pub fn from_bytes(b: &[u8]) -> Result<Self, String> {
        let m: Model = ciborium::from_reader(b).map_err(|e| format!("corrupt FMU state: {e}"))?;
        if !(1..=7).contains(&m.variant) {
            return Err(format!("corrupt FMU state: variant {}", m.variant));
        }
        m.knobs
            .validate()
            .map_err(|e| format!("corrupt FMU state: {e}"))?;
        if let Some(nav) = &m.nav {
            nav.config()
                .validate()
                .map_err(|e| format!("corrupt FMU state: {e}"))?;
        }
        Ok(m)
    }
}

#[inline]
fn lookup(vr: ValueRef) -> Result<(Field, &'static str), String> {
    table::table()
        .get(vr as usize)
        .map(|v| (v.field, v.name.as_str()))
        .ok_or_else(|| format!("unknown value reference {vr}"))
}

fn is_param(f: Field) -> bool {
    matches!(f, Field::Param(_))
}

impl CoSimModel for Model {
    fn var_type(&self, vr: ValueRef) -> Option<VarType> {
        table::table().get(vr as usize).map(|v| v.ty)
    }
    fn get_real(&self, vr: ValueRef) -> Result<f64, String> {
        let v = table::table()
            .get(vr as usize)
            .ok_or_else(|| format!("unknown value reference {vr}"))?;
        if let Some(s) = v.real_slot {
            return Ok(self.output_real(s));
        }
        Model::get_real(self, v.field).map_err(|e| format!("{} (vr {vr}): {e}", v.name))
    }
    fn get_integer(&self, vr: ValueRef) -> Result<i32, String> {
        let (f, n) = lookup(vr)?;
        Model::get_integer(self, f).map_err(|e| format!("{n} (vr {vr}): {e}"))
    }
    fn get_boolean(&self, vr: ValueRef) -> Result<bool, String> {
        let (f, n) = lookup(vr)?;
        Model::get_boolean(self, f).map_err(|e| format!("{n} (vr {vr}): {e}"))
    }
    fn set_real(&mut self, vr: ValueRef, v: f64, phase: Phase) -> Result<(), String> {
        let (f, n) = lookup(vr)?;
        if is_param(f) && phase == Phase::Running {
            return Err(format!(
                "{n} is a fixed parameter: set it before initialization mode ends"
            ));
        }
        Model::set_real(self, f, n, v)
    }
    fn set_integer(&mut self, vr: ValueRef, v: i32, phase: Phase) -> Result<(), String> {
        let (f, n) = lookup(vr)?;
        if is_param(f) && phase == Phase::Running {
            return Err(format!(
                "{n} is a fixed parameter: set it before initialization mode ends"
            ));
        }
        Model::set_integer(self, f, n, v)
    }
    fn set_boolean(&mut self, vr: ValueRef, v: bool, phase: Phase) -> Result<(), String> {
        let (f, n) = lookup(vr)?;
        if is_param(f) && phase == Phase::Running {
            return Err(format!(
                "{n} is a fixed parameter: set it before initialization mode ends"
            ));
        }
        Model::set_boolean(self, f, n, v)
    }
    fn exit_initialization(&mut self) -> Result<(), String> {
        self.initialize()
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError> {
        Model::do_step(self, t, h)
    }
    fn to_bytes(&self) -> Vec<u8> {
        Model::to_bytes(self)
    }
    fn from_bytes(b: &[u8]) -> Result<Self, String> {
        Model::from_bytes(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;
    use zupt_core::NavState;

    /// Every Real output variable reads its own field of the latest output through the
    /// precomputed slot: each field gets a distinct value, and the name of the variable says
    /// which one it must return.
    #[test]
    fn real_outputs_read_their_own_fields() {
        let v3 = |b: f64| Vector3::new(b, b + 0.1, b + 0.2);
        let o = Output {
            index: 7,
            t_s: 1.0,
            state: NavState {
                pos_m: v3(1.0),
                vel_m_s: v3(2.0),
                bias_acc_m_s2: v3(4.0),
                bias_gyro_rad_s: v3(5.0),
                ..Default::default()
            },
            euler_rad: v3(3.0),
            stance: true,
            pos_std_m: v3(6.0),
            yaw_std_rad: 7.0,
        };
        let m = Model {
            latest: Some((&o).into()),
            ..Default::default()
        };
        let mut seen = 0;
        for v in table::table() {
            let Field::Output(of) = v.field else { continue };
            let want = match of {
                OutputField::Pos(i) => o.state.pos_m[i],
                OutputField::Vel(i) => o.state.vel_m_s[i],
                OutputField::Euler(i) => o.euler_rad[i],
                OutputField::BiasAcc(i) => o.state.bias_acc_m_s2[i],
                OutputField::BiasGyro(i) => o.state.bias_gyro_rad_s[i],
                OutputField::PosStd(i) => o.pos_std_m[i],
                OutputField::YawStd => o.yaw_std_rad,
                OutputField::Stance | OutputField::Samples => continue,
            };
            assert_eq!(CoSimModel::get_real(&m, v.vr), Ok(want), "{}", v.name);
            seen += 1;
        }
        assert_eq!(seen, OUTPUT_REALS);
        // Before any output every Real output reads zero.
        let fresh = Model::default();
        let vr = table::table()
            .iter()
            .find(|v| v.real_slot == Some(OUTPUT_REALS - 1))
            .unwrap()
            .vr;
        assert_eq!(CoSimModel::get_real(&fresh, vr), Ok(0.0));
    }
}
