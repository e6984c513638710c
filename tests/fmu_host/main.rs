//! A Rust FMI host: loads the built FMU library with libloading and drives it through every
//! call a host can make. The library is built (release) on first use.
//!
//! The logger callback is declared with six fixed arguments: the FMU always calls it as
//! `logger(env, name, status, category, "%s", message)`, and on x86-64 System V a variadic call
//! passes those in the same registers as a plain one, so the host can read the message.

#![allow(non_snake_case)]

#[path = "../common/mod.rs"]
mod common;

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

use libloading::Library;
use rand::{Rng, SeedableRng};
use zupt_core::io::{self, Format};
use zupt_core::{Config, ImuSample, Navigator};

type Comp = *mut c_void;
const OK: c_int = 0;
const DISCARD: c_int = 2;
const ERROR: c_int = 3;

#[repr(C)]
struct Callbacks {
    logger: Option<
        extern "C" fn(
            *mut c_void,
            *const c_char,
            c_int,
            *const c_char,
            *const c_char,
            *const c_char,
        ),
    >,
    alloc: Option<extern "C" fn(usize, usize) -> *mut c_void>,
    free: Option<extern "C" fn(*mut c_void)>,
    step_finished: Option<extern "C" fn(*mut c_void, c_int)>,
    env: *mut c_void,
}

/// Log lines received, per environment (an index into LOGS).
static LOGS: Mutex<Vec<(usize, c_int, String)>> = Mutex::new(Vec::new());

extern "C" fn logger(
    env: *mut c_void,
    _name: *const c_char,
    status: c_int,
    cat: *const c_char,
    fmt: *const c_char,
    arg: *const c_char,
) {
    assert!(!cat.is_null(), "NULL log category");
    // SAFETY (test host): the FMU passes NUL-terminated strings, the message as the "%s" argument.
    let fmt = unsafe { CStr::from_ptr(fmt) }
        .to_string_lossy()
        .into_owned();
    assert_eq!(fmt, "%s");
    let msg = unsafe { CStr::from_ptr(arg) }
        .to_string_lossy()
        .into_owned();
    LOGS.lock().unwrap().push((env as usize, status, msg));
}

macro_rules! api {
    ($($name:ident : $t:ty),* $(,)?) => {
        struct Api { _lib: Library, $($name: $t),* }
        impl Api {
            fn load(path: &std::path::Path) -> Api {
                // SAFETY (test host): loading our own FMU library; the symbol types follow fmi2Functions.h.
                unsafe {
                    let lib = Library::new(path).expect("load FMU library");
                    $(let $name = *lib.get::<$t>(concat!(stringify!($name), "\0").as_bytes()).expect(stringify!($name));)*
                    Api { _lib: lib, $($name),* }
                }
            }
        }
    };
}

api! {
    fmi2GetVersion: unsafe extern "C" fn() -> *const c_char,
    fmi2GetTypesPlatform: unsafe extern "C" fn() -> *const c_char,
    fmi2Instantiate: unsafe extern "C" fn(*const c_char, c_int, *const c_char, *const c_char, *const Callbacks, c_int, c_int) -> Comp,
    fmi2FreeInstance: unsafe extern "C" fn(Comp),
    fmi2SetDebugLogging: unsafe extern "C" fn(Comp, c_int, usize, *const *const c_char) -> c_int,
    fmi2SetupExperiment: unsafe extern "C" fn(Comp, c_int, f64, f64, c_int, f64) -> c_int,
    fmi2EnterInitializationMode: unsafe extern "C" fn(Comp) -> c_int,
    fmi2ExitInitializationMode: unsafe extern "C" fn(Comp) -> c_int,
    fmi2Terminate: unsafe extern "C" fn(Comp) -> c_int,
    fmi2Reset: unsafe extern "C" fn(Comp) -> c_int,
    fmi2GetReal: unsafe extern "C" fn(Comp, *const c_uint, usize, *mut f64) -> c_int,
    fmi2GetInteger: unsafe extern "C" fn(Comp, *const c_uint, usize, *mut c_int) -> c_int,
    fmi2GetBoolean: unsafe extern "C" fn(Comp, *const c_uint, usize, *mut c_int) -> c_int,
    fmi2GetString: unsafe extern "C" fn(Comp, *const c_uint, usize, *mut *const c_char) -> c_int,
    fmi2SetReal: unsafe extern "C" fn(Comp, *const c_uint, usize, *const f64) -> c_int,
    fmi2SetInteger: unsafe extern "C" fn(Comp, *const c_uint, usize, *const c_int) -> c_int,
    fmi2SetBoolean: unsafe extern "C" fn(Comp, *const c_uint, usize, *const c_int) -> c_int,
    fmi2SetString: unsafe extern "C" fn(Comp, *const c_uint, usize, *const *const c_char) -> c_int,
    fmi2GetFMUstate: unsafe extern "C" fn(Comp, *mut *mut c_void) -> c_int,
    fmi2SetFMUstate: unsafe extern "C" fn(Comp, *mut c_void) -> c_int,
    fmi2FreeFMUstate: unsafe extern "C" fn(Comp, *mut *mut c_void) -> c_int,
    fmi2SerializedFMUstateSize: unsafe extern "C" fn(Comp, *mut c_void, *mut usize) -> c_int,
    fmi2SerializeFMUstate: unsafe extern "C" fn(Comp, *mut c_void, *mut c_char, usize) -> c_int,
    fmi2DeSerializeFMUstate: unsafe extern "C" fn(Comp, *const c_char, usize, *mut *mut c_void) -> c_int,
    fmi2GetDirectionalDerivative: unsafe extern "C" fn(Comp, *const c_uint, usize, *const c_uint, usize, *const f64, *mut f64) -> c_int,
    fmi2SetRealInputDerivatives: unsafe extern "C" fn(Comp, *const c_uint, usize, *const c_int, *const f64) -> c_int,
    fmi2GetRealOutputDerivatives: unsafe extern "C" fn(Comp, *const c_uint, usize, *const c_int, *mut f64) -> c_int,
    fmi2DoStep: unsafe extern "C" fn(Comp, f64, f64, c_int) -> c_int,
    fmi2CancelStep: unsafe extern "C" fn(Comp) -> c_int,
    fmi2GetStatus: unsafe extern "C" fn(Comp, c_int, *mut c_int) -> c_int,
    fmi2GetRealStatus: unsafe extern "C" fn(Comp, c_int, *mut f64) -> c_int,
    fmi2GetIntegerStatus: unsafe extern "C" fn(Comp, c_int, *mut c_int) -> c_int,
    fmi2GetBooleanStatus: unsafe extern "C" fn(Comp, c_int, *mut c_int) -> c_int,
    fmi2GetStringStatus: unsafe extern "C" fn(Comp, c_int, *mut *const c_char) -> c_int,
    fmi2EnterEventMode: unsafe extern "C" fn(Comp) -> c_int,
    fmi2SetTime: unsafe extern "C" fn(Comp, f64) -> c_int,
}

fn lib_path() -> PathBuf {
    common::fmu_library()
}

fn api() -> &'static Api {
    static API: OnceLock<Api> = OnceLock::new();
    API.get_or_init(|| Api::load(&lib_path()))
}

fn vr(name: &str) -> c_uint {
    zupt_fmu::table()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{name}"))
        .vr
}

const OUT_NAMES: [&str; 16] = [
    "pos_n",
    "pos_e",
    "pos_d",
    "vel_n",
    "vel_e",
    "vel_d",
    "roll",
    "pitch",
    "yaw",
    "bias_acc_x",
    "bias_acc_y",
    "bias_acc_z",
    "bias_gyro_x",
    "bias_gyro_y",
    "bias_gyro_z",
    "yaw_std",
];

struct Fmu {
    c: Comp,
    _cb: Box<Callbacks>,
}

// SAFETY (test host): an instance is used by one thread at a time; the FMU keeps no global state.
unsafe impl Send for Fmu {}

impl Fmu {
    fn new(env: usize) -> Fmu {
        Self::with(env, c"file:///tmp/", true)
    }
    fn with(env: usize, resources: &CStr, with_logger: bool) -> Fmu {
        Self::of_model(zupt_fmu::GUID, env, resources, with_logger)
    }
    /// An instance of the model with `guid` (the estimator's or GaitSim's).
    fn of_model(guid: &str, env: usize, resources: &CStr, with_logger: bool) -> Fmu {
        let cb = Box::new(Callbacks {
            logger: if with_logger { Some(logger) } else { None },
            alloc: None,
            free: None,
            step_finished: None,
            env: env as *mut c_void,
        });
        let guid = CString::new(guid).unwrap();
        // SAFETY (test host): valid strings and callbacks that outlive the instance.
        let c = unsafe {
            (api().fmi2Instantiate)(
                c"zupt".as_ptr(),
                1,
                guid.as_ptr(),
                resources.as_ptr(),
                &*cb,
                0,
                0,
            )
        };
        assert!(!c.is_null());
        Fmu { c, _cb: cb }
    }
    fn setup(&self, variant: i32) {
        self.setup_with(variant, &[]);
    }
    /// [`Fmu::setup`] with Real parameters set in initialisation mode.
    fn setup_with(&self, variant: i32, reals: &[(&str, f64)]) {
        let a = api();
        unsafe {
            assert_eq!((a.fmi2SetupExperiment)(self.c, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!((a.fmi2EnterInitializationMode)(self.c), OK);
            assert_eq!(self.set_int("variant", variant), OK);
            for &(name, v) in reals {
                assert_eq!(self.set_real(name, v), OK, "{name} = {v}");
            }
            assert_eq!((a.fmi2ExitInitializationMode)(self.c), OK);
        }
    }
    fn set_int(&self, name: &str, v: c_int) -> c_int {
        let r = vr(name);
        unsafe { (api().fmi2SetInteger)(self.c, &r, 1, &v) }
    }
    fn set_real(&self, name: &str, v: f64) -> c_int {
        let r = vr(name);
        unsafe { (api().fmi2SetReal)(self.c, &r, 1, &v) }
    }
    fn step(&self, k: usize, s: &ImuSample) -> c_int {
        let vrs: Vec<c_uint> = ["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"]
            .iter()
            .map(|n| vr(n))
            .collect();
        let v = [
            s.acc_m_s2.x,
            s.acc_m_s2.y,
            s.acc_m_s2.z,
            s.gyro_rad_s.x,
            s.gyro_rad_s.y,
            s.gyro_rad_s.z,
        ];
        unsafe {
            let r = (api().fmi2SetReal)(self.c, vrs.as_ptr(), 6, v.as_ptr());
            if r != OK {
                return r;
            }
            (api().fmi2DoStep)(self.c, k as f64 * 0.004, 0.004, 1)
        }
    }
    fn outputs(&self) -> (Vec<f64>, i32, bool) {
        let vrs: Vec<c_uint> = OUT_NAMES.iter().map(|n| vr(n)).collect();
        let mut v = vec![0.0; vrs.len()];
        let (mut n, mut st) = (0, 0);
        let (rn, rs) = (vr("samples"), vr("stance"));
        unsafe {
            assert_eq!(
                (api().fmi2GetReal)(self.c, vrs.as_ptr(), vrs.len(), v.as_mut_ptr()),
                OK
            );
            assert_eq!((api().fmi2GetInteger)(self.c, &rn, 1, &mut n), OK);
            assert_eq!((api().fmi2GetBoolean)(self.c, &rs, 1, &mut st), OK);
        }
        (v, n, st != 0)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { (api().fmi2FreeInstance)(self.c) }
    }
}

fn walk() -> Vec<ImuSample> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/openshoe-100521-44/data_inert.txt");
    io::read(&p, Format::Openshoe)
        .unwrap()
        .samples
        .into_iter()
        .take(3000)
        .collect()
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// The library's own outputs, as the FMU reports them, after each pushed sample.
fn reference(variant: u8, samples: &[ImuSample]) -> Vec<(Vec<u64>, i32)> {
    reference_with(&Config::variant(variant).unwrap(), samples)
}

/// [`reference`] for any configuration.
fn reference_with(cfg: &Config, samples: &[ImuSample]) -> Vec<(Vec<u64>, i32)> {
    let mut nav = Navigator::new(cfg).unwrap();
    let mut latest: Option<zupt_core::Output> = None;
    samples
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let mut s = *s;
            s.t_s = k as f64 * 0.004;
            nav.push(s, None, |o| latest = Some(*o)).unwrap();
            let v = latest.map(|o| {
                let x = o.state;
                vec![
                    x.pos_m.x,
                    x.pos_m.y,
                    x.pos_m.z,
                    x.vel_m_s.x,
                    x.vel_m_s.y,
                    x.vel_m_s.z,
                    o.euler_rad.x,
                    o.euler_rad.y,
                    o.euler_rad.z,
                    x.bias_acc_m_s2.x,
                    x.bias_acc_m_s2.y,
                    x.bias_acc_m_s2.z,
                    x.bias_gyro_rad_s.x,
                    x.bias_gyro_rad_s.y,
                    x.bias_gyro_rad_s.z,
                    o.yaw_std_rad,
                ]
            });
            (bits(&v.unwrap_or(vec![0.0; 16])), nav.processed() as i32)
        })
        .collect()
}

mod lifecycle;
mod robustness;
