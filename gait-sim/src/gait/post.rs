//! After the physics: the pose smoothed and differentiated into the truth, the checkpoints and
//! the gait statistics.

use super::*;

/// One pass of the binomial filter [1, 2, 1]/4 over positions and attitudes (the simulator runs
/// four: a binomial kernel of order 8, gain 0.93 at 353 Hz and 0.06 at a quarter of the physics
/// rate). Rapier's contact
/// and joint solver leaves a period-two chatter (at half the physics rate, ~1 m/s² in the second
/// difference while in contact) that has no physical meaning but would alias to a bias when an
/// IMU point-samples the truth at an even divisor of the physics rate; the filter has a zero
/// there. The smoothed poses are the truth, and everything else is derived from them.
#[cfg(test)]
pub(super) fn smooth(
    p: &[(Vector3<f64>, UnitQuaternion<f64>, bool, bool)],
) -> Vec<(Vector3<f64>, UnitQuaternion<f64>, bool, bool)> {
    let n = p.len();
    (0..n)
        .map(|k| {
            if k == 0 || k + 1 == n {
                return p[k];
            }
            smooth_one(&p[k - 1], &p[k], &p[k + 1])
        })
        .collect()
}

/// The binomial filter's output at the middle one of three consecutive poses.
pub(super) fn smooth_one(
    a: &(Vector3<f64>, UnitQuaternion<f64>, bool, bool),
    b: &(Vector3<f64>, UnitQuaternion<f64>, bool, bool),
    c: &(Vector3<f64>, UnitQuaternion<f64>, bool, bool),
) -> (Vector3<f64>, UnitQuaternion<f64>, bool, bool) {
    let pos = (a.0 + b.0 * 2.0 + c.0) * 0.25;
    let m = b.1.into_inner().coords;
    let al = |q: &UnitQuaternion<f64>| {
        if q.into_inner().coords.dot(&m) < 0.0 {
            -q.into_inner().coords
        } else {
            q.into_inner().coords
        }
    };
    let q = UnitQuaternion::from_quaternion(Quaternion::from(al(&a.1) + m * 2.0 + al(&c.1)));
    (pos, q, b.2, b.3)
}

/// Velocity, specific force and angular rate from the IMU poses by central differences, so that
/// the truth is one self-consistent trajectory at second order.
#[cfg(test)]
pub(super) fn differentiate(
    poses: &[(Vector3<f64>, UnitQuaternion<f64>, bool, bool)],
    dt: f64,
    g: &Vector3<f64>,
) -> Vec<TruthSample> {
    (1..poses.len() - 1)
        .map(|k| truth_of(&poses[k - 1], &poses[k], &poses[k + 1], k, dt, g))
        .collect()
}

/// The truth at pose `k` (time `k dt`) from it and its neighbours.
pub(super) fn truth_of(
    before: &(Vector3<f64>, UnitQuaternion<f64>, bool, bool),
    at: &(Vector3<f64>, UnitQuaternion<f64>, bool, bool),
    after: &(Vector3<f64>, UnitQuaternion<f64>, bool, bool),
    k: usize,
    dt: f64,
    g: &Vector3<f64>,
) -> TruthSample {
    let (pm, qm, _, _) = *before;
    let (p0, q0, c, flat) = *at;
    let (pp, qp, _, _) = *after;
    let vel = (pp - pm) / (2.0 * dt);
    let acc = (pp - 2.0 * p0 + pm) / (dt * dt);
    let w_b = zupt_core::math::quat_log((qm.inverse() * qp).quaternion()) / (2.0 * dt);
    TruthSample {
        t_s: k as f64 * dt,
        pos_m: p0,
        vel_m_s: vel,
        q_nb: q0,
        w_b,
        f_b: q0.inverse() * (acc - g),
        contact: c,
        foot_flat: flat,
    }
}

pub(super) fn truth_at(truth: &[TruthSample], dt: f64, t: f64) -> &TruthSample {
    let k = ((t / dt).round() as usize)
        .saturating_sub(1)
        .min(truth.len() - 1);
    &truth[k]
}

pub(super) fn checkpoints_of(r: &Reference, truth: &[TruthSample], dt: f64) -> Vec<Checkpoint> {
    r.segs
        .iter()
        .filter(|s| {
            matches!(s.phase, Phase::Flat | Phase::Rest)
                && r.fp[s.i].checkpoint
                && (s.phase == Phase::Flat || s.i == 0 || s.i + 1 == r.fp.len())
        })
        .filter(|s| s.phase == Phase::Flat || (s.i == 0 && s.t0 == 0.0) || s.i + 1 == r.fp.len())
        .map(|s| {
            let tm = 0.5 * (s.t0 + s.t1);
            let x = truth_at(truth, dt, tm);
            Checkpoint {
                t_s: x.t_s,
                pos_m: [x.pos_m.x, x.pos_m.y, x.pos_m.z],
                yaw_rad: zupt_core::math::euler_from_dcm(&zupt_core::math::dcm_unit(
                    x.q_nb.quaternion(),
                ))
                .z,
            }
        })
        .collect()
}

pub(super) fn stats_of(r: &Reference, truth: &[TruthSample]) -> GaitStats {
    let swings: Vec<&Seg> = r.segs.iter().filter(|s| s.phase == Phase::Swing).collect();
    let strides = swings.len();
    let dist: f64 =
        r.fp.windows(2)
            .map(|w| ((w[1].n_m - w[0].n_m).powi(2) + (w[1].e_m - w[0].e_m).powi(2)).sqrt())
            .sum();
    // The samples with `a ≤ t < b` (the truth is in time order): a search, not a scan of the
    // whole walk per stride (which made a 540-stride walk's statistics quadratic).
    let window = |a: f64, b: f64| {
        let k0 = truth.partition_point(|x| x.t_s < a);
        let k1 = truth.partition_point(|x| x.t_s < b).max(k0);
        &truth[k0..k1]
    };
    let mut peak_rate: f64 = 0.0;
    let mut peaks = Vec::new();
    // The foot's pitch rate: the shoe's y axis, whatever the sensor's tilt.
    let mount = r.p.mount_rotation();
    for s in &swings {
        for x in window(s.t0, s.t1) {
            let w = mount.map_or(x.w_b, |m| m * x.w_b);
            peak_rate = peak_rate.max(w.y.abs().to_degrees());
        }
        // heel strike at the end of the swing: largest |f| − g within 0.1 s after it
        let hs = s.t1;
        let pk = window(hs - 0.01, hs + 0.1)
            .iter()
            .map(|x| (x.f_b.norm() - GRAVITY).abs() / GRAVITY)
            .fold(0.0, f64::max);
        peaks.push(pk);
    }
    peaks.sort_by(f64::total_cmp);
    let mut pp = PhasePeaks::default();
    let peak_in = |a: f64, b: f64| {
        let k0 = truth.partition_point(|x| x.t_s < a);
        truth[k0..]
            .iter()
            .take_while(|x| x.t_s < b)
            .map(|x| x.f_b.norm() / GRAVITY)
            .fold(0.0, f64::max)
    };
    for (k, s) in r.segs.iter().enumerate() {
        let next_is_swing = r.segs.get(k + 1).is_some_and(|n| n.phase == Phase::Swing);
        match s.phase {
            Phase::Swing => {
                pp.swing = pp.swing.max(peak_in(s.t0 + 0.03, s.t1 - 0.01));
                pp.heel_strike = pp
                    .heel_strike
                    .max(peak_in(s.t1 - 0.01, s.t1 + HEEL_STRIKE_WINDOW_S));
            }
            Phase::Loading => {
                pp.loading = pp.loading.max(peak_in(s.t0 + HEEL_STRIKE_WINDOW_S, s.t1));
            }
            Phase::Flat => pp.foot_flat = pp.foot_flat.max(peak_in(s.t0, s.t1)),
            Phase::HeelOff => {
                pp.heel_off = pp.heel_off.max(peak_in(s.t0, s.t1 - 0.03));
                if next_is_swing {
                    pp.toe_off = pp.toe_off.max(peak_in(s.t1 - 0.03, s.t1 + 0.03));
                }
            }
            Phase::Rest => {}
        }
    }
    // medians, so that checkpoint pauses and turns on the spot do not count as strides
    let median = |mut v: Vec<f64>| -> Option<f64> {
        v.sort_by(f64::total_cmp);
        v.get(v.len() / 2).copied()
    };
    let period = median(swings.windows(2).map(|w| w[1].t0 - w[0].t0).collect())
        .unwrap_or(r.p.stride_period_s);
    // Each contact that starts after the first swing starts and ends before the last one
    // ends: the walk's stances, not its rests.
    let mut contacts = Vec::new();
    if let (Some(a), Some(b)) = (swings.first(), swings.last()) {
        let mut start = None;
        for w in window(a.t0, b.t1).windows(2) {
            match (w[0].contact, w[1].contact) {
                (false, true) => start = Some(w[1].t_s),
                (true, false) => contacts.extend(start.take().map(|t0| w[1].t_s - t0)),
                _ => {}
            }
        }
    }
    let contact_time = median(contacts).unwrap_or(0.0);
    let length = median(
        r.fp.windows(2)
            .map(|w| ((w[1].n_m - w[0].n_m).powi(2) + (w[1].e_m - w[0].e_m).powi(2)).sqrt())
            .filter(|d| *d > 0.05)
            .collect(),
    )
    .unwrap_or(0.0);
    GaitStats {
        strides,
        stride_length_m: length,
        stride_period_s: period,
        stance_fraction: contact_time / period,
        contact_time_s: contact_time,
        peak_swing_pitch_rate_dps: peak_rate,
        peak_heel_strike_g: peaks.get(peaks.len() / 2).copied().unwrap_or(0.0),
        distance_m: dist,
        phase_peaks_g: pp,
    }
}
