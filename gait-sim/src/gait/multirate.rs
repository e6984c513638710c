//! Multi-rate physics: where the world steps at the fine rate, and the poses between the
//! coarse steps, interpolated back to the fine rate so that the truth stays one uniform stream.
//!
//! The world's states ("knots") come at fine-step indices `j`, one fine step apart inside the
//! impact windows and a coarse step apart elsewhere. Between two knots `b` and `c` the shoe's
//! position and the four components of its attitude quaternion follow a cubic Hermite curve
//! whose tangents are the three-point (non-uniform) derivatives through the neighbouring
//! knots. The curve passes through every knot, is C¹ across them, and reproduces any quadratic
//! motion exactly, so a constant acceleration stays constant across a coarse interval and
//! across a change of rate (no step in velocity, no spike in specific force). Rapier's own
//! velocities are not used as tangents: its symplectic Euler step moves the position by
//! `h v₁`, and a Hermite curve through those positions with `v₀` and `v₁` would saw its
//! acceleration between 4a and −2a every coarse step.

use std::collections::VecDeque;

use ::nalgebra::{SVector, UnitQuaternion, Vector3, Vector4};

use super::reference::{Phase, Reference};
use super::GaitParams;

/// The shoe's state at one physics step.
#[derive(Debug, Clone, Copy)]
pub(super) struct Knot {
    /// Fine-step index: the time is `j / physics_rate_hz`.
    pub(super) j: usize,
    /// Shoe origin, NED (m).
    pub(super) ps: Vector3<f64>,
    /// Shoe attitude.
    pub(super) qs: UnitQuaternion<f64>,
    /// A pad touches the ground.
    pub(super) contact: bool,
}

/// Three-point derivative (per fine step) at `x[at]` through the points `(t[k], x[k])`, exact
/// for quadratics on any spacing.
fn three_point<const D: usize>(t: [f64; 3], x: [SVector<f64, D>; 3], at: usize) -> SVector<f64, D> {
    let (h0, h1) = (t[1] - t[0], t[2] - t[1]);
    let w = match at {
        0 => [
            -(2.0 * h0 + h1) / (h0 * (h0 + h1)),
            (h0 + h1) / (h0 * h1),
            -h0 / (h1 * (h0 + h1)),
        ],
        1 => [
            -h1 / (h0 * (h0 + h1)),
            (h1 - h0) / (h0 * h1),
            h0 / (h1 * (h0 + h1)),
        ],
        _ => [
            h1 / (h0 * (h0 + h1)),
            -(h0 + h1) / (h0 * h1),
            (2.0 * h1 + h0) / (h1 * (h0 + h1)),
        ],
    };
    x[0] * w[0] + x[1] * w[1] + x[2] * w[2]
}

/// Tangents (per fine step) at `b` and `c` of the interval `b → c` from its neighbours `a`
/// (before) and `d` (after), either of which may be missing at the ends of the walk.
fn tangents<const D: usize>(
    t: [Option<f64>; 4],
    x: [Option<SVector<f64, D>>; 4],
) -> (SVector<f64, D>, SVector<f64, D>) {
    let (tb, tc) = (t[1].unwrap_or(0.0), t[2].unwrap_or(0.0));
    let (xb, xc) = (
        x[1].unwrap_or_else(SVector::zeros),
        x[2].unwrap_or_else(SVector::zeros),
    );
    let chord = (xc - xb) / (tc - tb);
    let mb = match (t[0].zip(x[0]), t[3].zip(x[3])) {
        (Some((ta, xa)), _) => three_point([ta, tb, tc], [xa, xb, xc], 1),
        (None, Some((td, xd))) => three_point([tb, tc, td], [xb, xc, xd], 0),
        (None, None) => chord,
    };
    let mc = match (t[3].zip(x[3]), t[0].zip(x[0])) {
        (Some((td, xd)), _) => three_point([tb, tc, td], [xb, xc, xd], 1),
        (None, Some((ta, xa))) => three_point([ta, tb, tc], [xa, xb, xc], 2),
        (None, None) => chord,
    };
    (mb, mc)
}

/// The cubic Hermite curve on `b → c` at fraction `s` of the interval of `h` fine steps.
fn hermite<const D: usize>(
    xb: &SVector<f64, D>,
    mb: &SVector<f64, D>,
    xc: &SVector<f64, D>,
    mc: &SVector<f64, D>,
    h: f64,
    s: f64,
) -> SVector<f64, D> {
    let (s2, s3) = (s * s, s * s * s);
    xb * (2.0 * s3 - 3.0 * s2 + 1.0)
        + mb * (h * (s3 - 2.0 * s2 + s))
        + xc * (3.0 * s2 - 2.0 * s3)
        + mc * (h * (s3 - s2))
}

/// The shoe's origin and attitude at every fine step strictly between knots `b` and `c`
/// (`k[1]`, `k[2]`), given their neighbours `k[0]` and `k[3]` if they exist, appended to `out`
/// with `b`'s contact (the world finds contacts only when it steps).
fn between(k: [Option<&Knot>; 4], out: &mut Released) {
    let (Some(b), Some(c)) = (k[1], k[2]) else {
        return;
    };
    let t = k.map(|x| x.map(|x| x.j as f64));
    let ps = k.map(|x| x.map(|x| x.ps));
    // The quaternion's components, each neighbour on b's hemisphere (q and −q are one
    // attitude; the curve must not pass through zero between them).
    let qb = b.qs.into_inner().coords;
    let qv = k.map(|x| {
        x.map(|x| {
            let q: Vector4<f64> = x.qs.into_inner().coords;
            if q.dot(&qb) < 0.0 {
                -q
            } else {
                q
            }
        })
    });
    let (pmb, pmc) = tangents(t, ps);
    let (qmb, qmc) = tangents(t, qv);
    let h = (c.j - b.j) as f64;
    let (pb, pc) = (b.ps, c.ps);
    let (qvb, qvc) = (qv[1].unwrap_or(qb), qv[2].unwrap_or(qb));
    out.extend((b.j + 1..c.j).map(|j| {
        let s = (j - b.j) as f64 / h;
        let p = hermite(&pb, &pmb, &pc, &pmc, h, s);
        let q = hermite(&qvb, &qmb, &qvc, &qmc, h, s);
        let q = UnitQuaternion::from_quaternion(::nalgebra::Quaternion::from(q));
        (j, p, q, b.contact)
    }));
}

/// The fine-rate windows of a walk (s), sorted: around each planned heel strike (the start
/// of a loading phase) and each planned toe off (the start of a swing).
pub(super) fn windows(reference: &Reference, p: &GaitParams) -> Vec<(f64, f64)> {
    let mut w: Vec<(f64, f64)> = reference
        .segs
        .iter()
        .filter_map(|s| match s.phase {
            Phase::Loading => Some((
                s.t0 - p.heel_strike_window_s[0],
                s.t0 + p.heel_strike_window_s[1],
            )),
            Phase::Swing => Some((s.t0 - p.toe_off_window_s[0], s.t0 + p.toe_off_window_s[1])),
            _ => None,
        })
        .collect();
    w.sort_by(|a, b| a.0.total_cmp(&b.0));
    w
}

/// Which step the world takes next: fine inside the windows, coarse outside.
#[derive(Debug, Clone)]
pub(super) struct Schedule {
    /// Fine steps per coarse step (1: one rate).
    pub(super) ratio: usize,
    /// The windows (s), sorted by start.
    windows: Vec<(f64, f64)>,
    /// The first window that may still lie ahead.
    next: usize,
    /// Fine steps until this time (s), after a contact began or ended outside the windows.
    pub(super) fine_until_s: f64,
    /// The walk's end (s).
    end_s: f64,
}

impl Schedule {
    pub(super) fn new(reference: &Reference, p: &GaitParams) -> Schedule {
        let ratio = p
            .coarse_physics_rate_hz
            .map_or(1, |c| (p.physics_rate_hz / c).round() as usize)
            .max(1);
        Schedule {
            ratio,
            windows: if ratio > 1 {
                windows(reference, p)
            } else {
                Vec::new()
            },
            next: 0,
            fine_until_s: f64::NEG_INFINITY,
            end_s: reference.duration(),
        }
    }

    /// The fine steps the world takes from step `step` (of `n_steps`, `dt` s each, the last
    /// step `last` fine steps long): the largest of the coarse ratio, its halves and 1 that is
    /// at most twice the last step and leaves twice its length free of every window, so that
    /// the rate changes by at most 2 a step on the way in and on the way out.
    pub(super) fn stride(&mut self, step: usize, n_steps: usize, dt: f64, last: usize) -> usize {
        if self.ratio == 1 {
            return 1;
        }
        let t0 = step as f64 * dt;
        if t0 < self.fine_until_s {
            return 1;
        }
        while self.next < self.windows.len() && self.windows[self.next].1 < t0 {
            self.next += 1;
        }
        let mut k = self.ratio.min(2 * last);
        while k > 1 {
            let t1 = (step + 2 * k) as f64 * dt;
            // Windows are sorted by start; any later one that reaches t0 starts after this one.
            let hit = self.windows[self.next..]
                .iter()
                .take_while(|w| w.0 <= t1)
                .any(|w| w.1 >= t0);
            if !hit && step + 2 * k <= n_steps && t1 <= self.end_s {
                return k;
            }
            k = if k == self.ratio {
                k.next_power_of_two() / 2
            } else {
                k / 2
            };
        }
        1
    }
}

/// Knots waiting for their neighbours: an interval `b → c` is interpolated once the knot
/// after `c` exists (or the walk has ended).
#[derive(Debug, Clone, Default)]
pub(super) struct Knots {
    held: VecDeque<Knot>,
}

/// What a knot releases: poses at fine steps, each the shoe's origin and attitude and the
/// contact of the step they belong to.
pub(super) type Released = Vec<(usize, Vector3<f64>, UnitQuaternion<f64>, bool)>;

impl Knots {
    /// Take the next knot; append the fine steps it completes to `out`, in order.
    pub(super) fn push(&mut self, k: Knot, out: &mut Released) {
        if self.held.is_empty() {
            out.push((k.j, k.ps, k.qs, k.contact));
        }
        self.held.push_back(k);
        let n = self.held.len();
        if n >= 3 {
            let a = (n >= 4).then(|| &self.held[n - 4]);
            Self::release(
                out,
                [
                    a,
                    Some(&self.held[n - 3]),
                    Some(&self.held[n - 2]),
                    Some(&self.held[n - 1]),
                ],
            );
        }
        while self.held.len() > 3 {
            self.held.pop_front();
        }
    }

    /// The end of the walk: append the last interval's fine steps to `out`.
    pub(super) fn finish(&mut self, out: &mut Released) {
        let n = self.held.len();
        if n >= 2 {
            let a = (n >= 3).then(|| &self.held[n - 3]);
            Self::release(
                out,
                [a, Some(&self.held[n - 2]), Some(&self.held[n - 1]), None],
            );
        }
        self.held.clear();
    }

    fn release(out: &mut Released, k: [Option<&Knot>; 4]) {
        let (Some(b), Some(c)) = (k[1], k[2]) else {
            return;
        };
        if c.j > b.j + 1 {
            between(k, out);
        }
        out.push((c.j, c.ps, c.qs, c.contact));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn knot(j: usize, f: impl Fn(f64) -> Vector3<f64>, g: impl Fn(f64) -> Vector3<f64>) -> Knot {
        let t = j as f64;
        Knot {
            j,
            ps: f(t),
            qs: UnitQuaternion::from_scaled_axis(g(t)),
            contact: false,
        }
    }

    /// A constant acceleration stays constant across coarse intervals and changes of rate:
    /// the curve reproduces a quadratic exactly, so the truth's second differences show no
    /// seam where the rate changes.
    #[test]
    fn quadratic_motion_is_reproduced_across_rate_changes() {
        let f = |t: f64| Vector3::new(0.5 * 0.3 * t * t - 2.0 * t, 1.0 + 0.01 * t, -0.002 * t * t);
        let g = |_t: f64| Vector3::new(0.1, 0.0, 0.0);
        let js = [0, 8, 16, 17, 18, 19, 27, 35, 36, 44];
        let mut kn = Knots::default();
        let mut got = Vec::new();
        for &j in &js {
            kn.push(knot(j, f, g), &mut got);
        }
        kn.finish(&mut got);
        assert_eq!(got.len(), 45, "every fine step once");
        for (i, (j, p, _, _)) in got.iter().enumerate() {
            assert_eq!(*j, i);
            assert!((p - f(i as f64)).norm() < 1e-12, "step {i}: {p:?}");
        }
    }

    /// The largest attitude error (rad) between knots 8 fine steps apart on a steady pitch
    /// rotation of `w` rad per fine step.
    fn rotation_error(w: f64) -> f64 {
        let f = |_t: f64| Vector3::zeros();
        let g = move |t: f64| Vector3::new(0.0, w * t, 0.0);
        let mut kn = Knots::default();
        let mut got = Vec::new();
        for j in (0..=64).step_by(8) {
            kn.push(knot(j, f, g), &mut got);
        }
        kn.finish(&mut got);
        got.iter()
            .map(|(j, _, q, _)| q.angle_to(&UnitQuaternion::from_scaled_axis(g(*j as f64))))
            .fold(0.0, f64::max)
    }

    /// A steady rotation is followed between the knots to third order: at 10 rad/s (a fast
    /// swing) with 8 kHz fine and 1 kHz coarse steps the attitude error stays below 0.1 µrad,
    /// and halving the rate divides it by about 8.
    #[test]
    fn steady_rotation_is_followed_to_third_order() {
        let w = 10.0 / 8000.0;
        let (e1, e2) = (rotation_error(w), rotation_error(w / 2.0));
        assert!(e1 < 1e-7, "{e1}");
        assert!((6.0..10.0).contains(&(e1 / e2)), "{e1} / {e2}");
    }

    /// Knots one fine step apart pass through unchanged: one rate gives the world's poses bit
    /// for bit.
    #[test]
    fn fine_knots_pass_unchanged() {
        let f = |t: f64| Vector3::new(t.sin(), t * t, 0.3);
        let g = |t: f64| Vector3::new(0.2 * t, -0.1, 0.05 * t);
        let mut kn = Knots::default();
        let mut got = Vec::new();
        for j in 0..10 {
            kn.push(knot(j, f, g), &mut got);
        }
        kn.finish(&mut got);
        for (j, p, q, _) in got {
            let k = knot(j, f, g);
            assert_eq!((p, q), (k.ps, k.qs));
        }
    }
}
