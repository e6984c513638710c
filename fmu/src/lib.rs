//! # zupt-fmu
//!
//! The zupt estimator as an FMI 2.0 and FMI 3.0 co-simulation FMU, modelIdentifier
//! `ZuptEstimator`, and the gait generator with its IMU model, modelIdentifier `GaitSim`
//! ([`gaitsim`]): one binary serves both models and both FMI versions, the model chosen by the
//! GUID (instantiation token) at instantiation ([`any`]). Build and pack them with `cargo xtask
//! fmu` into `target/fmu/{ZuptEstimator,GaitSim}.fmu` (FMI 2.0) and
//! `target/fmu/fmi3/{ZuptEstimator,GaitSim}.fmu` (FMI 3.0, model descriptions from
//! [`description3`]).
//!
//! Layers, after Reference-FMUs and rust-fmi, each using only those before it:
//! [`mod@variables`] (a variable's row, and the model-description XML written from a table),
//! [`params`] (a parameter declared once: its row, start value, getter and checked setter),
//! [`instance`] (generic FMI glue), [`model`] (the estimator behind get/set/step, with its
//! parameters, `model::params`, a Real knob one line, and its variable table, `model::table`,
//! from which `modelDescription.xml` is generated),
//! [`gaitsim`] likewise, [`any`] (the model by GUID; `instance` is its state machine,
//! allowed-state checks, logging and FMU states), and `ffi` (the `extern "C"` shims of both FMI versions, the only module with `unsafe`).
//!
//! Step semantics: the host steps at the IMU sample period (`sample_period`, s); each `doStep`
//! at `t` consumes the inputs set before it as the sample at time `t`. The outputs after a step
//! equal `zupt_core::Navigator`'s latest output: they lag the inputs by `detector_window − 1`
//! samples (the stance detector looks ahead, as OpenShoe's) and, at the start, by the
//! `alignment_samples` used for the initial attitude. `samples` counts the outputs emitted.
//! A communication step other than the sample period is refused with fmi2Error and a log line.

#![deny(unsafe_code)]

pub mod any;
pub mod description3;
#[allow(unsafe_code)]
mod ffi;
pub mod gaitsim;
pub mod instance;
pub mod model;
pub mod params;
pub mod variables;

pub use model::table::{model_description3_xml, model_description_xml, table, variables};

/// The GUID of this FMU (changes when the variables change).
pub const GUID: &str = "{5a1e9c2e-7a3b-4d0b-9a57-3f1e2d4c5b61}";

/// Magic prefix of serialised FMU states.
pub const STATE_MAGIC: &[u8; 8] = b"ZUPTFMU\0";
/// Layout version of serialised FMU states: magic, this version (u32 LE), the length of what
/// follows up to the checksum (u64 LE), the state byte, the last successful time (f64 LE), the
/// model's bytes (a tag, 0 ZuptEstimator or 1 GaitSim, then CBOR: every float exactly, INF and
/// NaN included), and a CRC-32 of everything
/// before it (u32 LE).
pub const STATE_VERSION: u32 = 6;
