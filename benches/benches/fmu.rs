//! `fmi2SetReal` + `fmi2DoStep` through the C ABI of the built FMU library against a direct
//! `Navigator::push` of the same samples (variant 4, the OpenShoe walk).

#![allow(missing_docs, non_snake_case)]

use std::ffi::{c_char, c_int, c_uint, c_void, CString};
use std::hint::black_box;
use std::path::PathBuf;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use libloading::Library;
use zupt_core::io::{self, Format};
use zupt_core::{Config, Navigator};

type Comp = *mut c_void;

#[repr(C)]
struct Callbacks {
    logger: *const c_void,
    alloc: *const c_void,
    free: *const c_void,
    step_finished: *const c_void,
    env: *mut c_void,
}

const N: usize = 2000;

fn so() -> PathBuf {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    // The library as the FMUs ship it (`cargo xtask native-lib` prints its path).
    let out = std::process::Command::new(env!("CARGO"))
        .args(["xtask", "native-lib"])
        .current_dir(&root)
        .stderr(std::process::Stdio::inherit())
        .output()
        .unwrap();
    assert!(out.status.success());
    PathBuf::from(String::from_utf8(out.stdout).unwrap().trim())
}

fn bench(c: &mut Criterion) {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../shared/data/openshoe-100521-44/data_inert.txt");
    let samples: Vec<_> = io::read(&p, Format::Openshoe)
        .unwrap()
        .samples
        .into_iter()
        .take(N + 100)
        .collect();
    let cfg = Config::variant(4).unwrap();
    // Warm both past the alignment so that every measured sample runs the filter.
    let mut nav0 = Navigator::new(&cfg).unwrap();
    for (k, s) in samples[..100].iter().enumerate() {
        let mut s = *s;
        s.t_s = k as f64 * 0.004;
        nav0.push(s, None, |_| {}).unwrap();
    }
    let mut g = c.benchmark_group("fmu_vs_direct");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("direct_navigator_push", |b| {
        b.iter_batched_ref(
            || nav0.clone(),
            |nav| {
                for k in 100..100 + N {
                    let mut s = samples[k];
                    s.t_s = k as f64 * 0.004;
                    nav.push(black_box(s), None, |o| {
                        black_box(o);
                    })
                    .unwrap();
                }
            },
            BatchSize::SmallInput,
        )
    });

    // SAFETY (benchmark host): our own library, symbols as in fmi2Functions.h.
    let lib = unsafe { Library::new(so()).unwrap() };
    unsafe {
        let inst: libloading::Symbol<
            unsafe extern "C" fn(
                *const c_char,
                c_int,
                *const c_char,
                *const c_char,
                *const Callbacks,
                c_int,
                c_int,
            ) -> Comp,
        > = lib.get(b"fmi2Instantiate\0").unwrap();
        let simple: libloading::Symbol<unsafe extern "C" fn(Comp) -> c_int> =
            lib.get(b"fmi2EnterInitializationMode\0").unwrap();
        let exit: libloading::Symbol<unsafe extern "C" fn(Comp) -> c_int> =
            lib.get(b"fmi2ExitInitializationMode\0").unwrap();
        let set_int: libloading::Symbol<
            unsafe extern "C" fn(Comp, *const c_uint, usize, *const c_int) -> c_int,
        > = lib.get(b"fmi2SetInteger\0").unwrap();
        let set_real: libloading::Symbol<
            unsafe extern "C" fn(Comp, *const c_uint, usize, *const f64) -> c_int,
        > = lib.get(b"fmi2SetReal\0").unwrap();
        let get_real: libloading::Symbol<
            unsafe extern "C" fn(Comp, *const c_uint, usize, *mut f64) -> c_int,
        > = lib.get(b"fmi2GetReal\0").unwrap();
        let do_step: libloading::Symbol<unsafe extern "C" fn(Comp, f64, f64, c_int) -> c_int> =
            lib.get(b"fmi2DoStep\0").unwrap();
        let get_state: libloading::Symbol<unsafe extern "C" fn(Comp, *mut *mut c_void) -> c_int> =
            lib.get(b"fmi2GetFMUstate\0").unwrap();
        let set_state: libloading::Symbol<unsafe extern "C" fn(Comp, *mut c_void) -> c_int> =
            lib.get(b"fmi2SetFMUstate\0").unwrap();
        let cb = Callbacks {
            logger: std::ptr::null(),
            alloc: std::ptr::null(),
            free: std::ptr::null(),
            step_finished: std::ptr::null(),
            env: std::ptr::null_mut(),
        };
        let guid = CString::new(zupt_fmu::GUID).unwrap();
        let comp = inst(
            c"bench".as_ptr(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            &cb,
            0,
            0,
        );
        let vr = |n: &str| zupt_fmu::table().iter().find(|v| v.name == n).unwrap().vr;
        assert_eq!(simple(comp), 0);
        assert_eq!(set_int(comp, &vr("variant"), 1, &4), 0);
        assert_eq!(exit(comp), 0);
        let ins: Vec<c_uint> = ["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"]
            .iter()
            .map(|n| vr(n))
            .collect();
        let outs: Vec<c_uint> = zupt_fmu::table()
            .iter()
            .filter(|v| {
                v.causality == zupt_fmu::variables::Causality::Output
                    && v.ty == zupt_fmu::variables::VarType::Real
            })
            .map(|v| v.vr)
            .collect();
        let put = |k: usize| {
            let s = &samples[k];
            let v = [
                s.acc_m_s2.x,
                s.acc_m_s2.y,
                s.acc_m_s2.z,
                s.gyro_rad_s.x,
                s.gyro_rad_s.y,
                s.gyro_rad_s.z,
            ];
            set_real(comp, ins.as_ptr(), 6, v.as_ptr());
        };
        for k in 0..100 {
            put(k);
            assert_eq!(do_step(comp, k as f64 * 0.004, 0.004, 0), 0);
        }
        let mut st: *mut c_void = std::ptr::null_mut();
        assert_eq!(get_state(comp, &mut st), 0);
        g.bench_function("fmi2SetReal_fmi2DoStep", |b| {
            b.iter_batched(
                || assert_eq!(set_state(comp, st), 0),
                |_| {
                    for k in 100..100 + N {
                        put(k);
                        black_box(do_step(comp, k as f64 * 0.004, 0.004, 0));
                    }
                },
                BatchSize::PerIteration,
            )
        });
        let mut out = vec![0.0; outs.len()];
        g.bench_function("fmi2SetReal_fmi2DoStep_fmi2GetReal", |b| {
            b.iter_batched(
                || assert_eq!(set_state(comp, st), 0),
                |_| {
                    for k in 100..100 + N {
                        put(k);
                        black_box(do_step(comp, k as f64 * 0.004, 0.004, 0));
                        get_real(comp, outs.as_ptr(), outs.len(), out.as_mut_ptr());
                    }
                },
                BatchSize::PerIteration,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
