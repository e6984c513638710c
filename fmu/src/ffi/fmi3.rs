//! FMI 3.0 co-simulation entry points, over the same [`crate::instance::Instance`] as FMI 2.0.
//!
//! The variables are the FMI 2.0 table's, typed as FMI 3.0 types them: Real as Float64,
//! Integer as Int32, the detector enumeration as Int64 (FMI 3.0 reads and writes enumerations
//! as Int64), Boolean as Boolean; plus the independent variable `time`
//! ([`crate::variables::TIME_VR`]). Each typed call refuses a variable of another type. Event
//! mode, clocks, Model Exchange and Scheduled Execution are not provided: their functions are
//! exported so that every symbol resolves, and each returns fmi3Error with a log line.

use std::ffi::{c_char, c_int, c_void, CString};
use std::panic::catch_unwind;

use super::{c_str, slice, slice_mut, with_instance, Inst};
use crate::any::AnyModel;
use crate::instance::{Api, CoSimModel, Status};
use crate::variables::{ValueRef, VarType, TIME_VR};

type fmi3Instance = *mut c_void;
type fmi3FMUState = *mut c_void;
type fmi3Status = c_int;
/// C `bool`, taken as a byte: any non-zero value a host passes is true (reading an arbitrary
/// byte as a Rust `bool` would be undefined).
type fmi3Boolean = u8;
type fmi3ValueReference = u32;
type LogMessage = unsafe extern "C" fn(*mut c_void, fmi3Status, *const c_char, *const c_char);

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// The log sink of an instance: the host's callback, or nothing.
fn sink(log: Option<LogMessage>, env: *mut c_void) -> crate::instance::LogSink {
    let env_addr = env as usize;
    Box::new(move |status, category, msg| {
        if let Some(log) = log {
            let cat = CString::new(category).unwrap_or_default();
            let m = CString::new(msg.replace('\0', " ")).unwrap_or_default();
            // SAFETY: the host's callback has the fmi3LogMessageCallback signature and takes
            // NUL-terminated strings that live for the call.
            unsafe {
                log(
                    env_addr as *mut c_void,
                    status as c_int,
                    cat.as_ptr(),
                    m.as_ptr(),
                )
            };
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: *const c_char,
    instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: fmi3Boolean,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    _early_return_allowed: fmi3Boolean,
    _required_intermediate_variables: *const fmi3ValueReference,
    _n_required_intermediate_variables: usize,
    instance_environment: *mut c_void,
    log_message: Option<LogMessage>,
    _intermediate_update: *const c_void,
) -> fmi3Instance {
    let r = catch_unwind(|| {
        let name = c_str(instance_name).unwrap_or_else(|| "instance".to_string());
        let log = sink(log_message, instance_environment);
        let token = c_str(instantiation_token);
        let model = token.as_deref().and_then(AnyModel::for_guid);
        let known = model.is_some();
        let inst = Inst::with_model(name, log, logging_on != 0, model.unwrap_or_default())
            .with_api(Api::Fmi3);
        if !known {
            inst.log(
                Status::Error,
                &format!(
                    "fmi3InstantiateCoSimulation: instantiation token {token:?} matches neither ZuptEstimator {} nor GaitSim {}",
                    crate::GUID,
                    crate::gaitsim::GUID
                ),
            );
            return std::ptr::null_mut();
        }
        if event_mode_used != 0 {
            inst.log(
                Status::Error,
                "fmi3InstantiateCoSimulation: event mode is not provided (hasEventMode = false); instantiate with eventModeUsed = false",
            );
            return std::ptr::null_mut();
        }
        Box::into_raw(Box::new(inst)) as fmi3Instance
    });
    r.unwrap_or(std::ptr::null_mut())
}

/// Instantiation of an interface this FMU does not provide: a log line and NULL.
fn refuse_instantiation(func: &str, log: Option<LogMessage>, env: *mut c_void) -> fmi3Instance {
    let _ = catch_unwind(|| {
        sink(log, env)(
            Status::Error,
            "logStatusError",
            &format!("{func}: this FMU provides Co-Simulation only"),
        )
    });
    std::ptr::null_mut()
}

#[no_mangle]
pub extern "C" fn fmi3InstantiateModelExchange(
    _instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: fmi3Boolean,
    _logging_on: fmi3Boolean,
    instance_environment: *mut c_void,
    log_message: Option<LogMessage>,
) -> fmi3Instance {
    refuse_instantiation(
        "fmi3InstantiateModelExchange",
        log_message,
        instance_environment,
    )
}

#[no_mangle]
pub extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: *const c_char,
    _instantiation_token: *const c_char,
    _resource_path: *const c_char,
    _visible: fmi3Boolean,
    _logging_on: fmi3Boolean,
    instance_environment: *mut c_void,
    log_message: Option<LogMessage>,
    _clock_update: *const c_void,
    _lock_preemption: *const c_void,
    _unlock_preemption: *const c_void,
) -> fmi3Instance {
    refuse_instantiation(
        "fmi3InstantiateScheduledExecution",
        log_message,
        instance_environment,
    )
}

#[no_mangle]
pub extern "C" fn fmi3FreeInstance(c: fmi3Instance) {
    if c.is_null() {
        return;
    }
    super::free_instance(c);
}

#[no_mangle]
pub extern "C" fn fmi3SetDebugLogging(
    c: fmi3Instance,
    on: fmi3Boolean,
    n: usize,
    cats: *const *const c_char,
) -> fmi3Status {
    with_instance(c, "fmi3SetDebugLogging", |i| {
        let Some(cs) = slice(cats, n) else {
            return i.error("fmi3SetDebugLogging: NULL categories");
        };
        let mut names = Vec::new();
        for &p in cs {
            match c_str(p) {
                Some(s) => names.push(s),
                None => return i.error("fmi3SetDebugLogging: NULL or invalid category"),
            }
        }
        i.set_debug_logging(on != 0, &names)
    })
}

#[no_mangle]
pub extern "C" fn fmi3EnterInitializationMode(
    c: fmi3Instance,
    tol_defined: fmi3Boolean,
    tol: f64,
    start: f64,
    stop_defined: fmi3Boolean,
    stop: f64,
) -> fmi3Status {
    with_instance(c, "fmi3EnterInitializationMode", |i| {
        match i.setup_experiment(tol_defined != 0, tol, start, stop_defined != 0, stop) {
            Status::Ok => i.enter_initialization_mode(),
            s => s,
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi3ExitInitializationMode(c: fmi3Instance) -> fmi3Status {
    with_instance(c, "fmi3ExitInitializationMode", |i| {
        i.exit_initialization_mode()
    })
}

#[no_mangle]
pub extern "C" fn fmi3Terminate(c: fmi3Instance) -> fmi3Status {
    with_instance(c, "fmi3Terminate", |i| i.terminate())
}

#[no_mangle]
pub extern "C" fn fmi3Reset(c: fmi3Instance) -> fmi3Status {
    with_instance(c, "fmi3Reset", |i| i.reset())
}

/// Refuse `r` unless it is a variable of the type `want` (`time` counts as Float64
/// when `time_ok`), with a message naming what it is.
fn typed(
    m: &AnyModel,
    r: ValueRef,
    want: VarType,
    time_ok: bool,
    fmi_type: &str,
) -> Result<(), String> {
    match m.var_type(r) {
        Some(t) if t == want => Ok(()),
        None if time_ok && r == TIME_VR => Ok(()),
        Some(t) => Err(format!(
            "value reference {r} is {} variable, not {fmi_type}",
            fmi3_type_name(t)
        )),
        None if r == TIME_VR => Err(format!(
            "value reference {r} is the independent variable time (a Float64)"
        )),
        None => Err(format!("unknown value reference {r}")),
    }
}

/// The FMI 3.0 type of a table type, with its article.
fn fmi3_type_name(t: VarType) -> &'static str {
    match t {
        VarType::Real => "a Float64",
        VarType::Integer => "an Int32",
        VarType::Boolean => "a Boolean",
        VarType::Enumeration => "an Enumeration (Int64)",
    }
}

/// The common checks of a typed get or set: arrays non-NULL, one value per reference (all
/// variables are scalars).
fn arrays_ok(i: &Inst, func: &str, null: bool, nvr: usize, nv: usize) -> Result<(), Status> {
    if null {
        return Err(i.error(&format!("{func}: NULL array")));
    }
    if nv != nvr {
        return Err(i.error(&format!(
            "{func}: {nv} values for {nvr} value references (every variable is a scalar)"
        )));
    }
    Ok(())
}

/// A typed getter: `$want` is the table type it serves, `$get` the model's getter, `$conv`
/// turns the value into the C type.
macro_rules! getter {
    ($fname:ident, $t:ty, $want:expr, $fmi_type:literal, $time_ok:expr, $get:expr) => {
        #[no_mangle]
        pub extern "C" fn $fname(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            value: *mut $t,
            nv: usize,
        ) -> fmi3Status {
            with_instance(c, stringify!($fname), |i| {
                let (vrs, out) = (slice(vr, nvr), slice_mut(value, nv));
                if let Err(s) = arrays_ok(
                    i,
                    stringify!($fname),
                    vrs.is_none() || out.is_none(),
                    nvr,
                    nv,
                ) {
                    return s;
                }
                let (Some(vrs), Some(out)) = (vrs, out) else {
                    return Status::Error;
                };
                let t = i.last_successful_time();
                i.get(stringify!($fname), vrs, out, |m, r| {
                    typed(m, r, $want, $time_ok, $fmi_type)?;
                    if $time_ok && r == TIME_VR {
                        // time is the only Float64 outside the table
                        return Ok(t as $t);
                    }
                    $get(m, r)
                })
            })
        }
    };
}

getter!(
    fmi3GetFloat64,
    f64,
    VarType::Real,
    "a Float64",
    true,
    |m: &AnyModel, r| m.get_real(r)
);
getter!(
    fmi3GetInt32,
    i32,
    VarType::Integer,
    "an Int32",
    false,
    |m: &AnyModel, r| m.get_integer(r)
);
getter!(
    fmi3GetInt64,
    i64,
    VarType::Enumeration,
    "an Int64 (Enumeration)",
    false,
    |m: &AnyModel, r| m.get_integer(r).map(i64::from)
);
getter!(
    fmi3GetBoolean,
    fmi3Boolean,
    VarType::Boolean,
    "a Boolean",
    false,
    |m: &AnyModel, r| m.get_boolean(r).map(u8::from)
);

/// A typed setter: `$set` applies the C value through the model's setter.
macro_rules! setter {
    ($fname:ident, $t:ty, $want:expr, $fmi_type:literal, $set:expr) => {
        #[no_mangle]
        pub extern "C" fn $fname(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            value: *const $t,
            nv: usize,
        ) -> fmi3Status {
            with_instance(c, stringify!($fname), |i| {
                let (vrs, vals) = (slice(vr, nvr), slice(value, nv));
                if let Err(s) = arrays_ok(
                    i,
                    stringify!($fname),
                    vrs.is_none() || vals.is_none(),
                    nvr,
                    nv,
                ) {
                    return s;
                }
                let (Some(vrs), Some(vals)) = (vrs, vals) else {
                    return Status::Error;
                };
                i.set(stringify!($fname), vrs, vals, |m, r, v, ph| {
                    if r == TIME_VR && m.var_type(r).is_none() {
                        return Err(
                            "time is the independent variable: the host sets it through fmi3DoStep"
                                .into(),
                        );
                    }
                    typed(m, r, $want, false, $fmi_type)?;
                    $set(m, r, v, ph)
                })
            })
        }
    };
}

setter!(
    fmi3SetFloat64,
    f64,
    VarType::Real,
    "a Float64",
    |m: &mut AnyModel, r, v, ph| m.set_real(r, v, ph)
);
setter!(
    fmi3SetInt32,
    i32,
    VarType::Integer,
    "an Int32",
    |m: &mut AnyModel, r, v, ph| m.set_integer(r, v, ph)
);
setter!(
    fmi3SetInt64,
    i64,
    VarType::Enumeration,
    "an Int64 (Enumeration)",
    |m: &mut AnyModel, r, v: i64, ph| {
        let v =
            i32::try_from(v).map_err(|_| format!("value {v} is not an item of the enumeration"))?;
        m.set_integer(r, v, ph)
    }
);
setter!(
    fmi3SetBoolean,
    fmi3Boolean,
    VarType::Boolean,
    "a Boolean",
    |m: &mut AnyModel, r, v: u8, ph| m.set_boolean(r, v != 0, ph)
);

/// A get or set of a type the FMU has no variable of: an empty call succeeds (in an allowed
/// state), any value reference is refused.
fn no_variables(
    c: fmi3Instance,
    func: &str,
    mask: u8,
    vr: *const fmi3ValueReference,
    nvr: usize,
) -> fmi3Status {
    with_instance(c, func, |i| {
        if let Err(s) = i.check(func, mask) {
            return s;
        }
        match slice(vr, nvr) {
            Some([]) => Status::Ok,
            Some(v) => i.error(&format!(
                "{func}: the FMU has no variable of this type (vr {})",
                v[0]
            )),
            None => i.error(&format!("{func}: NULL array")),
        }
    })
}

macro_rules! no_variables {
    ($($fname:ident, $mask:ident, $($arg:ident : $t:ty),*;)*) => {$(
        #[no_mangle]
        pub extern "C" fn $fname(
            c: fmi3Instance,
            vr: *const fmi3ValueReference,
            nvr: usize,
            $($arg: $t),*
        ) -> fmi3Status {
            $(let _ = $arg;)*
            no_variables(c, stringify!($fname), crate::instance::allowed::$mask, vr, nvr)
        }
    )*};
}

no_variables! {
    fmi3GetFloat32, GET, v: *mut f32, n: usize;
    fmi3GetInt8, GET, v: *mut i8, n: usize;
    fmi3GetUInt8, GET, v: *mut u8, n: usize;
    fmi3GetInt16, GET, v: *mut i16, n: usize;
    fmi3GetUInt16, GET, v: *mut u16, n: usize;
    fmi3GetUInt32, GET, v: *mut u32, n: usize;
    fmi3GetUInt64, GET, v: *mut u64, n: usize;
    fmi3GetString, GET, v: *mut *const c_char, n: usize;
    fmi3GetBinary, GET, sizes: *mut usize, v: *mut *const u8, n: usize;
    fmi3SetFloat32, SET, v: *const f32, n: usize;
    fmi3SetInt8, SET, v: *const i8, n: usize;
    fmi3SetUInt8, SET, v: *const u8, n: usize;
    fmi3SetInt16, SET, v: *const i16, n: usize;
    fmi3SetUInt16, SET, v: *const u16, n: usize;
    fmi3SetUInt32, SET, v: *const u32, n: usize;
    fmi3SetUInt64, SET, v: *const u64, n: usize;
    fmi3SetString, SET, v: *const *const c_char, n: usize;
    fmi3SetBinary, SET, sizes: *const usize, v: *const *const u8, n: usize;
}

#[no_mangle]
pub extern "C" fn fmi3DoStep(
    c: fmi3Instance,
    t: f64,
    h: f64,
    _no_set_prior: fmi3Boolean,
    event_handling_needed: *mut fmi3Boolean,
    terminate_simulation: *mut fmi3Boolean,
    early_return: *mut fmi3Boolean,
    last_successful_time: *mut f64,
) -> fmi3Status {
    with_instance(c, "fmi3DoStep", |i| {
        let (Some(ev), Some(term), Some(early), Some(last)) = (
            slice_mut(event_handling_needed, 1),
            slice_mut(terminate_simulation, 1),
            slice_mut(early_return, 1),
            slice_mut(last_successful_time, 1),
        ) else {
            return i.error("fmi3DoStep: NULL output argument");
        };
        let s = i.do_step(t, h);
        ev[0] = 0;
        early[0] = 0;
        // A discarded step asks the host to stop: the same input cannot succeed on a retry.
        term[0] = u8::from(s == Status::Discard && i.terminated_status());
        last[0] = i.last_successful_time();
        s
    })
}

#[no_mangle]
pub extern "C" fn fmi3GetFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    with_instance(c, "fmi3GetFMUState", |i| {
        super::state::get(i, "fmi3GetFMUState", state)
    })
}

#[no_mangle]
pub extern "C" fn fmi3SetFMUState(c: fmi3Instance, state: fmi3FMUState) -> fmi3Status {
    with_instance(c, "fmi3SetFMUState", |i| {
        super::state::set(i, "fmi3SetFMUState", state)
    })
}

#[no_mangle]
pub extern "C" fn fmi3FreeFMUState(c: fmi3Instance, state: *mut fmi3FMUState) -> fmi3Status {
    with_instance(c, "fmi3FreeFMUState", |i| {
        super::state::free(i, "fmi3FreeFMUState", state)
    })
}

#[no_mangle]
pub extern "C" fn fmi3SerializedFMUStateSize(
    c: fmi3Instance,
    state: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    with_instance(c, "fmi3SerializedFMUStateSize", |i| {
        super::state::size(i, "fmi3SerializedFMUStateSize", state, size)
    })
}

#[no_mangle]
pub extern "C" fn fmi3SerializeFMUState(
    c: fmi3Instance,
    state: fmi3FMUState,
    bytes: *mut u8,
    size: usize,
) -> fmi3Status {
    with_instance(c, "fmi3SerializeFMUState", |i| {
        super::state::serialize(i, "fmi3SerializeFMUState", state, bytes, size)
    })
}

#[no_mangle]
pub extern "C" fn fmi3DeserializeFMUState(
    c: fmi3Instance,
    bytes: *const u8,
    size: usize,
    state: *mut fmi3FMUState,
) -> fmi3Status {
    with_instance(c, "fmi3DeserializeFMUState", |i| {
        super::state::deserialize(i, "fmi3DeserializeFMUState", bytes, size, state)
    })
}

/// Functions of capabilities the model description declares absent: exported so that every
/// fmi3 symbol resolves; each returns fmi3Error with a log line naming why.
macro_rules! not_provided {
    ($($fname:ident ( $($arg:ident : $t:ty),* ) $why:literal;)*) => {$(
        #[no_mangle]
        pub extern "C" fn $fname(c: fmi3Instance $(, $arg: $t)*) -> fmi3Status {
            $(let _ = $arg;)*
            with_instance(c, stringify!($fname), |i| i.error(concat!(stringify!($fname), ": ", $why)))
        }
    )*};
}

not_provided! {
    fmi3EnterEventMode() "event mode is not provided (hasEventMode = false)";
    fmi3EnterStepMode() "event mode is not provided (hasEventMode = false): the instance is in step mode after fmi3ExitInitializationMode";
    fmi3EnterConfigurationMode() "the FMU has no structural parameters";
    fmi3ExitConfigurationMode() "the FMU has no structural parameters";
    fmi3EvaluateDiscreteStates() "event mode is not provided (hasEventMode = false)";
    fmi3UpdateDiscreteStates(a: *mut fmi3Boolean, b: *mut fmi3Boolean, d: *mut fmi3Boolean, e: *mut fmi3Boolean, f: *mut fmi3Boolean, g: *mut f64) "event mode is not provided (hasEventMode = false)";
    fmi3GetClock(vr: *const fmi3ValueReference, n: usize, v: *mut fmi3Boolean) "the FMU has no clocks";
    fmi3SetClock(vr: *const fmi3ValueReference, n: usize, v: *const fmi3Boolean) "the FMU has no clocks";
    fmi3GetIntervalDecimal(vr: *const fmi3ValueReference, n: usize, v: *mut f64, q: *mut c_int) "the FMU has no clocks";
    fmi3GetIntervalFraction(vr: *const fmi3ValueReference, n: usize, v: *mut u64, r: *mut u64, q: *mut c_int) "the FMU has no clocks";
    fmi3GetShiftDecimal(vr: *const fmi3ValueReference, n: usize, v: *mut f64) "the FMU has no clocks";
    fmi3GetShiftFraction(vr: *const fmi3ValueReference, n: usize, v: *mut u64, r: *mut u64) "the FMU has no clocks";
    fmi3SetIntervalDecimal(vr: *const fmi3ValueReference, n: usize, v: *const f64) "the FMU has no clocks";
    fmi3SetIntervalFraction(vr: *const fmi3ValueReference, n: usize, v: *const u64, r: *const u64) "the FMU has no clocks";
    fmi3SetShiftDecimal(vr: *const fmi3ValueReference, n: usize, v: *const f64) "the FMU has no clocks";
    fmi3SetShiftFraction(vr: *const fmi3ValueReference, n: usize, v: *const u64, r: *const u64) "the FMU has no clocks";
    fmi3ActivateModelPartition(vr: fmi3ValueReference, t: f64) "Scheduled Execution is not provided";
    fmi3GetNumberOfVariableDependencies(vr: fmi3ValueReference, n: *mut usize) "per-element dependencies are not provided (providesPerElementDependencies = false)";
    fmi3GetVariableDependencies(vr: fmi3ValueReference, a: *mut usize, b: *mut fmi3ValueReference, d: *mut usize, e: *mut c_int, n: usize) "per-element dependencies are not provided (providesPerElementDependencies = false)";
    fmi3GetDirectionalDerivative(u: *const fmi3ValueReference, nu: usize, k: *const fmi3ValueReference, nk: usize, s: *const f64, ns: usize, o: *mut f64, no: usize) "not provided (providesDirectionalDerivatives = false)";
    fmi3GetAdjointDerivative(u: *const fmi3ValueReference, nu: usize, k: *const fmi3ValueReference, nk: usize, s: *const f64, ns: usize, o: *mut f64, no: usize) "not provided (providesAdjointDerivatives = false)";
    fmi3GetOutputDerivatives(vr: *const fmi3ValueReference, n: usize, o: *const i32, v: *mut f64, nv: usize) "not provided (maxOutputDerivativeOrder = 0)";
    fmi3EnterContinuousTimeMode() "Model Exchange is not provided";
    fmi3CompletedIntegratorStep(a: fmi3Boolean, b: *mut fmi3Boolean, d: *mut fmi3Boolean) "Model Exchange is not provided";
    fmi3SetTime(t: f64) "Model Exchange is not provided";
    fmi3SetContinuousStates(x: *const f64, n: usize) "Model Exchange is not provided";
    fmi3GetContinuousStateDerivatives(x: *mut f64, n: usize) "Model Exchange is not provided";
    fmi3GetEventIndicators(x: *mut f64, n: usize) "Model Exchange is not provided";
    fmi3GetContinuousStates(x: *mut f64, n: usize) "Model Exchange is not provided";
    fmi3GetNominalsOfContinuousStates(x: *mut f64, n: usize) "Model Exchange is not provided";
    fmi3GetNumberOfEventIndicators(n: *mut usize) "Model Exchange is not provided";
    fmi3GetNumberOfContinuousStates(n: *mut usize) "Model Exchange is not provided";
}
