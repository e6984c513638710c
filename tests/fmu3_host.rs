//! A Rust FMI 3.0 host: loads the FMU library with libloading and drives the FMI 3.0 entry
//! points. The FMI 3.0 interface must give what FMI 2.0 gives, bit for bit (the same
//! estimator and the same library), refuse calls of the wrong type, and stop a host at a
//! non-finite input.

#![allow(non_snake_case)]

mod common;

use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};

use libloading::Library;
use zupt_core::io::{self, Format};
use zupt_core::{Config, ImuSample, Navigator};

type Inst = *mut c_void;
const OK: c_int = 0;
const DISCARD: c_int = 2;
const ERROR: c_int = 3;
const TS: f64 = 0.004;

/// Log lines received: (environment, status, category, message).
static LOGS: Mutex<Vec<(usize, c_int, String, String)>> = Mutex::new(Vec::new());

extern "C" fn logger(env: *mut c_void, status: c_int, cat: *const c_char, msg: *const c_char) {
    // SAFETY (test host): the FMU passes NUL-terminated strings.
    let (cat, msg) = unsafe {
        (
            CStr::from_ptr(cat).to_string_lossy().into_owned(),
            CStr::from_ptr(msg).to_string_lossy().into_owned(),
        )
    };
    LOGS.lock().unwrap().push((env as usize, status, cat, msg));
}

type LogFn = extern "C" fn(*mut c_void, c_int, *const c_char, *const c_char);

macro_rules! api {
    ($($name:ident : $t:ty),* $(,)?) => {
        struct Api { _lib: Library, $($name: $t),* }
        impl Api {
            fn load(path: &std::path::Path) -> Api {
                // SAFETY (test host): loading our own FMU library; the symbol types follow fmi3Functions.h.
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
    fmi3GetVersion: unsafe extern "C" fn() -> *const c_char,
    fmi3InstantiateCoSimulation: unsafe extern "C" fn(*const c_char, *const c_char, *const c_char, bool, bool, bool, bool, *const c_uint, usize, *mut c_void, Option<LogFn>, *const c_void) -> Inst,
    fmi3InstantiateModelExchange: unsafe extern "C" fn(*const c_char, *const c_char, *const c_char, bool, bool, *mut c_void, Option<LogFn>) -> Inst,
    fmi3FreeInstance: unsafe extern "C" fn(Inst),
    fmi3SetDebugLogging: unsafe extern "C" fn(Inst, bool, usize, *const *const c_char) -> c_int,
    fmi3EnterInitializationMode: unsafe extern "C" fn(Inst, bool, f64, f64, bool, f64) -> c_int,
    fmi3ExitInitializationMode: unsafe extern "C" fn(Inst) -> c_int,
    fmi3EnterEventMode: unsafe extern "C" fn(Inst) -> c_int,
    fmi3Terminate: unsafe extern "C" fn(Inst) -> c_int,
    fmi3Reset: unsafe extern "C" fn(Inst) -> c_int,
    fmi3GetFloat64: unsafe extern "C" fn(Inst, *const c_uint, usize, *mut f64, usize) -> c_int,
    fmi3SetFloat64: unsafe extern "C" fn(Inst, *const c_uint, usize, *const f64, usize) -> c_int,
    fmi3GetInt32: unsafe extern "C" fn(Inst, *const c_uint, usize, *mut i32, usize) -> c_int,
    fmi3SetInt32: unsafe extern "C" fn(Inst, *const c_uint, usize, *const i32, usize) -> c_int,
    fmi3GetInt64: unsafe extern "C" fn(Inst, *const c_uint, usize, *mut i64, usize) -> c_int,
    fmi3SetInt64: unsafe extern "C" fn(Inst, *const c_uint, usize, *const i64, usize) -> c_int,
    fmi3GetBoolean: unsafe extern "C" fn(Inst, *const c_uint, usize, *mut bool, usize) -> c_int,
    fmi3GetFloat32: unsafe extern "C" fn(Inst, *const c_uint, usize, *mut f32, usize) -> c_int,
    fmi3DoStep: unsafe extern "C" fn(Inst, f64, f64, bool, *mut bool, *mut bool, *mut bool, *mut f64) -> c_int,
    fmi3GetFMUState: unsafe extern "C" fn(Inst, *mut *mut c_void) -> c_int,
    fmi3SetFMUState: unsafe extern "C" fn(Inst, *mut c_void) -> c_int,
    fmi3FreeFMUState: unsafe extern "C" fn(Inst, *mut *mut c_void) -> c_int,
    fmi3SerializedFMUStateSize: unsafe extern "C" fn(Inst, *mut c_void, *mut usize) -> c_int,
    fmi3SerializeFMUState: unsafe extern "C" fn(Inst, *mut c_void, *mut u8, usize) -> c_int,
    fmi3DeserializeFMUState: unsafe extern "C" fn(Inst, *const u8, usize, *mut *mut c_void) -> c_int,
    fmi3UpdateDiscreteStates: unsafe extern "C" fn(Inst, *mut bool, *mut bool, *mut bool, *mut bool, *mut bool, *mut f64) -> c_int,
}

fn api() -> &'static Api {
    static API: OnceLock<Api> = OnceLock::new();
    API.get_or_init(|| Api::load(&common::fmu_library()))
}

fn vr(name: &str) -> c_uint {
    zupt_fmu::table()
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("{name}"))
        .vr
}

/// An FMI 3.0 instance of the estimator (or of `token`'s model).
struct Fmu(Inst);

impl Fmu {
    fn new(env: usize) -> Fmu {
        Self::of(zupt_fmu::GUID, env, false)
    }
    fn of(token: &str, env: usize, event_mode: bool) -> Fmu {
        let t = CString::new(token).unwrap();
        // SAFETY (test host): valid strings; the logger outlives the instance.
        let c = unsafe {
            (api().fmi3InstantiateCoSimulation)(
                c"zupt3".as_ptr(),
                t.as_ptr(),
                c"/tmp/".as_ptr(),
                false,
                false,
                event_mode,
                false,
                std::ptr::null(),
                0,
                env as *mut c_void,
                Some(logger),
                std::ptr::null(),
            )
        };
        Fmu(c)
    }
    fn init(&self, ints: &[(&str, i32)]) {
        let a = api();
        unsafe {
            assert_eq!(
                (a.fmi3EnterInitializationMode)(self.0, false, 0.0, 0.0, false, 0.0),
                OK
            );
            for (n, v) in ints {
                assert_eq!((a.fmi3SetInt32)(self.0, &vr(n), 1, v, 1), OK, "{n}");
            }
            assert_eq!((a.fmi3ExitInitializationMode)(self.0), OK);
        }
    }
    /// One step: (status, terminateSimulation, lastSuccessfulTime).
    fn step(&self, k: usize, s: &ImuSample) -> (c_int, bool, f64) {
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
        let (mut ev, mut term, mut early, mut last) = (true, true, true, -1.0);
        unsafe {
            assert_eq!(
                (api().fmi3SetFloat64)(self.0, vrs.as_ptr(), 6, v.as_ptr(), 6),
                OK
            );
            let st = (api().fmi3DoStep)(
                self.0,
                k as f64 * TS,
                TS,
                true,
                &mut ev,
                &mut term,
                &mut early,
                &mut last,
            );
            assert!(!ev && !early, "no events, no early return");
            (st, term, last)
        }
    }
    fn pos(&self) -> ([u64; 3], i32) {
        let vrs = [vr("pos_n"), vr("pos_e"), vr("pos_d")];
        let mut p = [0.0; 3];
        let mut n = 0;
        unsafe {
            assert_eq!(
                (api().fmi3GetFloat64)(self.0, vrs.as_ptr(), 3, p.as_mut_ptr(), 3),
                OK
            );
            assert_eq!(
                (api().fmi3GetInt32)(self.0, &vr("samples"), 1, &mut n, 1),
                OK
            );
        }
        (p.map(f64::to_bits), n)
    }
}

impl Drop for Fmu {
    fn drop(&mut self) {
        unsafe { (api().fmi3FreeInstance)(self.0) }
    }
}

fn walk() -> Vec<ImuSample> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/openshoe-100521-44/data_inert.txt");
    io::read(&p, Format::Openshoe)
        .unwrap()
        .samples
        .into_iter()
        .take(2500)
        .collect()
}

fn logs(env: usize) -> Vec<(c_int, String, String)> {
    LOGS.lock()
        .unwrap()
        .iter()
        .filter(|l| l.0 == env)
        .map(|l| (l.1, l.2.clone(), l.3.clone()))
        .collect()
}

/// Stepped through FMI 3.0, the estimator's position after every step is the library's
/// (`Navigator`, as the FMI 2.0 host test checks for FMI 2.0) to the bit.
#[test]
fn fmi3_steps_equal_the_library_bit_for_bit() {
    let s = walk();
    unsafe { assert_eq!(CStr::from_ptr((api().fmi3GetVersion)()), c"3.0") };
    let f = Fmu::new(1);
    f.init(&[("variant", 4)]);
    let mut nav = Navigator::new(&Config::variant(4).unwrap()).unwrap();
    let mut latest = None;
    for (k, smp) in s.iter().enumerate() {
        let (st, term, last) = f.step(k, smp);
        assert_eq!((st, term), (OK, false));
        assert_eq!(last, k as f64 * TS + TS, "t + h");
        let mut x = *smp;
        x.t_s = k as f64 * TS;
        nav.push(x, None, |o| latest = Some(o.state.pos_m)).unwrap();
        let (p, n) = f.pos();
        assert_eq!(n as u64, nav.processed());
        if let Some(q) = latest {
            assert_eq!(p, [q.x, q.y, q.z].map(f64::to_bits), "step {k}");
        }
    }
    assert!(nav.processed() > 2400);
}

/// FMI 3.0 calls are typed: a Float64 call on an Int32 variable, an Int32 call on the
/// enumeration or a value count that differs from the reference count is refused with a log
/// line; the enumeration is read and written as Int64; `time` reads the current time and
/// cannot be set; a type the FMU has none of accepts only an empty call.
#[test]
fn typed_calls_time_and_enumeration() {
    let a = api();
    let env = 2;
    let f = Fmu::new(env);
    unsafe {
        assert_eq!(
            (a.fmi3EnterInitializationMode)(f.0, false, 0.0, 0.0, false, 0.0),
            OK
        );
        let mut x = 0.0;
        assert_eq!((a.fmi3GetFloat64)(f.0, &vr("variant"), 1, &mut x, 1), ERROR);
        let mut i = 0i32;
        assert_eq!((a.fmi3GetInt32)(f.0, &vr("detector"), 1, &mut i, 1), ERROR);
        assert_eq!((a.fmi3SetInt32)(f.0, &vr("detector"), 1, &2, 1), ERROR);
        let mut e = 0i64;
        assert_eq!((a.fmi3GetInt64)(f.0, &vr("detector"), 1, &mut e, 1), OK);
        assert_eq!(e, 5, "ADAPTIVE by default");
        assert_eq!((a.fmi3SetInt64)(f.0, &vr("detector"), 1, &2, 1), OK);
        assert_eq!((a.fmi3GetInt64)(f.0, &vr("detector"), 1, &mut e, 1), OK);
        assert_eq!(e, 2);
        assert_eq!(
            (a.fmi3SetInt64)(f.0, &vr("detector"), 1, &(1i64 << 40), 1),
            ERROR
        );
        assert_eq!(
            (a.fmi3SetInt32)(f.0, &vr("variant"), 1, &4, 2),
            ERROR,
            "nValues != nvr"
        );
        let t = zupt_fmu::variables::TIME_VR;
        assert_eq!((a.fmi3SetFloat64)(f.0, &t, 1, &1.0, 1), ERROR);
        let mut b = true;
        assert_eq!((a.fmi3GetBoolean)(f.0, &vr("stance"), 1, &mut b, 1), OK);
        assert!(!b);
        let mut y = 0.0f32;
        assert_eq!((a.fmi3GetFloat32)(f.0, std::ptr::null(), 0, &mut y, 0), OK);
        assert_eq!((a.fmi3GetFloat32)(f.0, &vr("pos_n"), 1, &mut y, 1), ERROR);
        assert_eq!((a.fmi3ExitInitializationMode)(f.0), OK);
        let s = walk();
        for (k, smp) in s[..10].iter().enumerate() {
            assert_eq!(f.step(k, smp).0, OK);
        }
        assert_eq!((a.fmi3GetFloat64)(f.0, &t, 1, &mut x, 1), OK);
        assert_eq!(x, 9.0 * TS + TS, "the end of the last step");
    }
    let l = logs(env);
    assert!(
        l.iter().any(|(st, cat, m)| *st == ERROR
            && cat == "logStatusError"
            && m.contains("fmi3GetFloat64")
            && m.contains("an Int32")),
        "{l:?}"
    );
    assert!(l
        .iter()
        .any(|(_, _, m)| m.contains("time is the independent variable")));
}

/// A non-finite input: fmi3Discard with terminateSimulation true and lastSuccessfulTime at the
/// sample, so a host stops instead of retrying; the filter is unchanged and a finite sample
/// continues it.
#[test]
fn nan_input_asks_the_host_to_stop() {
    let env = 3;
    let s = walk();
    let f = Fmu::new(env);
    f.init(&[("variant", 4)]);
    for (k, smp) in s[..300].iter().enumerate() {
        assert_eq!(f.step(k, smp).0, OK);
    }
    let before = f.pos();
    let mut bad = s[300];
    bad.gyro_rad_s.y = f64::NAN;
    let (st, term, last) = f.step(300, &bad);
    assert_eq!((st, term, last), (DISCARD, true, 300.0 * TS));
    assert_eq!(f.pos(), before, "filter unchanged");
    assert_eq!(f.step(300, &s[300]), (OK, false, 300.0 * TS + TS));
    let l = logs(env);
    assert!(
        l.iter().any(|(st, _, m)| *st == DISCARD
            && m.starts_with("fmi3DoStep")
            && m.contains("terminateSimulation is now true")),
        "{l:?}"
    );
}

/// Event mode, Model Exchange and unknown tokens are refused at instantiation with a log line;
/// event-mode calls on an instance are refused; the lifecycle runs to Terminate and Reset.
#[test]
fn refusals_and_lifecycle() {
    let a = api();
    assert!(Fmu::of(zupt_fmu::GUID, 4, true).0.is_null());
    assert!(Fmu::of("{not-ours}", 4, false).0.is_null());
    unsafe {
        let me = (a.fmi3InstantiateModelExchange)(
            c"me".as_ptr(),
            CString::new(zupt_fmu::GUID).unwrap().as_ptr(),
            c"".as_ptr(),
            false,
            false,
            4 as *mut c_void,
            Some(logger),
        );
        assert!(me.is_null());
    }
    let l = logs(4);
    assert!(
        l.iter().any(|(_, _, m)| m.contains("hasEventMode = false")),
        "{l:?}"
    );
    assert!(l.iter().any(|(_, _, m)| m.contains("instantiation token")));
    assert!(l.iter().any(|(_, _, m)| m.contains("Co-Simulation only")));
    let f = Fmu::new(5);
    f.init(&[("variant", 2)]);
    let mut o = [false; 5];
    let mut t = 0.0;
    unsafe {
        assert_eq!((a.fmi3EnterEventMode)(f.0), ERROR);
        assert_eq!(
            (a.fmi3UpdateDiscreteStates)(
                f.0, &mut o[0], &mut o[1], &mut o[2], &mut o[3], &mut o[4], &mut t
            ),
            ERROR
        );
        assert_eq!(f.step(0, &walk()[0]).0, OK);
        assert_eq!((a.fmi3Terminate)(f.0), OK);
        assert_eq!((a.fmi3Reset)(f.0), OK);
    }
    f.init(&[("variant", 3)]);
    assert_eq!(f.step(0, &walk()[0]).0, OK);
}

/// The FMU state through FMI 3.0: get/set and serialize/deserialize into another instance
/// continue bit for bit; a flipped bit is refused.
#[test]
fn fmu_state_roundtrips_through_fmi3() {
    let a = api();
    let s = walk();
    let f = Fmu::new(6);
    f.init(&[("variant", 5)]);
    for (k, smp) in s[..1000].iter().enumerate() {
        f.step(k, smp);
    }
    let mut st: *mut c_void = std::ptr::null_mut();
    unsafe { assert_eq!((a.fmi3GetFMUState)(f.0, &mut st), OK) };
    let run_on = |f: &Fmu| -> Vec<([u64; 3], i32)> {
        (1000..1400)
            .map(|k| {
                assert_eq!(f.step(k, &s[k]).0, OK);
                f.pos()
            })
            .collect()
    };
    let first = run_on(&f);
    unsafe { assert_eq!((a.fmi3SetFMUState)(f.0, st), OK) };
    assert_eq!(run_on(&f), first);
    let mut size = 0usize;
    let mut buf;
    unsafe {
        assert_eq!((a.fmi3SerializedFMUStateSize)(f.0, st, &mut size), OK);
        buf = vec![0u8; size];
        assert_eq!(
            (a.fmi3SerializeFMUState)(f.0, st, buf.as_mut_ptr(), size),
            OK
        );
        assert_eq!((a.fmi3FreeFMUState)(f.0, &mut st), OK);
        assert!(st.is_null());
    }
    let g = Fmu::new(6);
    let mut st2: *mut c_void = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            (a.fmi3DeserializeFMUState)(g.0, buf.as_ptr(), size, &mut st2),
            OK
        );
        assert_eq!((a.fmi3SetFMUState)(g.0, st2), OK);
        assert_eq!((a.fmi3FreeFMUState)(g.0, &mut st2), OK);
    }
    assert_eq!(run_on(&g), first);
    let mut bad = buf.clone();
    bad[size / 2] ^= 0x10;
    let mut st3: *mut c_void = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            (a.fmi3DeserializeFMUState)(g.0, bad.as_ptr(), size, &mut st3),
            ERROR
        )
    };
    assert!(st3.is_null());
}

/// A state pointer the host got wrong is an Error with a log line, never dereferenced as a
/// state: the state itself passed to fmi3FreeFMUState instead of its address (as fmusim
/// c8d4e6d's state save and restore does; GaitSim segfaulted), a freed state, another
/// instance's state, and a pointer that was never a state. The state stays usable after each.
#[test]
fn foreign_fmu_state_pointers_are_errors() {
    let a = api();
    let s = walk();
    for token in [zupt_fmu::GUID, zupt_fmu::gaitsim::GUID] {
        let env = if token == zupt_fmu::GUID { 30 } else { 31 };
        let f = Fmu::of(token, env, false);
        f.init(&[]);
        let other = Fmu::new(32);
        other.init(&[]);
        let mut st: *mut c_void = std::ptr::null_mut();
        let mut theirs: *mut c_void = std::ptr::null_mut();
        let mut fake = [0u64; 64];
        let fake_p = fake.as_mut_ptr() as *mut c_void;
        unsafe {
            assert_eq!((a.fmi3GetFMUState)(f.0, &mut st), OK);
            assert_eq!((a.fmi3GetFMUState)(other.0, &mut theirs), OK);
            // The state itself where its address belongs.
            assert_eq!((a.fmi3FreeFMUState)(f.0, st as *mut *mut c_void), ERROR);
            // Another instance's state, and a pointer that is no state.
            assert_eq!((a.fmi3SetFMUState)(f.0, theirs), ERROR);
            assert_eq!((a.fmi3SetFMUState)(f.0, fake_p), ERROR);
            let mut size = 0usize;
            assert_eq!(
                (a.fmi3SerializedFMUStateSize)(f.0, fake_p, &mut size),
                ERROR
            );
            assert_eq!(
                (a.fmi3SerializeFMUState)(f.0, fake_p, fake.as_mut_ptr() as *mut u8, 8),
                ERROR
            );
            let mut slot = fake_p;
            assert_eq!((a.fmi3FreeFMUState)(f.0, &mut slot), ERROR);
            assert_eq!(
                (a.fmi3GetFMUState)(f.0, &mut slot),
                ERROR,
                "a slot holding no state of ours is not overwritten"
            );
            assert!(
                fake.iter().all(|&w| w == 0),
                "nothing written through the fake pointer"
            );
            let mut theirs_slot = theirs;
            assert_eq!((a.fmi3FreeFMUState)(f.0, &mut theirs_slot), ERROR);
            // The real state is still live and works; freed once, it is gone.
            assert_eq!((a.fmi3SetFMUState)(f.0, st), OK);
            let stale = st;
            assert_eq!((a.fmi3FreeFMUState)(f.0, &mut st), OK);
            assert!(st.is_null());
            assert_eq!((a.fmi3SetFMUState)(f.0, stale), ERROR);
            let mut stale_slot = stale;
            assert_eq!((a.fmi3FreeFMUState)(f.0, &mut stale_slot), ERROR);
            assert_eq!((a.fmi3FreeFMUState)(other.0, &mut theirs), OK);
        }
        if token == zupt_fmu::GUID {
            assert_eq!(f.step(0, &s[0]).0, OK, "the instance still steps");
        }
        let l = logs(env);
        assert!(
            l.iter().any(|(st, _, m)| *st == ERROR
                && m.contains("fmi3FreeFMUState: was given the FMU state")
                && m.contains("not the address of a variable holding it")),
            "{l:?}"
        );
        assert!(
            l.iter()
                .any(|(_, _, m)| m.contains("is not a live FMU state of this instance")),
            "{l:?}"
        );
    }
}

/// With `logCalls` on, every call is logged under its FMI 3.0 name.
#[test]
fn log_calls_under_fmi3_names() {
    let a = api();
    let env = 7;
    let f = Fmu::new(env);
    f.init(&[("variant", 1)]);
    let cats = [c"logCalls".as_ptr()];
    unsafe { assert_eq!((a.fmi3SetDebugLogging)(f.0, true, 1, cats.as_ptr()), OK) };
    assert_eq!(f.step(0, &walk()[0]).0, OK);
    let l = logs(env);
    for call in ["fmi3SetFloat64 -> Ok", "fmi3DoStep -> Ok"] {
        assert!(
            l.iter().any(|(_, c, m)| c == "logCalls" && m == call),
            "{call}: {l:?}"
        );
    }
}

/// GaitSim through FMI 3.0 gives `zupt simulate`'s samples bit for bit, at its defaults, with
/// error parameters set (against the same values in an `--imu FILE.toml`), with single-rate
/// physics (`physics` = 1 against `--physics single`; the default is multi-rate) and with a tilted sensor
/// (`mount_*_deg` against `--mount-tilt`), and asks the host to stop
/// (terminateSimulation) when the walk has ended.
#[test]
fn gaitsim_through_fmi3_equals_zupt_simulate() {
    let dir = common::temp_dir("fmi3-gait");
    let toml = dir.join("custom.toml");
    std::fs::write(
        &toml,
        "preset = \"bmi085\"\n[acc]\nnoise_density = 0.003\n[gyro]\nturn_on_bias = 0.02\nbias_instability = 2e-4\n",
    )
    .unwrap();
    let custom = [
        ("acc_noise_density", 0.003),
        ("gyro_turn_on_bias", 0.02),
        ("gyro_bias_instability", 2e-4),
    ];
    let default = compare_gaitsim(&dir.join("a"), "bmi085", &[], &[]);
    let set = compare_gaitsim(&dir.join("b"), toml.to_str().unwrap(), &custom, &[]);
    assert_ne!(default, set, "the error parameters change the samples");
    let single = compare_gaitsim(&dir.join("c"), "bmi085", &[], &[("physics", 1)]);
    assert_ne!(default, single, "single-rate physics changes the samples");
    let tilt = [("mount_roll_deg", -5.0), ("mount_pitch_deg", 30.0)];
    let tilted = compare_gaitsim(&dir.join("d"), "bmi085", &tilt, &[]);
    assert_ne!(default, tilted, "a tilted sensor changes the samples");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Run `zupt simulate --imu IMU` into `out` and GaitSim (FMI 3.0) with `reals` and `ints`
/// set (the int `physics` = 1 gives `--physics single`, else `--physics multi-rate`; the reals `mount_*_deg` make
/// `--mount-tilt`); assert they agree bit for bit; the first accelerometer sample's bits.
fn compare_gaitsim(
    out: &std::path::Path,
    imu_arg: &str,
    reals: &[(&str, f64)],
    ints: &[(&str, i32)],
) -> u64 {
    let a = api();
    let physics = if ints.contains(&("physics", 1)) {
        "single"
    } else {
        "multi-rate"
    };
    let angle = |n: &str| reals.iter().find(|x| x.0 == n).map_or(0.0, |x| x.1);
    let tilt = format!(
        "{},{},{}",
        angle("mount_roll_deg"),
        angle("mount_pitch_deg"),
        angle("mount_yaw_deg")
    );
    let st = std::process::Command::new(env!("CARGO_BIN_EXE_zupt"))
        .args([
            "simulate",
            "--scenario",
            "straight",
            "--strides",
            "4",
            "--rate",
            "250",
            "--imu",
            imu_arg,
            "--physics",
            physics,
            "--mount-tilt",
            &tilt,
            "--out",
        ])
        .arg(out)
        .output()
        .unwrap();
    common::success(&st);
    let imu: Vec<Vec<f64>> = std::fs::read_to_string(out.join("imu.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let table = zupt_fmu::gaitsim::variables();
    let v = |n: &str| table.iter().find(|x| x.name == n).unwrap().vr;
    let outs: Vec<c_uint> = ["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"]
        .iter()
        .map(|n| v(n))
        .collect();
    let g = Fmu::of(zupt_fmu::gaitsim::GUID, 8, false);
    assert!(!g.0.is_null());
    let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
    let mut first = 0;
    unsafe {
        assert_eq!(
            (a.fmi3EnterInitializationMode)(g.0, false, 0.0, 0.0, false, 0.0),
            OK
        );
        assert_eq!((a.fmi3SetInt32)(g.0, &v("strides"), 1, &4, 1), OK);
        for (n, x) in reals {
            assert_eq!((a.fmi3SetFloat64)(g.0, &v(n), 1, x, 1), OK, "{n}");
        }
        for (n, x) in ints {
            assert_eq!((a.fmi3SetInt32)(g.0, &v(n), 1, x, 1), OK, "{n}");
        }
        assert_eq!((a.fmi3ExitInitializationMode)(g.0), OK);
        let mut k = 0;
        loop {
            let mut u = [0.0; 6];
            assert_eq!(
                (a.fmi3GetFloat64)(g.0, outs.as_ptr(), 6, u.as_mut_ptr(), 6),
                OK
            );
            for (j, x) in u.iter().enumerate() {
                assert_eq!(x.to_bits(), imu[k][1 + j].to_bits(), "sample {k}");
            }
            if k == 0 {
                first = u[0].to_bits();
            }
            let st = (a.fmi3DoStep)(
                g.0,
                k as f64 * TS,
                TS,
                true,
                &mut ev,
                &mut term,
                &mut early,
                &mut last,
            );
            if st != OK {
                assert_eq!((st, term), (DISCARD, true), "the end of the walk");
                break;
            }
            k += 1;
        }
        assert_eq!(k + 1, imu.len(), "every sample came through");
    }
    // The end of the walk says how to make it longer, not that a corrected input would help.
    let l = logs(8);
    let end = l
        .iter()
        .rev()
        .find(|(st, _, _)| *st == DISCARD)
        .expect("a Discard log line");
    assert!(
        end.2.contains("the walk has ended after")
            && end
                .2
                .contains("set the parameter strides (now 4, at most 5000)")
            && !end.2.contains("input"),
        "{}",
        end.2
    );
    first
}

/// A seeded, bounded fuzz of the FMI 3.0 entry points: random calls with random values (NaN,
/// ±inf, huge, wrong types, NULL arrays, mismatched counts) in random order never crash the
/// process; afterwards a reset instance steps as the library does.
#[test]
fn fuzz_random_fmi3_call_sequences() {
    use rand::{Rng, SeedableRng};
    let a = api();
    let s = walk();
    let mut rng = rand::rngs::StdRng::seed_from_u64(20261215);
    let nvars = zupt_fmu::table().len() as c_uint;
    let weird = [
        0.0,
        -1.0,
        1e308,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        0.004,
        9.81,
        4.0,
    ];
    for round in 0..12 {
        let f = Fmu::new(20);
        let mut states: Vec<*mut c_void> = Vec::new();
        let mut t = 0.0;
        for _ in 0..400 {
            let r: c_uint = match rng.random_range(0..10) {
                0 => zupt_fmu::variables::TIME_VR,
                1 => rng.random_range(0..2000),
                _ => rng.random_range(0..nvars),
            };
            let v = if rng.random_bool(0.5) {
                weird[rng.random_range(0..weird.len())]
            } else {
                rng.random_range(-20.0..20.0)
            };
            let i: i32 = rng.random_range(-3..12);
            let nv = if rng.random_bool(0.9) {
                1
            } else {
                rng.random_range(0..3)
            };
            let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
            unsafe {
                match rng.random_range(0..14) {
                    0 => {
                        let _ = (a.fmi3EnterInitializationMode)(
                            f.0,
                            rng.random_bool(0.5),
                            v,
                            v,
                            rng.random_bool(0.5),
                            v,
                        );
                    }
                    1 => {
                        let _ = (a.fmi3ExitInitializationMode)(f.0);
                    }
                    2..=4 => {
                        let smp = &s[rng.random_range(0..s.len())];
                        let u = [
                            smp.acc_m_s2.x,
                            smp.acc_m_s2.y,
                            smp.acc_m_s2.z,
                            smp.gyro_rad_s.x,
                            smp.gyro_rad_s.y,
                            v,
                        ];
                        let vrs: Vec<c_uint> = (0..6).collect();
                        let _ = (a.fmi3SetFloat64)(f.0, vrs.as_ptr(), 6, u.as_ptr(), 6);
                        let h = if rng.random_bool(0.9) { TS } else { v };
                        let _ = (a.fmi3DoStep)(
                            f.0, t, h, true, &mut ev, &mut term, &mut early, &mut last,
                        );
                        if rng.random_bool(0.05) {
                            let _ = (a.fmi3DoStep)(
                                f.0,
                                t,
                                h,
                                true,
                                std::ptr::null_mut(),
                                &mut term,
                                &mut early,
                                &mut last,
                            );
                        }
                        t += TS;
                    }
                    5 => {
                        let vals = [v; 3]; // room for the mismatched counts
                        let _ = (a.fmi3SetFloat64)(f.0, &r, 1, vals.as_ptr(), nv);
                    }
                    6 => {
                        let (ints, longs) = ([i; 3], [i as i64 * 1_000_000_007; 3]);
                        let _ = (a.fmi3SetInt32)(f.0, &r, 1, ints.as_ptr(), nv);
                        let _ = (a.fmi3SetInt64)(f.0, &r, 1, longs.as_ptr(), nv);
                    }
                    7 => {
                        let (mut x, mut n, mut e, mut b) = (0.0, 0, 0i64, false);
                        let _ = (a.fmi3GetFloat64)(f.0, &r, 1, &mut x, 1);
                        let _ = (a.fmi3GetInt32)(f.0, &r, 1, &mut n, 1);
                        let _ = (a.fmi3GetInt64)(f.0, &r, 1, &mut e, 1);
                        let _ = (a.fmi3GetBoolean)(f.0, &r, 1, &mut b, 1);
                        let _ = (a.fmi3GetFloat64)(f.0, &r, 3, std::ptr::null_mut(), 3);
                    }
                    8 => {
                        let _ = (a.fmi3Terminate)(f.0);
                    }
                    9 => {
                        let _ = (a.fmi3Reset)(f.0);
                    }
                    10 => {
                        let mut st = std::ptr::null_mut();
                        if (a.fmi3GetFMUState)(f.0, &mut st) == OK {
                            states.push(st);
                        }
                    }
                    11 => {
                        if let Some(&st) = states.last() {
                            let _ = (a.fmi3SetFMUState)(f.0, st);
                        }
                    }
                    12 => {
                        if let Some(&st) = states.first() {
                            let mut n = 0usize;
                            if (a.fmi3SerializedFMUStateSize)(f.0, st, &mut n) == OK {
                                let mut b = vec![0u8; n];
                                let _ = (a.fmi3SerializeFMUState)(f.0, st, b.as_mut_ptr(), n);
                                let k = rng.random_range(0..n);
                                if rng.random_bool(0.5) {
                                    b[k] = rng.random::<u8>();
                                }
                                let mut out = std::ptr::null_mut();
                                let cut = rng.random_range(0..=n);
                                if (a.fmi3DeserializeFMUState)(f.0, b.as_ptr(), cut, &mut out) == OK
                                {
                                    let _ = (a.fmi3SetFMUState)(f.0, out);
                                    let _ = (a.fmi3FreeFMUState)(f.0, &mut out);
                                }
                            }
                        }
                    }
                    _ => {
                        let mut o = [false; 5];
                        let mut x = 0.0;
                        let mut y = 0.0f32;
                        let _ = (a.fmi3EnterEventMode)(f.0);
                        let _ = (a.fmi3UpdateDiscreteStates)(
                            f.0, &mut o[0], &mut o[1], &mut o[2], &mut o[3], &mut o[4], &mut x,
                        );
                        let _ = (a.fmi3GetFloat32)(f.0, &r, 1, &mut y, 1);
                    }
                }
            }
        }
        unsafe {
            for mut st in states {
                assert_eq!((a.fmi3FreeFMUState)(f.0, &mut st), OK);
            }
            assert_eq!((a.fmi3Reset)(f.0), OK, "round {round}");
        }
        f.init(&[("variant", 2)]);
        let mut nav = Navigator::new(&Config::variant(2).unwrap()).unwrap();
        let mut latest = None;
        for (k, smp) in s[..200].iter().enumerate() {
            assert_eq!(f.step(k, smp).0, OK);
            let mut x = *smp;
            x.t_s = k as f64 * TS;
            nav.push(x, None, |o| latest = Some(o.state.pos_m)).unwrap();
            if let Some(q) = latest {
                assert_eq!(
                    f.pos().0,
                    [q.x, q.y, q.z].map(f64::to_bits),
                    "round {round}, step {k}"
                );
            }
        }
    }
}
