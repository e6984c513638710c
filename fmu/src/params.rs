//! A parameter of either FMU, declared once: its name, type, unit, description, how it is read
//! from the model and how it is checked and written ([`Param`]), and the checks the tables
//! share. The estimator's table is `crate::model::params::PARAMS`, GaitSim's
//! `crate::gaitsim::params`; a variable table's rows, start values and the models' get and
//! set calls all come from them.

use crate::variables::VarType;

/// A parameter value of any FMI base type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Value {
    /// fmi2Real.
    Real(f64),
    /// fmi2Integer (and enumerations).
    Integer(i32),
    /// fmi2Boolean.
    Boolean(bool),
}

impl Value {
    /// The start value as the model description writes it.
    pub fn xml(self) -> String {
        match self {
            Value::Real(v) => crate::variables::real(v),
            Value::Integer(v) => v.to_string(),
            Value::Boolean(v) => v.to_string(),
        }
    }
}

/// One parameter of a model of type `M` (the estimator's [`crate::model::Model`], GaitSim's settings):
/// its row and how its value is read and checked and written. Both FMUs declare their
/// parameters as one table of these.
pub struct Param<M: 'static> {
    /// Variable name.
    pub name: &'static str,
    /// Base type.
    pub ty: VarType,
    /// Unit, if it has one.
    pub unit: Option<&'static str>,
    /// Description.
    pub description: &'static str,
    /// Its value in a model.
    pub get: fn(&M) -> Value,
    /// Check `v` (of this parameter's type) and write it; the message names the parameter
    /// (given as the second argument) and the allowed range.
    pub set: fn(&mut M, &str, Value) -> Result<(), String>,
}

impl<M> Param<M> {
    /// Set this parameter of `m` to `v`, a value of the base type `ty` a host's call
    /// carries: a call of another type is refused with a message naming the variable (an
    /// enumeration takes the Integer calls).
    ///
    /// # Errors
    /// The type's or the range check's message.
    pub fn set_typed(&self, m: &mut M, ty: VarType, v: Value) -> Result<(), String> {
        let same = self.ty == ty || (self.ty == VarType::Enumeration && ty == VarType::Integer);
        if !same {
            let t = match ty {
                VarType::Real => "a Real",
                VarType::Boolean => "a Boolean",
                _ => "an Integer",
            };
            return Err(format!("{} is not {t} variable", self.name));
        }
        (self.set)(m, self.name, v)
    }
}

pub(crate) fn real_of(name: &str, v: Value) -> Result<f64, String> {
    match v {
        Value::Real(x) => Ok(x),
        _ => Err(format!("{name} is a Real variable")),
    }
}

pub(crate) fn int_of(name: &str, v: Value) -> Result<i32, String> {
    match v {
        Value::Integer(x) => Ok(x),
        _ => Err(format!("{name} is an Integer variable")),
    }
}

pub(crate) fn finite_pos(name: &str, v: f64) -> Result<f64, String> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(format!("{name} = {v} refused: must be finite and > 0"))
    }
}

pub(crate) fn finite_nonneg(name: &str, v: f64) -> Result<f64, String> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("{name} = {v} refused: must be finite and >= 0"))
    }
}

pub(crate) fn finite(name: &str, v: f64) -> Result<f64, String> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{name} = {v} refused: must be finite"))
    }
}

/// A Gauss-Markov time constant: positive, INF for a random walk.
pub(crate) fn time_constant(name: &str, v: f64) -> Result<f64, String> {
    if v.is_nan() || v <= 0.0 {
        Err(format!(
            "{name} = {v} refused: must be > 0 (INF for a random walk)"
        ))
    } else {
        Ok(v)
    }
}

/// An integer count in `1..=max`.
pub(crate) fn count(name: &str, v: i32, max: usize) -> Result<usize, String> {
    if v < 1 || v as usize > max {
        Err(format!("{name} = {v} refused: must be 1 to {max}"))
    } else {
        Ok(v as usize)
    }
}
