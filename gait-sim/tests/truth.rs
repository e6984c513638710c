//! The truth is one self-consistent trajectory, and stance is still.

use nalgebra::Vector3;
use zupt_core::integrator::{self, Method};
use zupt_core::mechanization::{self, BiasRates};
use zupt_core::{ImuSample, NavState};
use zupt_gait_sim::gait::{self, GaitParams, Physics, GRAVITY};
use zupt_gait_sim::scenario::{self, ScenarioParams};

/// A straight walk of `strides` strides with gait `g`, seed 1.
fn straight_walk(g: &GaitParams, strides: usize) -> gait::Walk {
    let fp = scenario::footprints(
        scenario::Scenario::Straight,
        &ScenarioParams {
            strides,
            ..Default::default()
        },
        g,
        1,
    )
    .unwrap();
    gait::simulate(&fp, g, 1).unwrap()
}

fn still_walk(h: f64) -> gait::Walk {
    let g = GaitParams {
        harshness: h,
        stance_tremor_m: 0.0,
        stance_rocking_rad: 0.0,
        ..Default::default()
    };
    straight_walk(&g, 2)
}

/// Integrating the truth specific force and angular rate with the core's RK4 strapdown,
/// unaided, at the physics rate reproduces the truth position within 1 mm over one stride
/// (from the middle of one foot-flat phase to the middle of the next), at low and high harshness.
#[test]
fn rk4_strapdown_reproduces_truth_over_one_stride() {
    for h in [0.0, 1.0] {
        strapdown_over_one_stride(&still_walk(h), &format!("harshness {h}"));
    }
}

/// The same with multi-rate physics (`Physics::MultiRate`): the interpolated truth between the
/// coarse steps and across each change of rate is one trajectory too, its specific force and
/// rate integrating to its positions within 1 mm over a stride.
#[test]
fn multi_rate_truth_integrates_to_its_positions() {
    for h in [0.0, 1.0] {
        let g = GaitParams {
            harshness: h,
            stance_tremor_m: 0.0,
            stance_rocking_rad: 0.0,
            ..Default::default()
        }
        .with_physics(Physics::MultiRate);
        strapdown_over_one_stride(&straight_walk(&g, 2), &format!("multi-rate, harshness {h}"));
    }
}

/// Multi-rate physics leaves no spike in the truth: in the swing, where the rate changes
/// (35–40 m/s² of specific force just after toe off), no sample-to-sample change of the
/// specific force exceeds 0.5 m/s², and over the whole walk it differs from the single-rate
/// walk's by under 5 % RMS of its |f| − g. Measured with 4 kHz between the windows: 0.14 m/s²,
/// against 0.11 m/s² for the single-rate walk's swing, and 1.1 % RMS (with 2 kHz between:
/// 0.33 m/s² at the change of rate after toe off, and 2.0 %). (Without the
/// half-step velocity shift at each change of rate, the first coarse step carried a 33 m/s²
/// spike.)
#[test]
fn multi_rate_physics_has_no_seams() {
    let g = GaitParams::default();
    let single = straight_walk(&g, 3);
    let multi = straight_walk(&g.with_physics(Physics::MultiRate), 3);
    let (a, b) = (&single.truth, &multi.truth);
    assert_eq!(a.len(), b.len());
    let hs = heel_strikes(a);
    let swing = |k: usize| {
        !a[k].contact
            && !b[k].contact
            && !a[k - 1].contact
            && !hs.iter().any(|&(s, e)| a[k].t_s >= s && a[k].t_s < e)
    };
    let jump = |tr: &[gait::TruthSample]| {
        (1..tr.len())
            .filter(|&k| swing(k))
            .map(|k| (tr[k].f_b - tr[k - 1].f_b).norm())
            .fold(0.0, f64::max)
    };
    let (ja, jb) = (jump(a), jump(b));
    let (mut d, mut r) = (0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        d += (x.f_b - y.f_b).norm_squared();
        r += (x.f_b.norm() - GRAVITY).powi(2);
    }
    let rel = (d / r).sqrt();
    assert!(
        jb < 0.5,
        "multi-rate swing step {jb:.3} m/s² (single rate {ja:.3})"
    );
    assert!(rel < 0.05, "RMS difference {:.2} %", 100.0 * rel);
}

/// Integrate the walk's truth specific force and rate with RK4 from the middle of its first
/// walking foot flat to the middle of the next: within 1 mm of the truth's position.
fn strapdown_over_one_stride(w: &gait::Walk, what: &str) {
    {
        let h = what;
        let tr = &w.truth;
        // middle of the first walking foot-flat phase and of the next one
        let flats: Vec<usize> = (1..tr.len())
            .filter(|&k| tr[k].foot_flat && !tr[k - 1].foot_flat)
            .collect();
        assert!(flats.len() >= 2, "foot-flat phases: {}", flats.len());
        let k0 = flats[0] + 200;
        let k1 = flats[1] + 200;
        let mut x = NavState {
            pos_m: tr[k0].pos_m,
            vel_m_s: tr[k0].vel_m_s,
            q_nb: tr[k0].q_nb.into_inner(),
            ..Default::default()
        };
        let dt = 1.0 / w.rate_hz;
        let u = |k: usize| ImuSample {
            t_s: tr[k].t_s,
            acc_m_s2: tr[k].f_b,
            gyro_rad_s: tr[k].w_b,
        };
        for k in k0..k1 {
            let (a, b) = (u(k), u(k + 1));
            x = integrator::step(Method::Rk4, &x, dt, |c, s| {
                mechanization::derivative(s, &a.lerp(&b, c), GRAVITY, &BiasRates::default())
            });
            x.normalize();
        }
        let err = (x.pos_m - tr[k1].pos_m).norm();
        let moved = (tr[k1].pos_m - tr[k0].pos_m).norm();
        assert!(moved > 1.0, "the stride moved {moved} m");
        assert!(err < 1e-3, "{h}: position error {err} m over one stride");
    }
}

/// With residual motion off, the truth velocity during foot flat is below 1 mm/s (after the
/// first 50 ms of the phase, in which the heel pad settles).
#[test]
fn foot_flat_is_still() {
    let w = still_walk(0.5);
    let tr = &w.truth;
    let settle = (0.05 * w.rate_hz) as usize;
    let mut run = 0usize;
    let mut worst: f64 = 0.0;
    for x in tr {
        run = if x.foot_flat { run + 1 } else { 0 };
        if run > settle {
            worst = worst.max(x.vel_m_s.norm());
        }
    }
    assert!(worst < 1e-3, "foot-flat velocity up to {worst} m/s");
    let _ = Vector3::<f64>::zeros();
}

/// The peak swing pitch rate, when given, is the planned swing's (within 1 %); the physical
/// foot, driven through the controller, reaches it at moderate rates (350 °/s: within 5 %) and
/// overshoots at high ones (500 °/s planned gave 605 °/s measured: reported, not asserted).
#[test]
fn peak_swing_pitch_rate_is_a_knob() {
    for rate in [350.0, 500.0] {
        let g = GaitParams {
            peak_swing_pitch_rate_dps: Some(rate),
            ..Default::default()
        };
        let planned = g.planned_peak_swing_pitch_rate_dps();
        assert!(
            (planned / rate - 1.0).abs() < 0.01,
            "asked {rate} °/s, planned {planned} °/s"
        );
    }
    let g = GaitParams {
        peak_swing_pitch_rate_dps: Some(350.0),
        ..Default::default()
    };
    let got = straight_walk(&g, 2).stats.peak_swing_pitch_rate_dps;
    assert!(
        (got / 350.0 - 1.0).abs() < 0.05,
        "planned 350 °/s, measured {got} °/s"
    );
}

/// Heel-strike windows of a walk: from 10 ms before each first contact after a swing (≥ 0.1 s
/// without contact) to [`gait::HEEL_STRIKE_WINDOW_S`] after it.
fn heel_strikes(tr: &[gait::TruthSample]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut last_contact = 0.0;
    for k in 1..tr.len() {
        if tr[k].contact && !tr[k - 1].contact && tr[k].t_s - last_contact > 0.1 {
            out.push((tr[k].t_s - 0.01, tr[k].t_s + gait::HEEL_STRIKE_WINDOW_S));
        }
        if tr[k].contact {
            last_contact = tr[k].t_s;
        }
    }
    out
}

/// No solver artifact in the truth at the 8 kHz physics rate (the ideal IMU): outside heel
/// strike no sample exceeds 6 g (a foot's swing and push-off stay below it) and the velocity
/// never changes by more than 0.02 m/s in one step (within heel strike it may: 24.7 g at
/// harshness 0.9 is 0.03 m/s per 125 µs step); the walk's largest |f| is the heel strike and
/// grows with harshness. (The shoe box once hit the ground with its front edge in
/// the middle of heel off: 28 g in one step at every harshness.)
#[test]
fn no_solver_artifacts_and_peaks_grow_with_harshness() {
    let mut peaks = Vec::new();
    for h in [0.1, 0.5, 0.9] {
        let w = still_walk(h);
        let tr = &w.truth;
        let hs = heel_strikes(tr);
        assert!(hs.len() >= 2, "harshness {h}: {} heel strikes", hs.len());
        let in_hs = |t: f64| hs.iter().any(|&(a, b)| t >= a && t < b);
        let mut peak: f64 = 0.0;
        for k in 1..tr.len() {
            let f = tr[k].f_b.norm();
            peak = peak.max(f);
            let dv = (tr[k].vel_m_s - tr[k - 1].vel_m_s).norm();
            if !in_hs(tr[k].t_s) {
                assert!(
                    f <= 6.0 * GRAVITY,
                    "harshness {h}: |f| = {:.1} g at t = {:.4} s outside heel strike",
                    f / GRAVITY,
                    tr[k].t_s
                );
                assert!(
                    dv <= 0.02,
                    "harshness {h}: velocity step {dv:.4} m/s at t = {:.4} s",
                    tr[k].t_s
                );
            }
        }
        let pk = w.stats.phase_peaks_g;
        assert!(
            (pk.heel_strike - peak / GRAVITY).abs() < 1e-9,
            "harshness {h}: the largest |f| is not the heel strike: {pk:?}"
        );
        peaks.push(peak);
    }
    assert!(peaks[0] < peaks[1] && peaks[1] < peaks[2], "{peaks:?}");
}

/// The truth's contact is the pads touching the ground, so each stance's contact lasts as
/// long as the reference plans it, heel strike to toe off: within 25 ms (five samples of a
/// 200 Hz sensor; measured 12–21 ms, from 0.5 to 4 m/s) at a walk and at a run. (Rapier's
/// "active" contacts begin 2 cm off the ground; counted as contact they made every stance
/// 54–73 ms longer than planned.) The stance fraction is that contact time over the stride.
#[test]
fn contact_lasts_the_planned_stance() {
    use gait::GaitKind::{Run, Walk};
    let d = GaitParams::default();
    for (kind, v) in [(Walk, 1.0), (Run, 3.0)] {
        let g = d.at_speed(kind, v).unwrap();
        let s = straight_walk(&g, 4).stats;
        let planned = g.stance_fraction * g.stride_period_s;
        assert!(
            (s.contact_time_s - planned).abs() < 0.025,
            "{kind:?} {v} m/s: contact {} s, planned {planned} s",
            s.contact_time_s
        );
        assert!((s.stance_fraction - s.contact_time_s / s.stride_period_s).abs() < 1e-12);
    }
}

/// The gait follows its speed: walking at the reference speed is the default gait; faster
/// walking takes longer and quicker strides with less stance; running has a flight phase
/// (stance under half the stride) and 0.2–0.3 s of contact; speeds outside the ranges are
/// refused. A 3 m/s run simulates and moves at its speed.
#[test]
fn gait_follows_speed() {
    use gait::GaitKind::{Run, Walk};
    let d = GaitParams::default();
    let w = d.at_speed(Walk, 1.3 / 1.1).unwrap();
    assert!((w.stride_length_m - d.stride_length_m).abs() < 1e-12);
    assert!((w.stride_period_s - d.stride_period_s).abs() < 1e-12);
    assert!((w.stance_fraction - d.stance_fraction).abs() < 1e-12);
    let (slow, fast) = (
        d.at_speed(Walk, 0.5).unwrap(),
        d.at_speed(Walk, 2.0).unwrap(),
    );
    assert!(slow.stride_length_m < fast.stride_length_m);
    assert!(slow.stride_period_s > fast.stride_period_s);
    assert!(slow.stance_fraction > fast.stance_fraction);
    for v in [2.5, 3.0, 4.0] {
        let r = d.at_speed(Run, v).unwrap();
        let contact = r.stance_fraction * r.stride_period_s;
        assert!(r.stance_fraction < 0.5, "{v} m/s: no flight phase");
        assert!(
            (0.2..=0.3).contains(&contact),
            "{v} m/s: {contact} s of stance"
        );
        assert!((r.stride_length_m / r.stride_period_s - v).abs() < 1e-12);
    }
    for (k, v) in [
        (Walk, 0.4),
        (Walk, 2.1),
        (Run, 2.4),
        (Run, 4.1),
        (Walk, f64::NAN),
    ] {
        assert!(d.at_speed(k, v).is_err(), "{k:?} {v}");
    }
    let g = d.at_speed(Run, 3.0).unwrap();
    let s = straight_walk(&g, 4).stats;
    assert!(
        (s.stride_length_m / s.stride_period_s - 3.0).abs() < 0.05,
        "{s:?}"
    );
}

/// The heel's impact speed follows the gait: a walk at any speed keeps harshness's 0.3–1.0 m/s
/// (0.65 m/s at 0.5); a run adds the body's fall over each step's flight, g·t_f / 2; an
/// explicit `impact_speed_m_s` is taken as given.
#[test]
fn impact_speed_follows_the_gait() {
    use gait::GaitKind::{Run, Walk};
    let d = GaitParams::default();
    // The bits of the harshness's rule: every walk is unchanged.
    let walk = 0.3 + 0.7 * d.harshness;
    assert_eq!(d.impact_speed(), walk);
    for v in [0.5, 1.3 / 1.1, 2.0] {
        assert_eq!(d.at_speed(Walk, v).unwrap().impact_speed(), walk, "{v} m/s");
    }
    for v in [2.5, 4.0] {
        let r = d.at_speed(Run, v).unwrap();
        let flight = r.stride_period_s / 2.0 - r.stance_fraction * r.stride_period_s;
        assert!(flight > 0.05, "{v} m/s: a flight phase");
        let want = walk + gait::GRAVITY * flight / 2.0;
        assert!((r.impact_speed() - want).abs() < 1e-12, "{v} m/s");
        // 0.35 and 0.55 m/s of fall at 2.5 and 4 m/s.
        assert!(
            (0.95..1.25).contains(&r.impact_speed()),
            "{v} m/s: {}",
            r.impact_speed()
        );
    }
    let given = GaitParams {
        impact_speed_m_s: Some(0.4),
        ..d.at_speed(Run, 4.0).unwrap()
    };
    assert_eq!(given.impact_speed(), 0.4);
}

/// The sole is compliant under the toe as under the heel: running at 4 m/s (0.2 s of contact,
/// a 33 ms loading) lands below 20 g with the walk's heel at harshness 0.5 (0.65 m/s; a run's
/// own impact speed adds its flight's fall, [`GaitParams::impact_speed`]), and no phase of the
/// stance exceeds it. (With a rigid toe ball the forefoot slapped the ground at the end of the
/// loading: 58 g at 4 m/s, 104 g with a flat-footed landing.) With the run's own 1.19 m/s the
/// heel strike reaches about 26 g, and the forefoot's phases stay below it.
#[test]
fn running_lands_on_a_compliant_sole() {
    let run = GaitParams::default()
        .at_speed(gait::GaitKind::Run, 4.0)
        .unwrap();
    let g = GaitParams {
        impact_speed_m_s: Some(0.65),
        ..run
    };
    let own = straight_walk(&run, 4).stats.phase_peaks_g;
    for v in [own.loading, own.foot_flat, own.heel_off, own.toe_off] {
        assert!(v < own.heel_strike, "{own:?}");
    }
    let pk = straight_walk(&g, 4).stats.phase_peaks_g;
    for (name, v) in [
        ("heel strike", pk.heel_strike),
        ("loading", pk.loading),
        ("foot flat", pk.foot_flat),
        ("heel off", pk.heel_off),
        ("toe off", pk.toe_off),
    ] {
        assert!(v < 20.0, "{name}: {v:.1} g; {pk:?}");
    }
}

/// The natural foot motion (toe-out, inversion, sway, swing yaw, stride variation) adds no
/// solver artifact either: outside the heel-strike windows no sample exceeds 6 g and no
/// physics step changes the velocity by more than 0.02 m/s; the foot rolls and yaws out of
/// the sagittal plane (the planar walk's roll and yaw rates stay near zero), and with
/// stride-time variation the strides are not all alike.
#[test]
fn natural_foot_motion_leaves_the_plane_without_artifacts() {
    use gait::FootMotion;
    let walk = |m: FootMotion| {
        let g = GaitParams {
            stance_tremor_m: 0.0,
            stance_rocking_rad: 0.0,
            ..GaitParams::default().with_foot_motion(m)
        };
        let sp = ScenarioParams {
            strides: 4,
            ..Default::default()
        };
        let fp = scenario::footprints(scenario::Scenario::Straight, &sp, &g, 1).unwrap();
        gait::simulate(&fp, &g, 1).unwrap()
    };
    let out_of_plane = |w: &gait::Walk| {
        w.truth
            .iter()
            .map(|x| x.w_b.x.abs().max(x.w_b.z.abs()))
            .fold(0.0, f64::max)
    };
    let planar = walk(FootMotion::Planar);
    let w = walk(FootMotion::Natural);
    let tr = &w.truth;
    let hs = heel_strikes(tr);
    let in_hs = |t: f64| hs.iter().any(|&(a, b)| t >= a && t < b);
    for k in 1..tr.len() {
        if in_hs(tr[k].t_s) {
            continue;
        }
        let f = tr[k].f_b.norm();
        assert!(
            f <= 6.0 * GRAVITY,
            "|f| = {:.1} g at {:.4} s",
            f / GRAVITY,
            tr[k].t_s
        );
        let dv = (tr[k].vel_m_s - tr[k - 1].vel_m_s).norm();
        assert!(
            dv <= 0.02,
            "velocity step {dv:.4} m/s at {:.4} s",
            tr[k].t_s
        );
    }
    assert!(out_of_plane(&planar) < 0.2, "{}", out_of_plane(&planar));
    assert!(out_of_plane(&w) > 0.5, "{}", out_of_plane(&w));
    let starts: Vec<f64> = hs.iter().map(|x| x.0).collect();
    let periods: Vec<f64> = starts.windows(2).map(|p| p[1] - p[0]).collect();
    assert!(
        periods.windows(2).any(|p| (p[1] - p[0]).abs() > 1e-3),
        "{periods:?}"
    );
}

/// A tilted sensor (`mount_tilt_deg`) sees the same foot: its positions are the untilted
/// walk's bit for bit, its attitude is the untilted one times the mount, and its specific
/// force and rate are the untilted ones rotated into its axes (to 1e-9 of their size). At
/// rest a sensor pitched 30° nose-up reads +g sin 30° on its x axis (the reaction to gravity
/// points up, and so, in part, does its x axis), and the gait statistics, of the foot, do not
/// change.
#[test]
fn a_tilted_sensor_sees_the_same_foot() {
    let g = GaitParams::default();
    let tilted = GaitParams {
        mount_tilt_deg: [10.0, 30.0, -20.0],
        ..g
    };
    let (a, b) = (straight_walk(&g, 2), straight_walk(&tilted, 2));
    let m = tilted.mount_rotation().expect("tilted");
    assert_eq!(a.truth.len(), b.truth.len());
    for (x, y) in a.truth.iter().zip(&b.truth) {
        assert_eq!(x.pos_m, y.pos_m);
        assert!((x.q_nb * m).angle_to(&y.q_nb) < 1e-12, "t = {}", x.t_s);
        let f = m.inverse() * x.f_b;
        let w = m.inverse() * x.w_b;
        assert!(
            (f - y.f_b).norm() <= 1e-9 * (1.0 + f.norm()),
            "t = {}",
            x.t_s
        );
        assert!(
            (w - y.w_b).norm() <= 1e-9 * (1.0 + w.norm()),
            "t = {}",
            x.t_s
        );
    }
    let pitched = GaitParams {
        mount_tilt_deg: [0.0, 30.0, 0.0],
        ..g
    };
    let c = straight_walk(&pitched, 2);
    let f0 = c.truth[100].f_b;
    let want = GRAVITY * 30f64.to_radians().sin();
    assert!(
        (f0.x - want).abs() < 0.05,
        "f at rest {f0:?}, x should be {want}"
    );
    let (pa, pc) = (
        a.stats.peak_swing_pitch_rate_dps,
        c.stats.peak_swing_pitch_rate_dps,
    );
    assert!(
        (pa - pc).abs() < 1e-6 * pa,
        "peak pitch rate {pa} against {pc}"
    );
}
