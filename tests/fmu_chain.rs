//! The co-simulation chain in a Rust master: GaitSim, then ZuptEstimator, at each
//! communication point, the six IMU values passed across. Both models come from the one FMU
//! library (chosen by GUID). The chain's samples are `zupt simulate`'s and its trajectory is
//! `zupt run`'s on them, bit for bit.

#![allow(non_snake_case)]

mod common;

use std::ffi::{c_char, c_int, c_uint, c_void, CString};
use std::process::Command;

use libloading::Library;

type Comp = *mut c_void;
const OK: c_int = 0;
const DISCARD: c_int = 2;
const TS: f64 = 0.004;

/// The calls the master makes.
struct Api {
    _lib: Library,
    instantiate: unsafe extern "C" fn(
        *const c_char,
        c_int,
        *const c_char,
        *const c_char,
        *const c_void,
        c_int,
        c_int,
    ) -> Comp,
    free: unsafe extern "C" fn(Comp),
    enter_init: unsafe extern "C" fn(Comp) -> c_int,
    exit_init: unsafe extern "C" fn(Comp) -> c_int,
    get_real: unsafe extern "C" fn(Comp, *const c_uint, usize, *mut f64) -> c_int,
    get_integer: unsafe extern "C" fn(Comp, *const c_uint, usize, *mut c_int) -> c_int,
    set_real: unsafe extern "C" fn(Comp, *const c_uint, usize, *const f64) -> c_int,
    set_integer: unsafe extern "C" fn(Comp, *const c_uint, usize, *const c_int) -> c_int,
    do_step: unsafe extern "C" fn(Comp, f64, f64, c_int) -> c_int,
}

fn api() -> Api {
    // SAFETY (test host): the library is this workspace's FMU; the symbols have these
    // signatures (FMI 2.0).
    unsafe {
        let lib = Library::new(common::fmu_library()).unwrap();
        let api = Api {
            instantiate: *lib.get(b"fmi2Instantiate").unwrap(),
            free: *lib.get(b"fmi2FreeInstance").unwrap(),
            enter_init: *lib.get(b"fmi2EnterInitializationMode").unwrap(),
            exit_init: *lib.get(b"fmi2ExitInitializationMode").unwrap(),
            get_real: *lib.get(b"fmi2GetReal").unwrap(),
            get_integer: *lib.get(b"fmi2GetInteger").unwrap(),
            set_real: *lib.get(b"fmi2SetReal").unwrap(),
            set_integer: *lib.get(b"fmi2SetInteger").unwrap(),
            do_step: *lib.get(b"fmi2DoStep").unwrap(),
            _lib: lib,
        };
        api
    }
}

fn vr_of(table: &[zupt_fmu::variables::Variable], name: &str) -> c_uint {
    table.iter().find(|v| v.name == name).unwrap().vr
}

fn instantiate(a: &Api, guid: &str) -> Comp {
    let g = CString::new(guid).unwrap();
    // SAFETY (test host): valid strings; no callbacks (NULL is allowed by this FMU).
    let c = unsafe {
        (a.instantiate)(
            c"chain".as_ptr(),
            1,
            g.as_ptr(),
            c"".as_ptr(),
            std::ptr::null(),
            0,
            0,
        )
    };
    assert!(!c.is_null());
    c
}

/// GaitSim at its defaults and ZuptEstimator as `zupt run --input DIR --variant 4` configures
/// it for a simulated directory (variant 4, the world's gravity): stepped in turn at 250 Hz,
/// the estimator's position after every step is the row of `zupt run`'s trajectory that its
/// `samples` output names, to the bit, and GaitSim's samples are `zupt simulate`'s.
#[test]
fn gaitsim_then_estimator_is_zupt_simulate_then_zupt_run() {
    let scratch = common::temp_dir("chain");
    let dir = scratch.join("walk");
    let zupt = env!("CARGO_BIN_EXE_zupt");
    let st = Command::new(zupt)
        .args([
            "simulate",
            "--scenario",
            "straight",
            "--rate",
            "250",
            "--out",
        ])
        .arg(&dir)
        .status()
        .unwrap();
    assert!(st.success());
    let traj = dir.join("traj.csv");
    let st = Command::new(zupt)
        .args(["run", "--variant", "4", "--input"])
        .arg(&dir)
        .arg("--output")
        .arg(&traj)
        .status()
        .unwrap();
    assert!(st.success());
    let rows: Vec<Vec<f64>> = std::fs::read_to_string(&traj)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    let imu: Vec<Vec<f64>> = std::fs::read_to_string(dir.join("imu.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();

    let a = api();
    let gt = zupt_fmu::gaitsim::variables();
    let et = zupt_fmu::table();
    let names = ["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"];
    let g_out: Vec<c_uint> = names.iter().map(|n| vr_of(&gt, n)).collect();
    let e_in: Vec<c_uint> = names.iter().map(|n| vr_of(et, n)).collect();
    let e_pos: Vec<c_uint> = ["pos_n", "pos_e", "pos_d"]
        .iter()
        .map(|n| vr_of(et, n))
        .collect();
    let e_samples = vr_of(et, "samples");
    let g = instantiate(&a, zupt_fmu::gaitsim::GUID);
    let e = instantiate(&a, zupt_fmu::GUID);
    // SAFETY (test host): live instances from this library, buffers of the lengths passed.
    unsafe {
        assert_eq!((a.enter_init)(g), OK);
        assert_eq!((a.exit_init)(g), OK);
        assert_eq!((a.enter_init)(e), OK);
        let (v4, grav) = (4, zupt_gait_sim::gait::GRAVITY);
        assert_eq!((a.set_integer)(e, &vr_of(et, "variant"), 1, &v4), OK);
        assert_eq!((a.set_real)(e, &vr_of(et, "gravity"), 1, &grav), OK);
        assert_eq!((a.exit_init)(e), OK);
        let (mut compared, mut k) = (0usize, 0usize);
        loop {
            let mut u = [0.0; 6];
            assert_eq!((a.get_real)(g, g_out.as_ptr(), 6, u.as_mut_ptr()), OK);
            for (j, x) in u.iter().enumerate() {
                assert_eq!(x.to_bits(), imu[k][1 + j].to_bits(), "sample {k}");
            }
            assert_eq!((a.set_real)(e, e_in.as_ptr(), 6, u.as_ptr()), OK);
            let t = k as f64 * TS;
            assert_eq!((a.do_step)(e, t, TS, 1), OK, "estimator step {k}");
            let mut n = 0;
            assert_eq!((a.get_integer)(e, &e_samples, 1, &mut n), OK);
            if n > 0 {
                let mut p = [0.0; 3];
                assert_eq!((a.get_real)(e, e_pos.as_ptr(), 3, p.as_mut_ptr()), OK);
                let want = &rows[n as usize - 1];
                for j in 0..3 {
                    assert_eq!(p[j].to_bits(), want[1 + j].to_bits(), "output {n}");
                }
                compared += 1;
            }
            match (a.do_step)(g, t, TS, 1) {
                OK => k += 1,
                DISCARD => break,
                s => panic!("GaitSim doStep status {s}"),
            }
        }
        assert_eq!(k + 1, imu.len(), "every sample came through");
        assert!(compared > imu.len() - 30, "{compared} of {}", imu.len());
        (a.free)(g);
        (a.free)(e);
    }
}
