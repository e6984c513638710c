//! What a host may do wrong or oddly: calls in the wrong state, NaN and out-of-range values,
//! NULL callbacks, random call sequences, corrupted serialized states, logging, and GaitSim's
//! clipping warning.

use super::*;

fn log_count(env: usize) -> usize {
    LOGS.lock()
        .unwrap()
        .iter()
        .filter(|(e, s, _)| *e == env && *s >= DISCARD)
        .count()
}

/// Every call in a wrong state returns fmi2Error with a log line and leaves the instance usable.
#[test]
fn wrong_state_calls_are_refused_and_logged() {
    let a = api();
    let s = walk();
    let env = 6;
    let f = Fmu::new(env);
    let r = vr("pos_n");
    let mut x = 0.0;
    let mut calls = 0;
    let mut expect_err = |code: c_int| {
        calls += 1;
        assert_eq!(code, ERROR, "call {calls}");
        assert_eq!(log_count(env), calls, "no log line for call {calls}");
    };
    unsafe {
        expect_err((a.fmi2DoStep)(f.c, 0.0, 0.004, 0));
        expect_err((a.fmi2ExitInitializationMode)(f.c));
        expect_err((a.fmi2GetReal)(f.c, &r, 1, &mut x));
        expect_err((a.fmi2Terminate)(f.c));
        assert_eq!((a.fmi2EnterInitializationMode)(f.c), OK);
        expect_err((a.fmi2EnterInitializationMode)(f.c));
        expect_err((a.fmi2SetupExperiment)(f.c, 0, 0.0, 0.0, 0, 0.0));
        expect_err((a.fmi2DoStep)(f.c, 0.0, 0.004, 0));
        assert_eq!((a.fmi2ExitInitializationMode)(f.c), OK);
        expect_err((a.fmi2EnterInitializationMode)(f.c));
        expect_err(f.set_int("variant", 2));
        expect_err(f.set_real("sample_period", 0.001));
        expect_err((a.fmi2CancelStep)(f.c));
        expect_err((a.fmi2GetDirectionalDerivative)(
            f.c, &r, 1, &r, 1, &x, &mut x,
        ));
        expect_err((a.fmi2SetRealInputDerivatives)(f.c, &r, 1, &1, &x));
        expect_err((a.fmi2GetRealOutputDerivatives)(f.c, &r, 1, &1, &mut x));
        expect_err((a.fmi2EnterEventMode)(f.c));
        expect_err((a.fmi2SetTime)(f.c, 1.0));
        let mut p: *const c_char = std::ptr::null();
        expect_err((a.fmi2GetString)(f.c, &r, 1, &mut p));
        expect_err((a.fmi2GetReal)(f.c, &9999, 1, &mut x));
        expect_err((a.fmi2GetReal)(f.c, &r, 1, std::ptr::null_mut()));
        // a step of the wrong size
        expect_err((a.fmi2DoStep)(f.c, 0.0, 0.01, 0));
    }
    let want = reference(zupt_core::config::DEFAULT_VARIANT, &s[..300]);
    for (k, smp) in s[..300].iter().enumerate() {
        assert_eq!(f.step(k, smp), OK);
        assert_eq!((bits(&f.outputs().0), f.outputs().1), want[k]);
    }
}

/// Non-finite inputs are discarded (filter unchanged); out-of-range parameters are refused when
/// set or at fmi2ExitInitializationMode.
#[test]
fn nan_and_out_of_range() {
    let a = api();
    let s = walk();
    let env = 7;
    let f = Fmu::new(env);
    unsafe {
        assert_eq!((a.fmi2EnterInitializationMode)(f.c), OK);
    }
    assert_eq!(f.set_int("variant", 9), ERROR);
    assert_eq!(f.set_int("variant", 0), ERROR);
    assert_eq!(f.set_real("sample_period", -0.004), ERROR);
    assert_eq!(f.set_real("sample_period", f64::NAN), ERROR);
    assert_eq!(f.set_real("gravity", f64::INFINITY), ERROR);
    assert_eq!(f.set_int("detector", 7), ERROR);
    assert_eq!(f.set_int("detector_window", 0), ERROR);
    // a legal Integer that would ask for gigabytes is refused when set, not aborted on later
    assert_eq!(f.set_int("alignment_samples", c_int::MAX), ERROR);
    // a combination only the whole configuration can refuse: ZARU without bias states is not
    // reachable from the variants, but a zero ZUPT σ is refused when set
    assert_eq!(f.set_real("zupt_sigma", 0.0), ERROR);
    assert_eq!(f.set_int("variant", 4), OK);
    unsafe { assert_eq!((a.fmi2ExitInitializationMode)(f.c), OK) };
    let want = reference(4, &s[..400]);
    for (k, smp) in s[..400].iter().enumerate() {
        if k == 200 {
            let mut bad = *smp;
            bad.gyro_rad_s.y = f64::NAN;
            let before = f.outputs();
            assert_eq!(f.step(k, &bad), DISCARD);
            let after = f.outputs();
            assert_eq!(bits(&before.0), bits(&after.0));
            // The slave asks to terminate: a host that retried the same input would loop.
            let mut term = 0;
            unsafe { assert_eq!((a.fmi2GetBooleanStatus)(f.c, 3, &mut term), OK) };
            assert_eq!(term, 1);
            let mut inf = *smp;
            inf.acc_m_s2.x = f64::INFINITY;
            assert_eq!(f.step(k, &inf), DISCARD);
        }
        assert_eq!(f.step(k, smp), OK, "step {k}");
        assert_eq!((bits(&f.outputs().0), f.outputs().1), want[k]);
    }
    // a non-increasing time is discarded too
    assert_eq!(f.step(10, &s[0]), DISCARD);
    assert!(LOGS
        .lock()
        .unwrap()
        .iter()
        .any(|(e, st, m)| *e == env && *st == DISCARD && m.contains("not finite")));
}

#[test]
fn null_logger_component_and_odd_resource_locations() {
    let a = api();
    for res in [c"file:/", c"file:///", c""] {
        let f = Fmu::with(8, res, false);
        f.setup(1);
        assert_eq!(f.step(0, &walk()[0]), OK);
        assert_eq!(f.set_int("variant", 99), ERROR); // logged to a NULL logger: nothing happens
    }
    let guid = CString::new(zupt_fmu::GUID).unwrap();
    unsafe {
        let c = (a.fmi2Instantiate)(
            std::ptr::null(),
            1,
            guid.as_ptr(),
            std::ptr::null(),
            std::ptr::null(),
            0,
            1,
        );
        assert!(!c.is_null());
        assert_eq!((a.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0), OK);
        (a.fmi2FreeInstance)(c);
        let cb = Callbacks {
            logger: Some(logger),
            alloc: None,
            free: None,
            step_finished: None,
            env: 9 as *mut c_void,
        };
        assert!(
            (a.fmi2Instantiate)(c"x".as_ptr(), 0, guid.as_ptr(), std::ptr::null(), &cb, 0, 0)
                .is_null(),
            "Model Exchange refused"
        );
        assert!(
            (a.fmi2Instantiate)(
                c"x".as_ptr(),
                1,
                c"{wrong}".as_ptr(),
                std::ptr::null(),
                &cb,
                0,
                0
            )
            .is_null(),
            "GUID checked"
        );
        let null: Comp = std::ptr::null_mut();
        let mut x = 0.0;
        assert_eq!((a.fmi2DoStep)(null, 0.0, 0.004, 0), ERROR);
        assert_eq!((a.fmi2GetReal)(null, &0, 1, &mut x), ERROR);
        assert_eq!((a.fmi2Reset)(null), ERROR);
        (a.fmi2FreeInstance)(null);
        let f = Fmu::new(9);
        let cats = [c"logCalls".as_ptr()];
        assert_eq!((a.fmi2SetDebugLogging)(f.c, 1, 1, cats.as_ptr()), OK);
        let bad = [c"nonsense".as_ptr()];
        assert_eq!((a.fmi2SetDebugLogging)(f.c, 1, 1, bad.as_ptr()), ERROR);
        assert_eq!((a.fmi2SetDebugLogging)(f.c, 1, 1, std::ptr::null()), ERROR);
    }
}

/// A seeded, bounded fuzz: random calls with random values (NaN, ±inf, huge, NULL arrays) in
/// random order must never crash the process; afterwards a reset instance works normally.
#[test]
fn fuzz_random_call_sequences() {
    let a = api();
    let s = walk();
    let mut rng = rand::rngs::StdRng::seed_from_u64(20261213);
    let nvars = zupt_fmu::table().len() as c_uint;
    let weird = [
        0.0,
        -1.0,
        1e308,
        -1e308,
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        0.004,
        9.81,
        1e-300,
        4.0,
    ];
    for round in 0..20 {
        let f = Fmu::new(10);
        let mut states: Vec<*mut c_void> = Vec::new();
        let mut t = 0.0;
        for _ in 0..400 {
            let r: c_uint = if rng.random_bool(0.9) {
                rng.random_range(0..nvars)
            } else {
                rng.random_range(0..1000)
            };
            let v = if rng.random_bool(0.5) {
                weird[rng.random_range(0..weird.len())]
            } else {
                rng.random_range(-20.0..20.0)
            };
            let i: c_int = rng.random_range(-3..12);
            unsafe {
                match rng.random_range(0..17) {
                    0 => {
                        let _ = (a.fmi2SetupExperiment)(
                            f.c,
                            rng.random_range(0..2),
                            v,
                            v,
                            rng.random_range(0..2),
                            v,
                        );
                    }
                    1 => {
                        let _ = (a.fmi2EnterInitializationMode)(f.c);
                    }
                    2 => {
                        let _ = (a.fmi2ExitInitializationMode)(f.c);
                    }
                    3..=5 => {
                        let smp = &s[rng.random_range(0..s.len())];
                        let h = if rng.random_bool(0.9) { 0.004 } else { v };
                        let _ = f.step(0, smp);
                        let _ = (a.fmi2DoStep)(f.c, t, h, 0);
                        t += 0.004;
                    }
                    6 => {
                        let _ = (a.fmi2SetReal)(f.c, &r, 1, &v);
                    }
                    7 => {
                        let _ = (a.fmi2SetInteger)(f.c, &r, 1, &i);
                    }
                    8 => {
                        let _ = (a.fmi2SetBoolean)(f.c, &r, 1, &i);
                    }
                    9 => {
                        let mut x = 0.0;
                        let mut n = 0;
                        let _ = (a.fmi2GetReal)(f.c, &r, 1, &mut x);
                        let _ = (a.fmi2GetInteger)(f.c, &r, 1, &mut n);
                        let _ = (a.fmi2GetBoolean)(f.c, &r, 1, &mut n);
                        let _ = (a.fmi2GetReal)(f.c, &r, 3, std::ptr::null_mut());
                    }
                    10 => {
                        let _ = (a.fmi2Terminate)(f.c);
                    }
                    11 => {
                        let _ = (a.fmi2Reset)(f.c);
                    }
                    12 => {
                        let mut st = std::ptr::null_mut();
                        if (a.fmi2GetFMUstate)(f.c, &mut st) == OK {
                            states.push(st);
                        }
                    }
                    13 => {
                        if let Some(&st) = states.last() {
                            let _ = (a.fmi2SetFMUstate)(f.c, st);
                        }
                    }
                    14 => {
                        if let Some(&st) = states.first() {
                            let mut n = 0usize;
                            if (a.fmi2SerializedFMUstateSize)(f.c, st, &mut n) == OK {
                                let mut b = vec![0 as c_char; n];
                                let _ = (a.fmi2SerializeFMUstate)(f.c, st, b.as_mut_ptr(), n);
                                let k = rng.random_range(0..n);
                                if rng.random_bool(0.5) {
                                    b[k] = rng.random::<u8>() as c_char;
                                }
                                let mut out = std::ptr::null_mut();
                                let cut = rng.random_range(0..=n);
                                if (a.fmi2DeSerializeFMUstate)(f.c, b.as_ptr(), cut, &mut out) == OK
                                {
                                    let _ = (a.fmi2SetFMUstate)(f.c, out);
                                    let _ = (a.fmi2FreeFMUstate)(f.c, &mut out);
                                }
                            }
                        }
                    }
                    15 => {
                        let mut st: c_int = 0;
                        let mut x = 0.0;
                        let _ = (a.fmi2GetStatus)(f.c, i, &mut st);
                        let _ = (a.fmi2GetRealStatus)(f.c, i, &mut x);
                        let _ = (a.fmi2GetIntegerStatus)(f.c, i, &mut st);
                        let _ = (a.fmi2CancelStep)(f.c);
                    }
                    _ => {
                        let mut p = std::ptr::null();
                        let _ = (a.fmi2GetString)(f.c, &r, 1, &mut p);
                        let _ = (a.fmi2SetString)(f.c, &r, 0, std::ptr::null());
                        let mut st: *const c_char = std::ptr::null();
                        let _ = (a.fmi2GetStringStatus)(f.c, i, &mut st);
                    }
                }
            }
        }
        unsafe {
            for mut st in states {
                assert_eq!((a.fmi2FreeFMUstate)(f.c, &mut st), OK);
            }
            assert_eq!((a.fmi2Reset)(f.c), OK, "round {round}");
        }
        f.setup(2);
        let want = reference(2, &s[..100]);
        for (k, smp) in s[..100].iter().enumerate() {
            assert_eq!(f.step(k, smp), OK);
            assert_eq!((bits(&f.outputs().0), f.outputs().1), want[k]);
        }
    }
}

/// Serialise a state of `f` (the FMU's own bytes).
fn serialized(f: &Fmu) -> Vec<c_char> {
    let a = api();
    let mut st: *mut c_void = std::ptr::null_mut();
    let mut size = 0usize;
    // SAFETY (test host): a live instance and buffers of the sizes the FMU asks for.
    unsafe {
        assert_eq!((a.fmi2GetFMUstate)(f.c, &mut st), OK);
        assert_eq!((a.fmi2SerializedFMUstateSize)(f.c, st, &mut size), OK);
        let mut buf = vec![0 as c_char; size];
        assert_eq!(
            (a.fmi2SerializeFMUstate)(f.c, st, buf.as_mut_ptr(), size),
            OK
        );
        assert_eq!((a.fmi2FreeFMUstate)(f.c, &mut st), OK);
        buf
    }
}

/// A serialised state carries a version, a length and a checksum: a Gauss-Markov τ of INF
/// (a random walk, as the FMU's own message suggests) round-trips exactly and continues
/// bit-identically, and every single flipped bit of the buffer is refused with fmi2Error (the
/// instance stays usable).
#[test]
fn serialized_state_keeps_inf_and_refuses_flipped_bits() {
    let s = walk();
    let a = api();
    let f = Fmu::new(11);
    unsafe {
        assert_eq!((a.fmi2SetupExperiment)(f.c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!((a.fmi2EnterInitializationMode)(f.c), OK);
        assert_eq!(f.set_int("variant", 6), OK);
        assert_eq!(f.set_real("gm_tau_gyro_z", f64::INFINITY), OK);
        assert_eq!((a.fmi2ExitInitializationMode)(f.c), OK);
    }
    for (k, smp) in s[..600].iter().enumerate() {
        assert_eq!(f.step(k, smp), OK);
    }
    let buf = serialized(&f);
    let g = Fmu::new(11);
    let restore = |g: &Fmu, b: &[c_char]| -> c_int {
        let mut st: *mut c_void = std::ptr::null_mut();
        // SAFETY (test host): `b` is a live buffer of its length.
        unsafe {
            let r = (a.fmi2DeSerializeFMUstate)(g.c, b.as_ptr(), b.len(), &mut st);
            if r == OK {
                assert_eq!((a.fmi2SetFMUstate)(g.c, st), OK);
                assert_eq!((a.fmi2FreeFMUstate)(g.c, &mut st), OK);
            } else {
                assert!(st.is_null());
            }
            r
        }
    };
    assert_eq!(restore(&g, &buf), OK);
    let mut x = 0.0;
    let r = vr("gm_tau_gyro_z");
    unsafe { assert_eq!((a.fmi2GetReal)(g.c, &r, 1, &mut x), OK) };
    assert_eq!(x, f64::INFINITY);
    for k in 600..900 {
        assert_eq!(f.step(k, &s[k]), OK);
        assert_eq!(g.step(k, &s[k]), OK);
        assert_eq!(bits(&f.outputs().0), bits(&g.outputs().0));
    }
    let h = Fmu::new(11);
    h.setup(1);
    // Every bit of the frame's head and checksum, and 3,000 seeded random bits of the rest.
    let mut rng = rand::rngs::StdRng::seed_from_u64(20261215);
    let n = buf.len();
    let positions: Vec<usize> = (0..20 * 8)
        .chain((n - 4) * 8..n * 8)
        .chain((0..3000).map(|_| rng.random_range(0..n * 8)))
        .collect();
    let mut accepted = Vec::new();
    for p in positions {
        let mut b = buf.clone();
        b[p / 8] ^= (1u8 << (p % 8)) as c_char;
        if restore(&h, &b) == OK {
            accepted.push(p);
        }
    }
    assert!(
        accepted.is_empty(),
        "flipped bits accepted: {accepted:?} of {n} bytes"
    );
    assert_eq!(restore(&h, &buf[..buf.len() - 1]), ERROR);
    assert_eq!(h.step(0, &s[0]), OK);
}

/// With debug logging on for `logCalls`, every call is logged with its status; with it off,
/// or on for another category only, successful calls are not.
#[test]
fn log_calls_logs_every_call() {
    let a = api();
    let s = walk();
    let env = 12;
    let f = Fmu::new(env);
    let count = |needle: &str| {
        LOGS.lock()
            .unwrap()
            .iter()
            .filter(|(e, _, m)| *e == env && m.contains(needle))
            .count()
    };
    f.setup(1);
    assert_eq!(f.step(0, &s[0]), OK);
    assert_eq!(count("fmi2DoStep"), 0, "logging off");
    let cats = [c"logCalls".as_ptr()];
    unsafe { assert_eq!((a.fmi2SetDebugLogging)(f.c, 1, 1, cats.as_ptr()), OK) };
    assert_eq!(f.step(1, &s[1]), OK);
    assert!(count("fmi2DoStep -> Ok") >= 1, "{:?}", LOGS.lock().unwrap());
    assert!(count("fmi2SetReal -> Ok") >= 1);
    let other = [c"logStatusError".as_ptr()];
    unsafe { assert_eq!((a.fmi2SetDebugLogging)(f.c, 1, 1, other.as_ptr()), OK) };
    let before = count("fmi2DoStep");
    assert_eq!(f.step(2, &s[2]), OK);
    assert_eq!(count("fmi2DoStep"), before, "logCalls not enabled");
}

/// GaitSim through the C ABI: a walk that drives the sensor past its range (a run at 3 m/s,
/// the bmi085's ±500 °/s gyro) gets one fmi2Warning log line naming the sample and the fix,
/// with debug logging off, while every step returns fmi2OK until the walk ends.
#[test]
fn gaitsim_logs_a_clipping_sensor_once() {
    let env = 0x6a17;
    let f = Fmu::of_model(zupt_fmu::gaitsim::GUID, env, c"file:///tmp/", true);
    let a = api();
    let vr = |n: &str| {
        zupt_fmu::gaitsim::variables()
            .iter()
            .find(|v| v.name == n)
            .unwrap_or_else(|| panic!("{n}"))
            .vr
    };
    // SAFETY (test host): a live instance; value references and values as the model
    // description declares them.
    unsafe {
        let c = f.c;
        let ints = [(vr("strides"), 3), (vr("gait"), 2), (vr("imu"), 2)];
        for (r, v) in ints {
            assert_eq!((a.fmi2SetInteger)(c, &r, 1, &v), OK);
        }
        assert_eq!((a.fmi2SetReal)(c, &vr("speed"), 1, &3.0), OK);
        assert_eq!((a.fmi2SetupExperiment)(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!((a.fmi2EnterInitializationMode)(c), OK);
        assert_eq!((a.fmi2ExitInitializationMode)(c), OK);
        let mut k = 0;
        let last = loop {
            let s = (a.fmi2DoStep)(c, k as f64 * 0.004, 0.004, 1);
            if s != OK {
                break s;
            }
            k += 1;
        };
        assert_eq!(last, DISCARD, "the walk's end after {k} steps");
    }
    drop(f);
    let logs: Vec<(c_int, String)> = LOGS
        .lock()
        .unwrap()
        .iter()
        .filter(|l| l.0 == env)
        .map(|l| (l.1, l.2.clone()))
        .collect();
    let warnings: Vec<_> = logs.iter().filter(|l| l.0 == 1).collect();
    assert_eq!(warnings.len(), 1, "{logs:?}");
    let w = &warnings[0].1;
    assert!(
        w.starts_with("fmi2DoStep(t = ")
            && w.contains("bmi085: sample ")
            && w.contains("gyro_range"),
        "{w}"
    );
}
