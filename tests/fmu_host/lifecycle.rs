//! The life of an instance: versions, the lifecycle against the library bit for bit, several
//! instances and threads, FMU states and reset.

use super::*;

#[test]
fn version_platform_and_symbols() {
    let a = api();
    unsafe {
        assert_eq!(
            CStr::from_ptr((a.fmi2GetVersion)()).to_str().unwrap(),
            "2.0"
        );
        assert_eq!(
            CStr::from_ptr((a.fmi2GetTypesPlatform)()).to_str().unwrap(),
            "default"
        );
    }
}

/// The whole life cycle; the outputs after every step are bit for bit the library's.
#[test]
fn lifecycle_equals_library_bit_for_bit() {
    let s = walk();
    for variant in [1u8, 4] {
        let f = Fmu::new(1);
        f.setup(variant as i32);
        let want = reference(variant, &s);
        for (k, smp) in s.iter().enumerate() {
            assert_eq!(f.step(k, smp), OK);
            let (v, n, _) = f.outputs();
            assert_eq!((bits(&v), n), want[k], "variant {variant}, step {k}");
        }
        unsafe {
            let mut t = 0.0;
            assert_eq!((api().fmi2GetRealStatus)(f.c, 2, &mut t), OK);
            assert!((t - 3000.0 * 0.004).abs() < 1e-9);
            assert_eq!((api().fmi2Terminate)(f.c), OK);
            let mut term = 0;
            assert_eq!((api().fmi2GetBooleanStatus)(f.c, 3, &mut term), OK);
            assert_eq!(term, 1);
        }
    }
}

/// The `zaru_gate` parameter runs the library's gated ZARU (`Config::zaru_gate`) bit for bit;
/// 0 is the ungated variant, and a negative limit is refused.
#[test]
fn the_zaru_gate_parameter_gates_as_the_library_does() {
    let s = &walk()[..1500];
    let mut cfg = Config::variant(5).unwrap();
    cfg.zaru_gate = zupt_core::config::ZaruGate::Nis(14.16);
    let gated = reference_with(&cfg, s);
    assert_ne!(gated, reference(5, s), "the gate changes this walk");
    let a = api();
    for (gate, want) in [(14.16, gated), (0.0, reference(5, s))] {
        let f = Fmu::new(1);
        f.setup_with(5, &[("zaru_gate", gate)]);
        for (k, smp) in s.iter().enumerate() {
            assert_eq!(f.step(k, smp), OK);
            let (v, n, _) = f.outputs();
            assert_eq!((bits(&v), n), want[k], "gate {gate}, step {k}");
        }
    }
    let f = Fmu::new(1);
    unsafe {
        assert_eq!((a.fmi2SetupExperiment)(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!((a.fmi2EnterInitializationMode)(f.c), OK);
        assert_eq!(f.set_real("zaru_gate", -1.0), ERROR);
    }
}

#[test]
fn two_interleaved_instances_equal_separate_runs() {
    let s = walk();
    let (a, b) = (Fmu::new(2), Fmu::new(2));
    a.setup(4);
    b.setup(1);
    let (ra, rb) = (reference(4, &s), reference(1, &s));
    for (k, smp) in s.iter().enumerate() {
        assert_eq!(a.step(k, smp), OK);
        assert_eq!(b.step(k, smp), OK);
        let ((va, na, _), (vb, nb, _)) = (a.outputs(), b.outputs());
        assert_eq!((bits(&va), na), ra[k]);
        assert_eq!((bits(&vb), nb), rb[k]);
    }
}

#[test]
fn sixteen_instances_on_eight_threads_equal_serial_runs() {
    let s = walk();
    let s = &s[..1500];
    let refs: Vec<_> = (1..=7u8).map(|v| reference(v, s)).collect();
    std::thread::scope(|sc| {
        for t in 0..8 {
            let refs = &refs;
            sc.spawn(move || {
                for j in 0..2 {
                    let variant = ((t * 2 + j) % 7 + 1) as u8;
                    let f = Fmu::new(3);
                    f.setup(variant as i32);
                    for (k, smp) in s.iter().enumerate() {
                        assert_eq!(f.step(k, smp), OK);
                    }
                    let (v, n, _) = f.outputs();
                    assert_eq!(
                        (bits(&v), n),
                        refs[variant as usize - 1][s.len() - 1],
                        "thread {t} variant {variant}"
                    );
                }
            });
        }
    });
}

/// Get/set and serialize/deserialize of the FMU state give a bit-identical continuation.
#[test]
fn fmu_state_roundtrips_continue_bit_identically() {
    let s = walk();
    let a = api();
    let f = Fmu::new(4);
    f.setup(5);
    for (k, smp) in s[..1000].iter().enumerate() {
        f.step(k, smp);
    }
    let mut st: *mut c_void = std::ptr::null_mut();
    unsafe { assert_eq!((a.fmi2GetFMUstate)(f.c, &mut st), OK) };
    let run_on = |f: &Fmu| -> Vec<Vec<u64>> {
        (1000..2000)
            .map(|k| {
                assert_eq!(f.step(k, &s[k]), OK);
                bits(&f.outputs().0)
            })
            .collect()
    };
    let first = run_on(&f);
    unsafe { assert_eq!((a.fmi2SetFMUstate)(f.c, st), OK) };
    assert_eq!(run_on(&f), first);
    // serialise, deserialise into a fresh instance, continue
    let mut size = 0usize;
    let mut buf;
    unsafe {
        assert_eq!((a.fmi2SerializedFMUstateSize)(f.c, st, &mut size), OK);
        buf = vec![0 as c_char; size];
        assert_eq!(
            (a.fmi2SerializeFMUstate)(f.c, st, buf.as_mut_ptr(), size),
            OK
        );
        assert_eq!(
            (a.fmi2SerializeFMUstate)(f.c, st, buf.as_mut_ptr(), size - 1),
            ERROR
        );
        assert_eq!((a.fmi2FreeFMUstate)(f.c, &mut st), OK);
        assert!(st.is_null());
    }
    let g = Fmu::new(4);
    let mut st2: *mut c_void = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            (a.fmi2DeSerializeFMUstate)(g.c, buf.as_ptr(), size, &mut st2),
            OK
        );
        assert_eq!((a.fmi2SetFMUstate)(g.c, st2), OK);
        assert_eq!((a.fmi2FreeFMUstate)(g.c, &mut st2), OK);
    }
    assert_eq!(run_on(&g), first);
    // corrupt bytes are refused, the instance stays usable
    let mut bad = buf.clone();
    bad[20] = b'#' as c_char;
    let mut st3: *mut c_void = std::ptr::null_mut();
    unsafe {
        assert_eq!(
            (a.fmi2DeSerializeFMUstate)(g.c, bad.as_ptr(), size, &mut st3),
            ERROR
        )
    };
    assert!(st3.is_null());
    assert_eq!(g.step(2000, &s[2000]), OK);
}

#[test]
fn reset_equals_fresh() {
    let s = walk();
    let f = Fmu::new(5);
    f.setup(3);
    for (k, smp) in s[..500].iter().enumerate() {
        f.step(k, smp);
    }
    unsafe { assert_eq!((api().fmi2Reset)(f.c), OK) };
    f.setup(4);
    let want = reference(4, &s[..800]);
    for (k, smp) in s[..800].iter().enumerate() {
        assert_eq!(f.step(k, smp), OK);
        let (v, n, _) = f.outputs();
        assert_eq!((bits(&v), n), want[k]);
    }
}
