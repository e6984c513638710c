//! The reference the controller follows: footprints, the schedule of phases, and the pose at
//! any time (heel strike, loading, foot flat, heel off, toe off, swing).

use super::*;
use zupt_core::math;
use zupt_core::portable::Portable;

#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Phase {
    Rest,
    Loading,
    Flat,
    HeelOff,
    Swing,
}

#[derive(Debug, Clone, Copy)]
pub(super) struct Seg {
    pub(super) t0: f64,
    pub(super) t1: f64,
    pub(super) phase: Phase,
    pub(super) i: usize,
}

pub(super) fn rot(yaw: f64, pitch: f64, roll: f64) -> Rotation3<f64> {
    Rotation3::from_matrix_unchecked(math::dcm_from_euler(roll, pitch, yaw))
}

/// A standard normal draw (Box–Muller), clamped to ±3.
pub(super) fn normal(rng: &mut impl Rng) -> f64 {
    let u1: f64 = rng.random_range(f64::MIN_POSITIVE..1.0);
    let u2: f64 = rng.random_range(0.0..std::f64::consts::TAU);
    ((-2.0 * u1.pln()).sqrt() * u2.pcos()).clamp(-3.0, 3.0)
}

/// Weight of the heel-strike pitch at swing fraction `u`: `min_jerk(1 − (1 − u)²)`, fast
/// early (the foot swings through most of its pitch in the first half), with zero rate and
/// zero angular acceleration at toe off and at heel strike. (The earlier `min_jerk(√u)` had an
/// unbounded angular acceleration at toe off, a 7 g jolt while the toe still touched.)
pub(super) fn swing_weight(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    min_jerk(1.0 - (1.0 - u) * (1.0 - u))
}

/// Pitch (rad) at swing fraction `u` from toe off (`tto`) to heel strike (`ths`).
pub(super) fn swing_pitch(tto: f64, ths: f64, u: f64) -> f64 {
    tto + (ths - tto) * swing_weight(u)
}

pub(super) fn min_jerk(s: f64) -> f64 {
    let s = s.clamp(0.0, 1.0);
    s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)
}

pub(super) fn wrap(a: f64) -> f64 {
    zupt_core::metrics::wrap_pi(a)
}

/// The reference: footprints, the schedule of phases, and the pose at any time.
pub(super) struct Reference {
    pub(super) fp: Vec<Footprint>,
    pub(super) segs: Vec<Seg>,
    pub(super) p: GaitParams,
    pub(super) tremor: [(f64, f64); 6],
}

/// Part of a swing over which the foot rises (or sinks) to the next step's height.
pub(super) const STEP_RISE_FRACTION: f64 = 0.6;
/// Part of a swing onto another step's height before the foot moves forward: with it the toe
/// clears a 0.2 m riser that it starts 13 mm from.
pub(super) const STEP_LIFT_DELAY: f64 = 0.25;

pub(super) const HEEL: Vector3<f64> = Vector3::new(-CONTACT_X, 0.0, FLAT_HEIGHT);
/// Centre of the toe pad ball in the shoe frame (unloaded).
pub(super) const TOE_CENTRE: Vector3<f64> = Vector3::new(CONTACT_X, 0.0, SHOE_HALF[2]);

impl Reference {
    pub(super) fn new(fp: Vec<Footprint>, p: GaitParams, rng: &mut impl Rng) -> Reference {
        let tremor = std::array::from_fn(|_| {
            (
                rng.random_range(7.0..13.0),
                rng.random_range(0.0..std::f64::consts::TAU),
            )
        });
        // Stride-to-stride variation: one duration factor per stride (none drawn without it,
        // so a walk without variation draws what it always drew).
        let factors: Vec<f64> = (0..fp.len())
            .map(|_| {
                if p.stride_time_cv > 0.0 {
                    1.0 + p.stride_time_cv * normal(rng)
                } else {
                    1.0
                }
            })
            .collect();
        let mut segs = Vec::new();
        let mut now = 0.0;
        for i in 0..fp.len() {
            let t = p.stride_period_s * factors[i];
            let stance = p.stance_fraction * t;
            // Loading a quarter and heel off a third of the stance (at the default stance
            // fraction 0.6, 0.15 and 0.2 of the stride), foot flat the rest: the phases shrink
            // with the stance in fast walking and running.
            let (load, heel_off) = (stance / 4.0, stance / 3.0);
            let flat = (stance - load - heel_off).max(0.02);
            let swing = t - stance;
            let mut push = |d: f64, phase| {
                segs.push(Seg {
                    t0: now,
                    t1: now + d,
                    phase,
                    i,
                });
                now += d;
            };
            if i == 0 {
                push(p.rest_s + fp[i].pause_s, Phase::Rest);
            } else {
                push(load, Phase::Loading);
                push(flat + fp[i].pause_s, Phase::Flat);
            }
            if i + 1 == fp.len() {
                push(p.rest_s, Phase::Rest);
            } else {
                push(heel_off, Phase::HeelOff);
                push(swing, Phase::Swing);
            }
        }
        Reference {
            fp,
            segs,
            p,
            tremor,
        }
    }

    pub(super) fn duration(&self) -> f64 {
        self.segs.last().map(|s| s.t1).unwrap_or(0.0)
    }

    pub(super) fn seg_at(&self, t: f64) -> &Seg {
        let k = self
            .segs
            .partition_point(|s| s.t1 <= t)
            .min(self.segs.len() - 1);
        &self.segs[k]
    }

    /// Yaw of the foot on footprint `i` (rad): the footprint's heading plus the toe-out.
    pub(super) fn foot_yaw(&self, i: usize) -> f64 {
        self.fp[i].yaw_rad + self.p.toe_out_deg.to_radians()
    }

    pub(super) fn flat_pose(&self, i: usize) -> (Vector3<f64>, Rotation3<f64>) {
        let f = &self.fp[i];
        (
            Vector3::new(f.n_m, f.e_m, f.d_m - FLAT_HEIGHT),
            rot(self.foot_yaw(i), 0.0, 0.0),
        )
    }

    /// Pose rolling on the toe ball (centre `TOE_CENTRE`, radius `CONTACT_RADIUS`) without
    /// slip from the flat pose of footprint `i` to `pitch`: the ball stays tangent to the ground
    /// and its centre advances by `−r·pitch` along the heading. (Pivoting about the ball's lowest
    /// point instead would push the ball `r(1 − cos pitch)` into the ground, 6 mm at −60°, and
    /// the contact's push-out at heel off was a 220 m/s² one-step spike.)
    /// A roll keeps the ball's centre where it is (the ball stays tangent to the ground).
    pub(super) fn roll_on_toe(
        &self,
        i: usize,
        pitch: f64,
        roll: f64,
    ) -> (Vector3<f64>, Rotation3<f64>) {
        let (p0, r0) = self.flat_pose(i);
        let centre = p0 + r0 * TOE_CENTRE - r0 * Vector3::x() * (CONTACT_RADIUS * pitch);
        let r = rot(self.foot_yaw(i), pitch, roll);
        (centre - r * TOE_CENTRE, r)
    }

    /// Pose pivoting about a contact point `c` (shoe frame) that stays where it is when flat.
    pub(super) fn pivot(
        &self,
        i: usize,
        c: &Vector3<f64>,
        pitch: f64,
        roll: f64,
    ) -> (Vector3<f64>, Rotation3<f64>) {
        let (p0, r0) = self.flat_pose(i);
        let g = p0 + r0 * c;
        let r = rot(self.foot_yaw(i), pitch, roll);
        (g - r * c, r)
    }

    /// Pose of the shoe origin (NED, m) and R_nb at time t; the flag is "foot flat".
    /// In a foot-flat phase (or a rest) at `t`: the third value of [`Reference::pose`].
    pub(super) fn flat_at(&self, t: f64) -> bool {
        matches!(self.seg_at(t).phase, Phase::Rest | Phase::Flat)
    }

    pub(super) fn pose(&self, t: f64) -> (Vector3<f64>, Rotation3<f64>, bool) {
        let s = self.seg_at(t);
        let u = ((t - s.t0) / (s.t1 - s.t0)).clamp(0.0, 1.0);
        let (ths, tto) = (
            self.p.heel_strike_pitch_deg.to_radians(),
            self.p.toe_off_pitch().to_radians(),
        );
        let (ihs, ito) = (
            self.p.heel_strike_inversion_deg.to_radians(),
            self.p.toe_off_inversion_deg.to_radians(),
        );
        match s.phase {
            Phase::Rest | Phase::Flat => {
                let (mut p, r) = self.flat_pose(s.i);
                let (a, b) = (self.p.stance_tremor_m, self.p.stance_rocking_rad);
                let mut rr = r;
                if s.phase == Phase::Flat && (a > 0.0 || b > 0.0) {
                    // Residual stance motion, faded in and out over the phase.
                    let w = (std::f64::consts::PI * u).psin().powi(2);
                    let osc = |k: usize| {
                        (std::f64::consts::TAU * self.tremor[k].0 * t + self.tremor[k].1).psin()
                    };
                    p += Vector3::new(osc(0), osc(1), 0.3 * osc(2)) * (a * w);
                    let q = math::quat_exp(&(Vector3::new(osc(3), osc(4), osc(5)) * (b * w)));
                    rr = Rotation3::from_matrix_unchecked(math::dcm_unit(&q)) * r;
                }
                (p, rr, true)
            }
            Phase::Loading => {
                let w = 1.0 - min_jerk(u);
                let (p, r) = self.pivot(s.i, &HEEL, ths * w, ihs * w);
                (p, r, false)
            }
            Phase::HeelOff => {
                let (p, r) = self.roll_on_toe(s.i, tto * min_jerk(u), ito * min_jerk(u));
                (p, r, false)
            }
            Phase::Swing => {
                let (pa, _) = self.roll_on_toe(s.i, tto, ito);
                let (pb, _) = self.pivot(s.i + 1, &HEEL, ths, ihs);
                let m = min_jerk(u);
                let dur = s.t1 - s.t0;
                let mut p = pa + (pb - pa) * m;
                // Up or down a step: the height changes in the first part of the swing, so the
                // toe clears the step's edge before it gets there.
                let dh = self.fp[s.i + 1].d_m - self.fp[s.i].d_m;
                if dh != 0.0 {
                    // Up a step the toe starts a few millimetres from the riser: it lifts
                    // before it goes forward, as a climber's foot does.
                    let d = pb - pa;
                    let mh =
                        min_jerk(((u - STEP_LIFT_DELAY) / (1.0 - STEP_LIFT_DELAY)).clamp(0.0, 1.0));
                    p.x = pa.x + d.x * mh;
                    p.y = pa.y + d.y * mh;
                    p.z += dh * (min_jerk((u / STEP_RISE_FRACTION).min(1.0)) - m);
                }
                let bump = (std::f64::consts::PI * u).psin().powi(2);
                p.z -= self.p.foot_clearance_m * bump;
                p.z += self.p.impact_speed() * dur * u * u * (u - 1.0);
                let dyaw = wrap(self.fp[s.i + 1].yaw_rad - self.fp[s.i].yaw_rad);
                let heading = self.fp[s.i].yaw_rad + dyaw * m;
                // Outward (to the right of the heading, for a right foot).
                p += Vector3::new(-heading.psin(), heading.pcos(), 0.0)
                    * (self.p.lateral_sway_m * bump);
                let pitch = swing_pitch(tto, ths, u);
                let yaw = self.foot_yaw(s.i) + dyaw * m + self.p.swing_yaw_deg.to_radians() * bump;
                let r = rot(yaw, pitch, ito + (ihs - ito) * m);
                (p, r, false)
            }
        }
    }
}
