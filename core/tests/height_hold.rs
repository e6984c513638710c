//! The stance-to-stance height constraint (`height_hold`) on synthetic stairs and a flat floor.
//!
//! The foot is a point with a level sensor (body = NED axes) that stands 0.5 s and swings
//! 0.6 s per stride, moving by a smooth profile with zero velocity and acceleration at both
//! ends, so its specific force `f = a − [0, 0, g]` is known exactly at every sample; the
//! stance flags are the truth's.

use zupt_core::config::{Config, HeightHold};
use zupt_core::filter::Filter;
use zupt_core::navigator::initial_state;
use zupt_core::ImuSample;

const RATE_HZ: f64 = 200.0;
const STANCE_S: f64 = 0.5;
const SWING_S: f64 = 0.6;
const G: f64 = 9.81;

/// `strides` strides of `length_m` forward and `rise_m` up each (a stair: 2 treads and 2
/// risers per stride of one foot), with an unmodelled impact of `impact_m_s2` along the
/// sensor's z over the last 10 ms of each swing (a heel strike the samples miss; the ZUPT
/// takes the velocity it leaves for a drift of the whole swing, so the height drifts a few
/// millimetres a stride): the samples with their stance flags, and the true height (m, up)
/// at the end.
fn walk(
    strides: usize,
    length_m: f64,
    rise_m: f64,
    impact_m_s2: f64,
) -> (Vec<(ImuSample, bool)>, f64) {
    let ts = 1.0 / RATE_HZ;
    let mut out = Vec::new();
    let mut t = 0.0;
    let mut push = |a: [f64; 3], stance: bool, out: &mut Vec<(ImuSample, bool)>| {
        out.push((
            ImuSample {
                t_s: t,
                acc_m_s2: [a[0], a[1], a[2] - G].into(),
                gyro_rad_s: [0.0; 3].into(),
            },
            stance,
        ));
        t += ts;
    };
    let (n_stance, n_swing) = ((STANCE_S * RATE_HZ) as usize, (SWING_S * RATE_HZ) as usize);
    for k in 0..=strides {
        for _ in 0..n_stance {
            push([0.0; 3], true, &mut out);
        }
        if k == strides {
            break;
        }
        for j in 0..n_swing {
            let s = j as f64 / n_swing as f64;
            // x(t) = Δ (s − sin 2πs / 2π): a = Δ 2π sin(2πs) / T²
            let a = std::f64::consts::TAU * (std::f64::consts::TAU * s).sin() / (SWING_S * SWING_S);
            let impact = if j + 2 >= n_swing { impact_m_s2 } else { 0.0 };
            push([length_m * a, 0.0, -rise_m * a + impact], false, &mut out);
        }
    }
    (out, strides as f64 * rise_m)
}

/// The filter's final height (m, up) over `samples` with height hold `mode`.
fn final_height(mode: HeightHold, samples: &[(ImuSample, bool)]) -> f64 {
    final_height_with(mode, samples, |_| {})
}

/// [`final_height`] with `tweak` applied to the configuration.
fn final_height_with(
    mode: HeightHold,
    samples: &[(ImuSample, bool)],
    tweak: impl Fn(&mut Config),
) -> f64 {
    let mut cfg = Config::recommended();
    cfg.sample_period_s = 1.0 / RATE_HZ;
    cfg.gravity_m_s2 = G;
    cfg.height_hold.mode = mode;
    tweak(&mut cfg);
    let x0 = initial_state(&cfg, samples[..20].iter().map(|s| &s.0));
    let mut f = Filter::new(&cfg, x0, samples[0].0);
    for (s, st) in &samples[1..] {
        f.step(s, *st).unwrap();
    }
    -f.state().pos_m.z
}

/// On stairs of 0.17 m risers (0.34 m a stride) `auto` climbs with the truth, as `off` does,
/// and `level` holds the walker on the first floor: a step is no drift.
#[test]
fn auto_climbs_stairs_and_level_does_not() {
    let (s, truth) = walk(10, 0.6, 0.34, 0.0);
    let off = final_height(HeightHold::Off, &s);
    let auto = final_height(HeightHold::Auto, &s);
    let level = final_height(HeightHold::Level, &s);
    assert!((off - truth).abs() < 0.02, "off {off} truth {truth}");
    assert!((auto - truth).abs() < 0.02, "auto {auto} truth {truth}");
    assert!(level.abs() < 0.05, "level {level}");
}

/// On a flat floor with impacts that drift the height by millimetres a stride (below the
/// step threshold), `auto` and `level` keep the floor and `off` drifts.
#[test]
fn auto_and_level_keep_a_flat_floor() {
    let (s, _) = walk(20, 1.3, 0.0, 3.0);
    let off = final_height(HeightHold::Off, &s);
    let auto = final_height(HeightHold::Auto, &s);
    let level = final_height(HeightHold::Level, &s);
    assert!(off.abs() > 0.1, "off drifts: {off}");
    assert!(auto.abs() < 0.02, "auto {auto}");
    assert!(level.abs() < 0.02, "level {level}");
}

/// With the constraint off, its settings change nothing: the same bits.
#[test]
fn off_ignores_its_settings() {
    let (s, _) = walk(5, 1.3, 0.2, 3.0);
    let a = final_height_with(HeightHold::Off, &s, |_| {});
    let b = final_height_with(HeightHold::Off, &s, |c| {
        c.height_hold.sigma_m = 0.5;
        c.height_hold.step_m = 3.0;
    });
    assert_eq!(a.to_bits(), b.to_bits());
}
