//! GaitSim's tests: the table, the ranges, the error parameters, restored states.

use super::*;
use crate::instance::CoSimModel;

/// The checked-in `modelDescription/GaitSim.xml` is the one the table generates.
#[test]
fn checked_in_model_description_is_current() {
    let p = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../modelDescription/GaitSim.xml"
    );
    let on_disk = std::fs::read_to_string(p).expect("modelDescription/GaitSim.xml");
    assert!(
        on_disk == model_description_xml(),
        "{p} is stale: run `cargo xtask model-description`"
    );
}

/// Value references are the row indices; every parameter reads back its start value and
/// refuses an out-of-range value, and no parameter can be set once running.
#[test]
fn table_matches_the_model_and_ranges_are_checked() {
    let mut m = GaitModel::default();
    for (i, v) in variables().iter().enumerate() {
        assert_eq!(v.vr as usize, i);
        if v.causality != Causality::Parameter {
            continue;
        }
        let start = v.start.clone().unwrap();
        match v.ty {
            VarType::Real => {
                let got = m.get_real(v.vr).unwrap();
                assert_eq!(crate::variables::real(got), start, "{}", v.name);
                assert!(m.set_real(v.vr, f64::NAN, Phase::Configuring).is_err());
                assert!(m.set_real(v.vr, got, Phase::Running).is_err());
            }
            _ => {
                let got = m.get_integer(v.vr).unwrap();
                assert_eq!(got.to_string(), start, "{}", v.name);
                assert!(m.set_integer(v.vr, -1, Phase::Configuring).is_err());
                assert!(m.set_integer(v.vr, got, Phase::Running).is_err());
            }
        }
    }
    // Running needs a speed.
    let vr = |n: &str| variables().iter().find(|v| v.name == n).unwrap().vr;
    m.set_integer(vr("gait"), 2, Phase::Configuring).unwrap();
    assert!(m
        .exit_initialization()
        .unwrap_err()
        .contains("needs a speed"));
    // More strides than the bound are refused when set, before any simulation.
    let mut long = GaitModel::default();
    assert!(long
        .set_integer(vr("strides"), MAX_STRIDES + 1, Phase::Configuring)
        .is_err());
}

/// The error parameters replace the preset's values on all three axes, as the same keys
/// in a `zupt simulate --imu FILE.toml` do, and switch their effect on (on the ideal
/// preset too); −1 keeps the preset.
#[test]
fn error_parameters_are_the_toml_overrides() {
    let vr = |n: &str| variables().iter().find(|v| v.name == n).unwrap().vr;
    let mut m = GaitModel::default();
    for (n, v) in [
        ("acc_noise_density", 0.002),
        ("gyro_noise_density", 3e-4),
        ("acc_turn_on_bias", 0.05),
        ("gyro_turn_on_bias", 0.0),
        ("gyro_bias_instability", 1e-4),
        ("acc_range", 200.0),
        ("gyro_range", 34.9),
    ] {
        m.set_real(vr(n), v, Phase::Configuring).unwrap();
    }
    let toml = "preset = \"bmi085\"\n[acc]\nnoise_density = 0.002\nturn_on_bias = 0.05\nrange = 200.0\n[gyro]\nnoise_density = 3e-4\nturn_on_bias = 0.0\nbias_instability = 1e-4\nrange = 34.9\n";
    let mut want = ImuModel::from_toml(toml, std::path::Path::new("x.toml")).unwrap();
    want.set_output_rate(250.0).unwrap();
    assert_eq!(m.imu_model().unwrap(), want);
    // Defaults: the preset itself.
    let mut bmi = ImuModel::preset("bmi085").unwrap();
    bmi.set_output_rate(250.0).unwrap();
    assert_eq!(GaitModel::default().imu_model().unwrap(), bmi);
    // On the ideal preset a set value switches its effect on.
    let mut ideal = GaitModel::default();
    ideal.set_integer(vr("imu"), 1, Phase::Configuring).unwrap();
    ideal
        .set_real(vr("gyro_noise_density"), 1e-3, Phase::Configuring)
        .unwrap();
    let i = ideal.imu_model().unwrap();
    assert!(i.effects.white_noise && !i.effects.turn_on_bias);
    assert_eq!(i.gyro.noise_density, PerAxis::all(1e-3));
    assert!(m
        .set_real(vr("acc_noise_density"), -0.5, Phase::Configuring)
        .is_err());
    // A range switches clipping on, on the ideal preset too; 0 is no range.
    ideal
        .set_real(vr("gyro_range"), 5.0, Phase::Configuring)
        .unwrap();
    let i = ideal.imu_model().unwrap();
    assert!(i.effects.saturation && i.gyro.range == 5.0);
    assert!(m
        .set_real(vr("gyro_range"), 0.0, Phase::Configuring)
        .is_err());
}

/// A state saved mid-walk and restored into a fresh model continues with the same samples
/// as the uninterrupted walk (the restored model replays the walk to its index); a clone
/// does the same; a state with a setting out of range is refused.
#[test]
fn restored_states_replay_to_the_same_samples() {
    let vr = |n: &str| variables().iter().find(|v| v.name == n).unwrap().vr;
    let mut m = GaitModel::default();
    m.set_integer(vr("strides"), 2, Phase::Configuring).unwrap();
    m.exit_initialization().unwrap();
    let ts = m.settings.sample_period_s;
    for k in 0..300 {
        m.do_step(k as f64 * ts, ts).unwrap();
    }
    let saved = m.to_bytes();
    let mut clone = m.clone();
    let mut restored = GaitModel::from_bytes(&saved).unwrap();
    let outputs = |m: &GaitModel| -> Vec<u64> {
        (0..16)
            .map(|v| match v {
                15 => m.get_boolean(15).unwrap() as u64,
                _ => m.get_real(v).unwrap().to_bits(),
            })
            .collect()
    };
    assert_eq!(
        outputs(&restored),
        outputs(&m),
        "outputs right after the restore"
    );
    for k in 300..500 {
        m.do_step(k as f64 * ts, ts).unwrap();
        restored.do_step(k as f64 * ts, ts).unwrap();
        clone.do_step(k as f64 * ts, ts).unwrap();
        assert_eq!(outputs(&restored), outputs(&m), "step {k}");
        assert_eq!(outputs(&clone), outputs(&m), "step {k}");
    }
    let mut bad = m.clone();
    bad.settings.imu = 0;
    assert!(GaitModel::from_bytes(&bad.to_bytes()).is_err());
    // An index far past the walk is refused at the next step, before any physics.
    let mut far = m.clone();
    far.index = 1 << 40;
    let mut far = GaitModel::from_bytes(&far.to_bytes()).unwrap();
    let e = far.do_step(0.0, ts).unwrap_err();
    // (the bound's message, not the replay's, which would also say "past the walk's end")
    assert!(
        matches!(&e, StepError::Error(m) if m.contains("at most")),
        "{e:?}"
    );
}

/// A walk that drives the sensor past its range says so once, through the glue's warning: a
/// run at 3 m/s swings the foot faster than the bmi085's ±500 °/s; the ideal sensor never
/// clips. A restored state keeps that it was said.
#[test]
fn a_clipping_sensor_is_said_once_per_walk() {
    let vr = |n: &str| variables().iter().find(|v| v.name == n).unwrap().vr;
    let run = |imu: i32| {
        let mut m = GaitModel::default();
        m.set_integer(vr("strides"), 3, Phase::Configuring).unwrap();
        m.set_integer(vr("gait"), 2, Phase::Configuring).unwrap();
        m.set_real(vr("speed"), 3.0, Phase::Configuring).unwrap();
        m.set_integer(vr("imu"), imu, Phase::Configuring).unwrap();
        m.exit_initialization().unwrap();
        let ts = m.settings.sample_period_s;
        let mut said = Vec::new();
        let mut k = 0;
        while m.do_step(k as f64 * ts, ts).is_ok() {
            if let Some(w) = m.take_warning() {
                said.push((k, w));
            }
            k += 1;
        }
        (m, said)
    };
    let (m, said) = run(2);
    assert_eq!(said.len(), 1, "{said:?}");
    let w = &said[0].1;
    assert!(
        w.starts_with("bmi085: sample ") && w.contains("gyro's") && w.contains("gyro_range"),
        "{w}"
    );
    let restored = GaitModel::from_bytes(&m.to_bytes()).unwrap();
    assert!(restored.clipped_said && m.clone().clipped_said);
    let (_, none) = run(1);
    assert!(none.is_empty(), "{none:?}");
}

/// Multi-rate physics with a sensor faster than half its coarse rate is said when the model
/// starts (the glue logs it after `ExitInitializationMode`); at the default 250 Hz, or with
/// the single rate, nothing is said.
#[test]
fn a_fast_sensor_under_multi_rate_is_said() {
    let vr = |n: &str| variables().iter().find(|v| v.name == n).unwrap().vr;
    let start = |physics: i32, period_s: f64| {
        let mut m = GaitModel::default();
        m.set_integer(vr("strides"), 1, Phase::Configuring).unwrap();
        m.set_integer(vr("imu"), 1, Phase::Configuring).unwrap();
        m.set_integer(vr("physics"), physics, Phase::Configuring)
            .unwrap();
        m.set_real(vr("sample_period"), period_s, Phase::Configuring)
            .unwrap();
        m.exit_initialization().unwrap();
        m.take_warning()
    };
    let w = start(2, 1.0 / 4000.0).expect("a warning");
    assert!(w.contains("physics = 1 (single rate)"), "{w}");
    assert_eq!(start(2, 1.0 / 250.0), None);
    assert_eq!(start(1, 1.0 / 4000.0), None);
}
