//! Generic FMI 2.0 co-simulation glue: the instance state machine, the allowed-state check of
//! every call, logging, FMU-state snapshots. It knows the model only through [`CoSimModel`].

use crate::variables::ValueRef;

/// fmi2Status.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(i32)]
pub enum Status {
    /// fmi2OK.
    Ok = 0,
    /// fmi2Warning.
    Warning = 1,
    /// fmi2Discard.
    Discard = 2,
    /// fmi2Error.
    Error = 3,
    /// fmi2Fatal.
    Fatal = 4,
    /// fmi2Pending.
    Pending = 5,
}

/// The instance's place in the FMI 2.0 co-simulation state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum FmiState {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated = 1,
    /// Between fmi2EnterInitializationMode and fmi2ExitInitializationMode.
    InitializationMode = 2,
    /// Stepping (slaveInitialized / stepComplete).
    StepComplete = 4,
    /// After fmi2Terminate.
    Terminated = 8,
    /// After an internal failure; fmi2Reset recovers.
    Error = 16,
}

impl FmiState {
    fn from_u8(b: u8) -> Option<Self> {
        Some(match b {
            1 => FmiState::Instantiated,
            2 => FmiState::InitializationMode,
            4 => FmiState::StepComplete,
            8 => FmiState::Terminated,
            16 => FmiState::Error,
            _ => return None,
        })
    }
}

/// Allowed-state masks, after the FMI 2.0 co-simulation state table.
pub mod allowed {
    use super::FmiState::*;
    const fn m(s: &[super::FmiState]) -> u8 {
        let mut b = 0;
        let mut i = 0;
        while i < s.len() {
            b |= s[i] as u8;
            i += 1;
        }
        b
    }
    /// fmi2SetupExperiment, fmi2EnterInitializationMode.
    pub const SETUP: u8 = m(&[Instantiated]);
    /// fmi2ExitInitializationMode.
    pub const EXIT_INIT: u8 = m(&[InitializationMode]);
    /// fmi2GetReal/Integer/Boolean/String.
    pub const GET: u8 = m(&[InitializationMode, StepComplete, Terminated, Error]);
    /// fmi2SetReal/Integer/Boolean/String.
    pub const SET: u8 = m(&[Instantiated, InitializationMode, StepComplete]);
    /// fmi2DoStep, fmi2Terminate.
    pub const STEP: u8 = m(&[StepComplete]);
    /// fmi2GetStatus and friends.
    pub const STATUS: u8 = m(&[StepComplete, Terminated, Error]);
    /// FMU-state functions, fmi2Reset, fmi2SetDebugLogging.
    pub const ANY: u8 = m(&[
        Instantiated,
        InitializationMode,
        StepComplete,
        Terminated,
        Error,
    ]);
}

/// When a set call happens, for the model to decide what may be set.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Instantiated or initialisation mode: parameters and inputs.
    Configuring,
    /// Stepping: inputs only.
    Running,
}

/// A step that did not complete.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError {
    /// The step was refused; the model is as before (fmi2Discard).
    Discard(String),
    /// The call itself is wrong (fmi2Error); the model is as before.
    Error(String),
}

/// What the glue needs of a model.
pub trait CoSimModel: Clone + Default {
    /// The base type of variable `vr` (None for an unknown value reference); FMI 3.0 calls
    /// are typed, so its getters and setters check it.
    fn var_type(&self, vr: ValueRef) -> Option<crate::variables::VarType>;
    /// Real value.
    fn get_real(&self, vr: ValueRef) -> Result<f64, String>;
    /// Integer (or enumeration) value.
    fn get_integer(&self, vr: ValueRef) -> Result<i32, String>;
    /// Boolean value.
    fn get_boolean(&self, vr: ValueRef) -> Result<bool, String>;
    /// Set a Real.
    fn set_real(&mut self, vr: ValueRef, v: f64, phase: Phase) -> Result<(), String>;
    /// Set an Integer.
    fn set_integer(&mut self, vr: ValueRef, v: i32, phase: Phase) -> Result<(), String>;
    /// Set a Boolean.
    fn set_boolean(&mut self, vr: ValueRef, v: bool, phase: Phase) -> Result<(), String>;
    /// End of initialisation: validate and start.
    fn exit_initialization(&mut self) -> Result<(), String>;
    /// One communication step.
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), StepError>;
    /// A warning about the last successful step that the glue logs (fmi2Warning, category
    /// `logStatusWarning`); the step's status stays OK. Taken once.
    fn take_warning(&mut self) -> Option<String> {
        None
    }
    /// A fresh model of the same kind (fmi2Reset).
    fn fresh(&self) -> Self {
        Self::default()
    }
    /// State as bytes.
    fn to_bytes(&self) -> Vec<u8>;
    /// State from bytes.
    fn from_bytes(b: &[u8]) -> Result<Self, String>;
}

/// A saved FMU state (fmi2FMUstate points at one).
#[derive(Debug, Clone)]
pub struct Snapshot<M> {
    state: FmiState,
    last_successful_time: f64,
    model: M,
}

/// The FMI version an instance was created through: it names the calls in log lines.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Api {
    /// FMI 2.0 (`fmi2Instantiate`).
    #[default]
    Fmi2,
    /// FMI 3.0 (`fmi3InstantiateCoSimulation`).
    Fmi3,
}

/// The FMI 3.0 name of each FMI 2.0 call the glue names in its log lines.
const FMI3_NAMES: [(&str, &str); 11] = [
    ("fmi2Reset", "fmi3Reset"),
    ("fmi2SetDebugLogging", "fmi3SetDebugLogging"),
    ("fmi2SetupExperiment", "fmi3EnterInitializationMode"),
    ("fmi2EnterInitializationMode", "fmi3EnterInitializationMode"),
    ("fmi2ExitInitializationMode", "fmi3ExitInitializationMode"),
    ("fmi2Terminate", "fmi3Terminate"),
    ("fmi2DoStep", "fmi3DoStep"),
    ("fmi2Terminated", "terminateSimulation"),
    ("fmi2GetFMUstate", "fmi3GetFMUState"),
    ("fmi2SetFMUstate", "fmi3SetFMUState"),
    ("fmi2DeSerializeFMUstate", "fmi3DeserializeFMUState"),
];

/// Sink of log lines: (status, category, message).
pub type LogSink = Box<dyn Fn(Status, &str, &str)>;

/// An FMU instance.
pub struct Instance<M: CoSimModel> {
    /// The instance name given at instantiation.
    pub name: String,
    log: LogSink,
    logging_on: bool,
    /// Categories debug logging is on for (empty: all), from fmi2SetDebugLogging.
    categories: Vec<String>,
    state: FmiState,
    last_successful_time: f64,
    /// The last doStep was discarded for its input: the slave asks the host to terminate
    /// (fmi2GetBooleanStatus(fmi2Terminated) answers true), since a retry of the same step
    /// with the same input cannot succeed and hosts retry a discarded step for ever otherwise.
    wants_to_terminate: bool,
    /// The FMU states this instance handed out and has not freed, by address: a handle the
    /// host gives back is looked up here before it is touched.
    live_states: std::collections::BTreeSet<usize>,
    api: Api,
    model: M,
}

impl<M: CoSimModel> Instance<M> {
    /// A fresh instance.
    pub fn new(name: String, log: LogSink, logging_on: bool) -> Self {
        Self::with_model(name, log, logging_on, M::default())
    }

    /// A fresh instance of `model`.
    pub fn with_model(name: String, log: LogSink, logging_on: bool, model: M) -> Self {
        Self {
            name,
            log,
            logging_on,
            categories: Vec::new(),
            state: FmiState::Instantiated,
            last_successful_time: 0.0,
            wants_to_terminate: false,
            live_states: std::collections::BTreeSet::new(),
            api: Api::Fmi2,
            model,
        }
    }

    /// The same instance, named through `api` in its log lines.
    pub fn with_api(mut self, api: Api) -> Self {
        self.api = api;
        self
    }

    /// Record an FMU state handed to the host (its address).
    pub fn track_state(&mut self, addr: usize) {
        self.live_states.insert(addr);
    }

    /// Is `addr` an FMU state this instance handed out and has not freed?
    pub fn owns_state(&self, addr: usize) -> bool {
        self.live_states.contains(&addr)
    }

    /// Forget a freed FMU state; false if it was not one of this instance's.
    pub fn untrack_state(&mut self, addr: usize) -> bool {
        self.live_states.remove(&addr)
    }

    /// The FMU states still live (to free with the instance), forgotten here.
    pub fn take_states(&mut self) -> Vec<usize> {
        std::mem::take(&mut self.live_states).into_iter().collect()
    }

    /// The name of the FMI 2.0 call `fmi2` in this instance's API (itself for FMI 2.0).
    pub fn call(&self, fmi2: &'static str) -> &'static str {
        match self.api {
            Api::Fmi2 => fmi2,
            Api::Fmi3 => FMI3_NAMES
                .iter()
                .find(|(a, _)| *a == fmi2)
                .map_or(fmi2, |(_, b)| b),
        }
    }

    /// Current state.
    pub fn state(&self) -> FmiState {
        self.state
    }

    /// The model (for tests).
    pub fn model(&self) -> &M {
        &self.model
    }

    /// Log a line (errors, discards and fatals always; the rest only with debug logging on).
    pub fn log(&self, status: Status, msg: &str) {
        let cat = match status {
            Status::Warning => "logStatusWarning",
            Status::Discard => "logStatusDiscard",
            Status::Error => "logStatusError",
            Status::Fatal => "logStatusFatal",
            _ => "logCalls",
        };
        let enabled = self.logging_on
            && (self.categories.is_empty() || self.categories.iter().any(|c| c == cat));
        if enabled
            || matches!(
                status,
                Status::Warning | Status::Discard | Status::Error | Status::Fatal
            )
        {
            (self.log)(status, cat, msg);
        }
    }

    /// Log a call and its status under `logCalls`, when debug logging has it on.
    pub fn log_call(&self, func: &str, status: Status) {
        if self.logging_on
            && (self.categories.is_empty() || self.categories.iter().any(|c| c == "logCalls"))
        {
            (self.log)(status, "logCalls", &format!("{func} -> {status:?}"));
        }
    }

    /// An error status with its log line.
    pub fn error(&self, msg: &str) -> Status {
        self.log(Status::Error, msg);
        Status::Error
    }

    /// Check that `func` may be called now.
    pub fn check(&self, func: &str, mask: u8) -> Result<(), Status> {
        if self.state as u8 & mask != 0 {
            Ok(())
        } else {
            Err(self.error(&format!("{func}: not allowed in state {:?}", self.state)))
        }
    }

    /// After a panic inside the model: the state is unknown, only fmi2Reset (or free) helps.
    pub fn poison(&mut self, func: &str) {
        self.state = FmiState::Error;
        self.log(
            Status::Error,
            &format!(
                "{func}: internal failure (panic caught); call {}",
                self.call("fmi2Reset")
            ),
        );
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Status {
        for c in categories {
            if !crate::variables::LOG_CATEGORIES.iter().any(|(n, _)| n == c) {
                return self.error(&format!(
                    "{}: unknown log category `{c}`",
                    self.call("fmi2SetDebugLogging")
                ));
            }
        }
        self.logging_on = on;
        self.categories = categories.to_vec();
        Status::Ok
    }

    /// fmi2SetupExperiment.
    pub fn setup_experiment(
        &mut self,
        tol_defined: bool,
        tol: f64,
        start: f64,
        stop_defined: bool,
        stop: f64,
    ) -> Status {
        if let Err(s) = self.check(self.call("fmi2SetupExperiment"), allowed::SETUP) {
            return s;
        }
        if !start.is_finite()
            || (stop_defined && !(stop.is_finite() && stop >= start))
            || (tol_defined && !(tol.is_finite()))
        {
            return self.error(&format!(
                "{}: invalid start {start}, stop {stop} or tolerance {tol}",
                self.call("fmi2SetupExperiment")
            ));
        }
        self.last_successful_time = start;
        Status::Ok
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.check(self.call("fmi2EnterInitializationMode"), allowed::SETUP) {
            return s;
        }
        self.state = FmiState::InitializationMode;
        Status::Ok
    }

    /// fmi2ExitInitializationMode: parameters are validated here.
    pub fn exit_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.check(self.call("fmi2ExitInitializationMode"), allowed::EXIT_INIT) {
            return s;
        }
        match self.model.exit_initialization() {
            Ok(()) => {
                self.state = FmiState::StepComplete;
                if let Some(m) = self.model.take_warning() {
                    self.log(
                        Status::Warning,
                        &format!("{}: {m}", self.call("fmi2ExitInitializationMode")),
                    );
                }
                Status::Ok
            }
            Err(e) => self.error(&format!(
                "{}: {e}; still in initialization mode",
                self.call("fmi2ExitInitializationMode")
            )),
        }
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.check(self.call("fmi2Terminate"), allowed::STEP) {
            return s;
        }
        self.state = FmiState::Terminated;
        Status::Ok
    }

    /// fmi2Reset: back to a fresh instance (name, logger and logging flag kept).
    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.check(self.call("fmi2Reset"), allowed::ANY) {
            return s;
        }
        self.model = self.model.fresh();
        self.state = FmiState::Instantiated;
        self.last_successful_time = 0.0;
        self.wants_to_terminate = false;
        Status::Ok
    }

    fn phase(&self) -> Phase {
        if self.state == FmiState::StepComplete {
            Phase::Running
        } else {
            Phase::Configuring
        }
    }

    /// fmi2GetReal and friends: `get` fills `out[i]` for `vr[i]`; all or nothing.
    pub fn get<T: Copy>(
        &self,
        func: &str,
        vr: &[ValueRef],
        out: &mut [T],
        get: impl Fn(&M, ValueRef) -> Result<T, String>,
    ) -> Status {
        if let Err(s) = self.check(func, allowed::GET) {
            return s;
        }
        for (i, &r) in vr.iter().enumerate() {
            match get(&self.model, r) {
                Ok(v) => out[i] = v,
                Err(e) => return self.error(&format!("{func}: {e}")),
            }
        }
        Status::Ok
    }

    /// fmi2SetReal and friends: values are applied in order; the first refused one stops the call
    /// (earlier ones stay set) and is logged.
    pub fn set<T: Copy>(
        &mut self,
        func: &str,
        vr: &[ValueRef],
        vals: &[T],
        set: impl Fn(&mut M, ValueRef, T, Phase) -> Result<(), String>,
    ) -> Status {
        if let Err(s) = self.check(func, allowed::SET) {
            return s;
        }
        let phase = self.phase();
        for (&r, &v) in vr.iter().zip(vals) {
            if let Err(e) = set(&mut self.model, r, v, phase) {
                return self.error(&format!("{func}: {e}"));
            }
        }
        Status::Ok
    }

    /// fmi2DoStep.
    pub fn do_step(&mut self, t: f64, h: f64) -> Status {
        if let Err(s) = self.check(self.call("fmi2DoStep"), allowed::STEP) {
            return s;
        }
        match self.model.do_step(t, h) {
            Ok(()) => {
                self.last_successful_time = t + h;
                self.wants_to_terminate = false;
                if let Some(m) = self.model.take_warning() {
                    self.log(
                        Status::Warning,
                        &format!("{}(t = {t}): {m}", self.call("fmi2DoStep")),
                    );
                }
                Status::Ok
            }
            Err(StepError::Discard(m)) => {
                self.wants_to_terminate = true;
                self.log(
                    Status::Discard,
                    &format!(
                        "{}: {m}; {} is now true",
                        self.call("fmi2DoStep"),
                        self.call("fmi2Terminated")
                    ),
                );
                Status::Discard
            }
            Err(StepError::Error(m)) => self.error(&format!("{}: {m}", self.call("fmi2DoStep"))),
        }
    }

    /// fmi2Terminated of fmi2GetBooleanStatus: terminated, or the last step was discarded.
    pub fn terminated_status(&self) -> bool {
        self.state == FmiState::Terminated || self.wants_to_terminate
    }

    /// Time of the last completed step's end (for fmi2GetRealStatus(fmi2LastSuccessfulTime)).
    pub fn last_successful_time(&self) -> f64 {
        self.last_successful_time
    }

    /// fmi2GetFMUstate.
    pub fn snapshot(&self) -> Result<Snapshot<M>, Status> {
        self.check(self.call("fmi2GetFMUstate"), allowed::ANY)?;
        Ok(Snapshot {
            state: self.state,
            last_successful_time: self.last_successful_time,
            model: self.model.clone(),
        })
    }

    /// fmi2SetFMUstate.
    pub fn restore(&mut self, s: &Snapshot<M>) -> Status {
        if let Err(st) = self.check(self.call("fmi2SetFMUstate"), allowed::ANY) {
            return st;
        }
        self.state = s.state;
        self.last_successful_time = s.last_successful_time;
        self.wants_to_terminate = false;
        self.model = s.model.clone();
        Status::Ok
    }

    /// Serialise a snapshot, framed as [`crate::STATE_VERSION`] says.
    pub fn serialize(s: &Snapshot<M>) -> Vec<u8> {
        let model = s.model.to_bytes();
        let mut b = crate::STATE_MAGIC.to_vec();
        b.extend_from_slice(&crate::STATE_VERSION.to_le_bytes());
        b.extend_from_slice(&((1 + 8 + model.len()) as u64).to_le_bytes());
        b.push(s.state as u8);
        b.extend_from_slice(&s.last_successful_time.to_le_bytes());
        b.extend(model);
        let crc = crc32fast::hash(&b);
        b.extend_from_slice(&crc.to_le_bytes());
        b
    }

    /// Deserialise a snapshot: magic, version, length and checksum first, so that a truncated,
    /// foreign or corrupted buffer (a flipped bit) is refused before anything is decoded.
    pub fn deserialize(&self, b: &[u8]) -> Result<Snapshot<M>, Status> {
        self.check(self.call("fmi2DeSerializeFMUstate"), allowed::ANY)?;
        let bad = |m: &str| self.error(&format!("{}: {m}", self.call("fmi2DeSerializeFMUstate")));
        const HEAD: usize = 8 + 4 + 8;
        if b.len() < HEAD + 1 + 8 + 4 {
            return Err(bad(&format!("{} bytes are too few for a state", b.len())));
        }
        if &b[..8] != crate::STATE_MAGIC {
            return Err(bad("not a ZuptEstimator FMU state"));
        }
        let version = u32::from_le_bytes(b[8..12].try_into().expect("4 bytes"));
        if version != crate::STATE_VERSION {
            return Err(bad(&format!(
                "state layout version {version}, this FMU reads {}",
                crate::STATE_VERSION
            )));
        }
        let len = u64::from_le_bytes(b[12..20].try_into().expect("8 bytes"));
        if len != (b.len() - HEAD - 4) as u64 {
            return Err(bad(&format!(
                "length field {len} does not match the {} bytes given",
                b.len()
            )));
        }
        let (body, crc) = b.split_at(b.len() - 4);
        if crc32fast::hash(body) != u32::from_le_bytes(crc.try_into().expect("4 bytes")) {
            return Err(bad("checksum mismatch: the state is corrupted"));
        }
        let state = FmiState::from_u8(b[HEAD]).ok_or_else(|| bad("bad state byte"))?;
        let t = f64::from_le_bytes(b[HEAD + 1..HEAD + 9].try_into().expect("8 bytes"));
        let model = M::from_bytes(&body[HEAD + 9..]).map_err(|e| bad(&e))?;
        Ok(Snapshot {
            state,
            last_successful_time: t,
            model,
        })
    }
}
