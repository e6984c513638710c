//! FMI 2.0 co-simulation entry points.

use std::ffi::{c_char, c_int, c_uint, c_void, CString};
use std::panic::catch_unwind;

use super::{c_str, slice, slice_mut, with_instance, Inst};
use crate::any::AnyModel;
use crate::instance::Status;

type fmi2Component = *mut c_void;
type fmi2FMUstate = *mut c_void;
type fmi2Status = c_int;
type fmi2Boolean = c_int;
type fmi2ValueReference = c_uint;

type Logger =
    unsafe extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char, ...);

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    logger: Option<Logger>,
    allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    component_environment: *mut c_void,
}

const OK: fmi2Status = Status::Ok as fmi2Status;

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    _resource_location: *const c_char,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let r = catch_unwind(|| {
        let name = c_str(instance_name).unwrap_or_else(|| "ZuptEstimator".to_string());
        // SAFETY: a non-null callbacks pointer points at an fmi2CallbackFunctions the host keeps
        // alive for the instance's lifetime (standard); we copy the two fields we use.
        let (logger, env) = if functions.is_null() {
            (None, std::ptr::null_mut())
        } else {
            unsafe { ((*functions).logger, (*functions).component_environment) }
        };
        let env_addr = env as usize;
        let cname = CString::new(name.replace('\0', " ")).unwrap_or_default();
        let sink: crate::instance::LogSink = Box::new(move |status, category, msg| {
            if let Some(log) = logger {
                let cat = CString::new(category).unwrap_or_default();
                let m = CString::new(msg.replace('\0', " ")).unwrap_or_default();
                // SAFETY: the host's logger has the fmi2CallbackLogger signature; the message is
                // passed as an argument to "%s", so no format specifiers of ours are interpreted.
                unsafe {
                    log(
                        env_addr as *mut c_void,
                        cname.as_ptr(),
                        status as c_int,
                        cat.as_ptr(),
                        c"%s".as_ptr(),
                        m.as_ptr(),
                    )
                };
            }
        });
        let model = c_str(guid).as_deref().and_then(AnyModel::for_guid);
        let known = model.is_some();
        let inst = Inst::with_model(name, sink, logging_on != 0, model.unwrap_or_default());
        if fmu_type != 1 {
            inst.log(
                Status::Error,
                "fmi2Instantiate: only fmi2CoSimulation is supported",
            );
            return std::ptr::null_mut();
        }
        if !known {
            inst.log(
                Status::Error,
                &format!(
                    "fmi2Instantiate: GUID {:?} matches neither ZuptEstimator {} nor GaitSim {}",
                    c_str(guid),
                    crate::GUID,
                    crate::gaitsim::GUID
                ),
            );
            return std::ptr::null_mut();
        }
        Box::into_raw(Box::new(inst)) as fmi2Component
    });
    r.unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    if c.is_null() {
        return;
    }
    super::free_instance(c);
}

#[no_mangle]
pub extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    on: fmi2Boolean,
    n: usize,
    cats: *const *const c_char,
) -> fmi2Status {
    with_instance(c, "fmi2SetDebugLogging", |i| {
        let Some(cs) = slice(cats, n) else {
            return i.error("fmi2SetDebugLogging: NULL categories");
        };
        let mut names = Vec::new();
        for &p in cs {
            match c_str(p) {
                Some(s) => names.push(s),
                None => return i.error("fmi2SetDebugLogging: NULL or invalid category"),
            }
        }
        i.set_debug_logging(on != 0, &names)
    })
}

#[no_mangle]
pub extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    tol_defined: fmi2Boolean,
    tol: f64,
    start: f64,
    stop_defined: fmi2Boolean,
    stop: f64,
) -> fmi2Status {
    with_instance(c, "fmi2SetupExperiment", |i| {
        i.setup_experiment(tol_defined != 0, tol, start, stop_defined != 0, stop)
    })
}

#[no_mangle]
pub extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2EnterInitializationMode", |i| {
        i.enter_initialization_mode()
    })
}

#[no_mangle]
pub extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2ExitInitializationMode", |i| {
        i.exit_initialization_mode()
    })
}

#[no_mangle]
pub extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2Terminate", |i| i.terminate())
}

#[no_mangle]
pub extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2Reset", |i| i.reset())
}

macro_rules! getter {
    ($fname:ident, $t:ty, $conv:expr, $get:ident) => {
        #[no_mangle]
        pub extern "C" fn $fname(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            n: usize,
            value: *mut $t,
        ) -> fmi2Status {
            with_instance(c, stringify!($fname), |i| {
                let (Some(vr), Some(out)) = (slice(vr, n), slice_mut(value, n)) else {
                    return i.error(concat!(stringify!($fname), ": NULL array"));
                };
                i.get(stringify!($fname), vr, out, |m, r| {
                    crate::instance::CoSimModel::$get(m, r).map($conv)
                })
            })
        }
    };
}
getter!(fmi2GetReal, f64, |v| v, get_real);
getter!(fmi2GetInteger, c_int, |v| v, get_integer);
getter!(
    fmi2GetBoolean,
    fmi2Boolean,
    |v: bool| v as fmi2Boolean,
    get_boolean
);

macro_rules! setter {
    ($fname:ident, $t:ty, $conv:expr, $set:ident) => {
        #[no_mangle]
        pub extern "C" fn $fname(
            c: fmi2Component,
            vr: *const fmi2ValueReference,
            n: usize,
            value: *const $t,
        ) -> fmi2Status {
            with_instance(c, stringify!($fname), |i| {
                let (Some(vr), Some(vals)) = (slice(vr, n), slice(value, n)) else {
                    return i.error(concat!(stringify!($fname), ": NULL array"));
                };
                i.set(stringify!($fname), vr, vals, |m, r, v, ph| {
                    crate::instance::CoSimModel::$set(m, r, $conv(v), ph)
                })
            })
        }
    };
}
setter!(fmi2SetReal, f64, |v| v, set_real);
setter!(fmi2SetInteger, c_int, |v| v, set_integer);
setter!(
    fmi2SetBoolean,
    fmi2Boolean,
    |v: fmi2Boolean| v != 0,
    set_boolean
);

#[no_mangle]
pub extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _value: *mut *const c_char,
) -> fmi2Status {
    with_instance(c, "fmi2GetString", |i| {
        if let Err(s) = i.check("fmi2GetString", crate::instance::allowed::GET) {
            return s;
        }
        match slice(vr, n) {
            Some([]) => Status::Ok,
            Some(v) => i.error(&format!(
                "fmi2GetString: the FMU has no String variables (vr {})",
                v[0]
            )),
            None => i.error("fmi2GetString: NULL array"),
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    n: usize,
    _value: *const *const c_char,
) -> fmi2Status {
    with_instance(c, "fmi2SetString", |i| {
        if let Err(s) = i.check("fmi2SetString", crate::instance::allowed::SET) {
            return s;
        }
        match slice(vr, n) {
            Some([]) => Status::Ok,
            Some(v) => i.error(&format!(
                "fmi2SetString: the FMU has no String variables (vr {})",
                v[0]
            )),
            None => i.error("fmi2SetString: NULL array"),
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    with_instance(c, "fmi2GetFMUstate", |i| {
        super::state::get(i, "fmi2GetFMUstate", state)
    })
}

#[no_mangle]
pub extern "C" fn fmi2SetFMUstate(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    with_instance(c, "fmi2SetFMUstate", |i| {
        super::state::set(i, "fmi2SetFMUstate", state)
    })
}

#[no_mangle]
pub extern "C" fn fmi2FreeFMUstate(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    with_instance(c, "fmi2FreeFMUstate", |i| {
        super::state::free(i, "fmi2FreeFMUstate", state)
    })
}

#[no_mangle]
pub extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    state: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    with_instance(c, "fmi2SerializedFMUstateSize", |i| {
        super::state::size(i, "fmi2SerializedFMUstateSize", state, size)
    })
}

#[no_mangle]
pub extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    state: fmi2FMUstate,
    bytes: *mut c_char,
    size: usize,
) -> fmi2Status {
    with_instance(c, "fmi2SerializeFMUstate", |i| {
        super::state::serialize(i, "fmi2SerializeFMUstate", state, bytes as *mut u8, size)
    })
}

#[no_mangle]
pub extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    bytes: *const c_char,
    size: usize,
    state: *mut fmi2FMUstate,
) -> fmi2Status {
    with_instance(c, "fmi2DeSerializeFMUstate", |i| {
        super::state::deserialize(
            i,
            "fmi2DeSerializeFMUstate",
            bytes as *const u8,
            size,
            state,
        )
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    _u: *const fmi2ValueReference,
    _nu: usize,
    _z: *const fmi2ValueReference,
    _nz: usize,
    _dv: *const f64,
    _dz: *mut f64,
) -> fmi2Status {
    with_instance(c, "fmi2GetDirectionalDerivative", |i| {
        i.error(
            "fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative = false)",
        )
    })
}

#[no_mangle]
pub extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const c_int,
    _v: *const f64,
) -> fmi2Status {
    with_instance(c, "fmi2SetRealInputDerivatives", |i| {
        i.error("fmi2SetRealInputDerivatives: not provided (canInterpolateInputs = false)")
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _n: usize,
    _order: *const c_int,
    _v: *mut f64,
) -> fmi2Status {
    with_instance(c, "fmi2GetRealOutputDerivatives", |i| {
        i.error("fmi2GetRealOutputDerivatives: not provided (maxOutputDerivativeOrder = 0)")
    })
}

#[no_mangle]
pub extern "C" fn fmi2DoStep(
    c: fmi2Component,
    t: f64,
    h: f64,
    _no_set_prior: fmi2Boolean,
) -> fmi2Status {
    with_instance(c, "fmi2DoStep", |i| i.do_step(t, h))
}

#[no_mangle]
pub extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    with_instance(c, "fmi2CancelStep", |i| {
        i.error("fmi2CancelStep: steps are synchronous (canRunAsynchronuously = false); nothing to cancel")
    })
}

/// fmi2StatusKind: 0 DoStepStatus, 1 PendingStatus, 2 LastSuccessfulTime, 3 Terminated.
fn status_query(
    c: fmi2Component,
    func: &str,
    kind: c_int,
    f: impl FnOnce(&Inst, c_int) -> Result<(), String>,
) -> fmi2Status {
    with_instance(c, func, |i| {
        if let Err(s) = i.check(func, crate::instance::allowed::STATUS) {
            return s;
        }
        match f(i, kind) {
            Ok(()) => Status::Ok,
            Err(e) => i.error(&format!("{func}: {e}")),
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    kind: c_int,
    value: *mut fmi2Status,
) -> fmi2Status {
    status_query(c, "fmi2GetStatus", kind, |_, k| {
        let out = slice_mut(value, 1).ok_or("NULL value")?;
        if k == 0 {
            out[0] = OK; // steps are synchronous: the last one has finished
            Ok(())
        } else {
            Err(format!("status kind {k} not available as fmi2Status"))
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetRealStatus(c: fmi2Component, kind: c_int, value: *mut f64) -> fmi2Status {
    status_query(c, "fmi2GetRealStatus", kind, |i, k| {
        let out = slice_mut(value, 1).ok_or("NULL value")?;
        if k == 2 {
            out[0] = i.last_successful_time();
            Ok(())
        } else {
            Err(format!("status kind {k} not available as Real"))
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    kind: c_int,
    _value: *mut c_int,
) -> fmi2Status {
    status_query(c, "fmi2GetIntegerStatus", kind, |_, k| {
        Err(format!("status kind {k} not available as Integer"))
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    kind: c_int,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    status_query(c, "fmi2GetBooleanStatus", kind, |i, k| {
        let out = slice_mut(value, 1).ok_or("NULL value")?;
        if k == 3 {
            out[0] = i.terminated_status() as fmi2Boolean;
            Ok(())
        } else {
            Err(format!("status kind {k} not available as Boolean"))
        }
    })
}

#[no_mangle]
pub extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    kind: c_int,
    _value: *mut *const c_char,
) -> fmi2Status {
    status_query(c, "fmi2GetStringStatus", kind, |_, k| {
        Err(format!(
            "status kind {k} not available as String (no asynchronous steps)"
        ))
    })
}

/// The Model Exchange functions: exported so that every fmi2 symbol resolves; this FMU is
/// co-simulation only, so each returns fmi2Error with a log line.
macro_rules! me_only {
    ($($fname:ident ( $($arg:ident : $t:ty),* );)*) => {$(
        #[no_mangle]
        pub extern "C" fn $fname(c: fmi2Component $(, $arg: $t)*) -> fmi2Status {
            $(let _ = $arg;)*
            with_instance(c, stringify!($fname), |i| i.error(concat!(stringify!($fname), ": Model Exchange is not supported by this co-simulation FMU")))
        }
    )*};
}
me_only! {
    fmi2EnterEventMode();
    fmi2NewDiscreteStates(info: *mut c_void);
    fmi2EnterContinuousTimeMode();
    fmi2CompletedIntegratorStep(no_set: fmi2Boolean, enter_event: *mut fmi2Boolean, terminate: *mut fmi2Boolean);
    fmi2SetTime(t: f64);
    fmi2SetContinuousStates(x: *const f64, n: usize);
    fmi2GetDerivatives(dx: *mut f64, n: usize);
    fmi2GetEventIndicators(ind: *mut f64, n: usize);
    fmi2GetContinuousStates(x: *mut f64, n: usize);
    fmi2GetNominalsOfContinuousStates(x: *mut f64, n: usize);
}
