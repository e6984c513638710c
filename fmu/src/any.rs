//! The models this library serves, chosen by the GUID a host instantiates with: the estimator
//! (`ZuptEstimator.fmu`) and the gait generator (`GaitSim.fmu`) share one binary.

use serde::{Deserialize, Serialize};

use crate::gaitsim::GaitModel;
use crate::instance::{CoSimModel, Phase, StepError};
use crate::model::Model;
use crate::variables::ValueRef;

/// One of the library's models.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum AnyModel {
    /// The estimator.
    Estimator(Box<Model>),
    /// The gait generator and IMU model.
    Gait(Box<GaitModel>),
}

impl Default for AnyModel {
    fn default() -> Self {
        AnyModel::Estimator(Box::default())
    }
}

impl AnyModel {
    /// The fresh model of the FMU with `guid`, if it is one of this library's.
    pub fn for_guid(guid: &str) -> Option<Self> {
        if guid == crate::GUID {
            Some(AnyModel::Estimator(Box::default()))
        } else if guid == crate::gaitsim::GUID {
            Some(AnyModel::Gait(Box::default()))
        } else {
            None
        }
    }
}

/// State bytes: a tag (0 estimator, 1 gait generator), then the model's own bytes.
const TAG_ESTIMATOR: u8 = 0;
const TAG_GAIT: u8 = 1;

macro_rules! both {
    ($self:expr, $m:ident => $e:expr) => {
        match $self {
            AnyModel::Estimator($m) => $e,
            AnyModel::Gait($m) => $e,
        }
    };
}

impl CoSimModel for AnyModel {
    fn var_type(&self, vr: ValueRef) -> Option<crate::variables::VarType> {
        both!(self, m => CoSimModel::var_type(&**m, vr))
    }
    fn get_real(&self, vr: ValueRef) -> Result<f64, String> {
        both!(self, m => CoSimModel::get_real(&**m, vr))
    }
    fn get_integer(&self, vr: ValueRef) -> Result<i32, String> {
        both!(self, m => CoSimModel::get_integer(&**m, vr))
    }
    fn get_boolean(&self, vr: ValueRef) -> Result<bool, String> {
        both!(self, m => CoSimModel::get_boolean(&**m, vr))
    }
    fn set_real(&mut self, vr: ValueRef, v: f64, phase: Phase) -> Result<(), String> {
        both!(self, m => CoSimModel::set_real(&mut **m, vr, v, phase))
    }
    fn set_integer(&mut self, vr: ValueRef, v: i32, phase: Phase) -> Result<(), String> {
        both!(self, m => CoSimModel::set_integer(&mut **m, vr, v, phase))
    }
    fn set_boolean(&mut self, vr: ValueRef, v: bool, phase: Phase) -> Result<(), String> {
        both!(self, m => CoSimModel::set_boolean(&mut **m, vr, v, phase))
    }
    fn exit_initialization(&mut self) -> Result<(), String> {
        both!(self, m => CoSimModel::exit_initialization(&mut **m))
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError> {
        both!(self, m => CoSimModel::do_step(&mut **m, t, h))
    }
    fn take_warning(&mut self) -> Option<String> {
        both!(self, m => CoSimModel::take_warning(&mut **m))
    }
    fn fresh(&self) -> Self {
        match self {
            AnyModel::Estimator(_) => AnyModel::Estimator(Box::default()),
            AnyModel::Gait(_) => AnyModel::Gait(Box::default()),
        }
    }
    fn to_bytes(&self) -> Vec<u8> {
        let (tag, mut b) = match self {
            AnyModel::Estimator(m) => (TAG_ESTIMATOR, CoSimModel::to_bytes(&**m)),
            AnyModel::Gait(m) => (TAG_GAIT, CoSimModel::to_bytes(&**m)),
        };
        b.insert(0, tag);
        b
    }
    fn from_bytes(b: &[u8]) -> Result<Self, String> {
        match b.split_first() {
            Some((&TAG_ESTIMATOR, rest)) => Ok(AnyModel::Estimator(Box::new(
                <Model as CoSimModel>::from_bytes(rest)?,
            ))),
            Some((&TAG_GAIT, rest)) => Ok(AnyModel::Gait(Box::new(
                <GaitModel as CoSimModel>::from_bytes(rest)?,
            ))),
            _ => Err("corrupt FMU state: unknown model".into()),
        }
    }
}
