//! Per-stride gait parameters from the estimated track and its stance decisions.
//!
//! A stride runs from the middle of one stance phase to the middle of the next (the foot is
//! at rest at both ends, so the two positions are the filter's best). The detector can split
//! one foot-flat into fragments a few samples apart; stance samples closer than
//! [`MIN_SWING_S`] are one phase, and a phase shorter than [`MIN_STANCE_S`] is no foot-flat
//! (it stays part of the swing), so fragments never make extra strides.
//!
//! [`StrideTracker`] takes the outputs one at a time, in memory bounded whatever the record's
//! length: the samples of a phase and of a swing are kept at most [`MAX_POINTS`] at a time
//! (every second one dropped when full, so a stand of hours is thinned, not held).
//!
//! Heights are up (−d of NED); the sideways direction is to the right of the line from one
//! stance to the next, looking along it.
//!
//! ```
//! use zupt_core::strides::{Stride, StrideTracker};
//! let mut t = StrideTracker::new();
//! let mut out: Vec<Stride> = Vec::new();
//! // 0.5 s stance, 0.6 s swing moving 1.2 m north with a 0.1 m arc, 0.5 s stance, at 100 Hz
//! for k in 0..160 {
//!     let ts = k as f64 * 0.01;
//!     let (stance, s) = match ts {
//!         t if t < 0.5 => (true, 0.0),
//!         t if t < 1.1 => (false, (t - 0.5) / 0.6),
//!         _ => (true, 1.0),
//!     };
//!     let up = 0.1 * (std::f64::consts::PI * s).sin();
//!     t.push(ts, [1.2 * s, 0.0, -up], 0.0, stance, |s| out.push(*s));
//! }
//! t.finish(|s| out.push(*s));
//! assert_eq!(out.len(), 1);
//! assert!((out[0].length_m - 1.2).abs() < 1e-9);
//! assert!((out[0].clearance_m - 0.1).abs() < 2e-3);
//! ```

use crate::metrics::wrap_pi;

/// Shortest swing (s): stance samples closer than this are one stance phase. A human swing
/// lasts 0.3 s (sprinting) to over 1 s; detector fragments of one foot-flat lie a few tens of
/// milliseconds apart.
pub const MIN_SWING_S: f64 = 0.15;

/// Shortest stance phase (s) that counts as a foot-flat: running's shortest stances last about
/// 0.1 s, of which a detector declares a part; a phase of a sample or two inside a swing is a
/// false detection.
pub const MIN_STANCE_S: f64 = 0.03;

/// Most points a phase or a swing keeps (every second one dropped when full).
pub const MAX_POINTS: usize = 4096;

/// The CSV header of `zupt run --strides` (one row per [`Stride`], columns in its order).
pub const STRIDE_CSV_HEADER: &str = "t_start_s,t_end_s,length_m,duration_s,speed_m_s,stance_s,swing_s,turn_deg,clearance_m,lateral_m,height_change_m";

/// One stride, from the middle of a stance phase to the middle of the next.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Stride {
    /// Middle of the first stance phase (s).
    pub t_start_s: f64,
    /// Middle of the second stance phase (s).
    pub t_end_s: f64,
    /// Horizontal distance between the foot's positions at the two times (m).
    pub length_m: f64,
    /// `t_end_s − t_start_s` (s).
    pub duration_s: f64,
    /// `length_m / duration_s` (m/s).
    pub speed_m_s: f64,
    /// Stance time within the stride: the second half of the first phase and the first half of
    /// the second (s).
    pub stance_s: f64,
    /// Time between the two phases (s).
    pub swing_s: f64,
    /// Change of heading (yaw, wrapped to ±180°; deg, positive clockwise seen from above).
    pub turn_deg: f64,
    /// Highest point of the swing above the straight line between the two stance positions (m).
    pub clearance_m: f64,
    /// Largest horizontal excursion from that line (m; positive to the right, negative to the
    /// left, the side of the larger one).
    pub lateral_m: f64,
    /// Height of the second stance position above the first (m).
    pub height_change_m: f64,
}

impl Stride {
    /// The row's values in [`STRIDE_CSV_HEADER`]'s order.
    pub fn values(&self) -> [f64; 11] {
        [
            self.t_start_s,
            self.t_end_s,
            self.length_m,
            self.duration_s,
            self.speed_m_s,
            self.stance_s,
            self.swing_s,
            self.turn_deg,
            self.clearance_m,
            self.lateral_m,
            self.height_change_m,
        ]
    }
}

/// A sample of the track: time (s), position NED (m), yaw (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Point {
    t_s: f64,
    pos_m: [f64; 3],
    yaw_rad: f64,
}

/// Points thinned to at most [`MAX_POINTS`]: when full, every second one is dropped and only
/// every `step`-th new one is kept.
#[derive(Debug, Clone, Default)]
struct Thinned {
    points: Vec<Point>,
    step: u64,
    seen: u64,
}

impl Thinned {
    fn push(&mut self, p: Point) {
        let step = self.step.max(1);
        if self.seen.is_multiple_of(step) {
            if self.points.len() >= MAX_POINTS {
                let mut k = 0;
                self.points.retain(|_| {
                    k += 1;
                    k % 2 == 1
                });
                self.step = step * 2;
            }
            self.points.push(p);
        }
        self.seen += 1;
    }

    fn append(&mut self, other: &Thinned) {
        for p in &other.points {
            self.push(*p);
        }
    }

    fn clear(&mut self) {
        self.points.clear();
        self.step = 1;
        self.seen = 0;
    }
}

/// A stance phase being gathered.
#[derive(Debug, Clone, Default)]
struct Phase {
    t0_s: f64,
    t1_s: f64,
    points: Thinned,
}

/// A finished stance phase: its ends (s) and the foot at its middle.
#[derive(Debug, Clone, Copy)]
struct Done {
    t0_s: f64,
    t1_s: f64,
    mid: Point,
}

impl Phase {
    fn done(&self) -> Done {
        let tm = 0.5 * (self.t0_s + self.t1_s);
        let mid = *self
            .points
            .points
            .iter()
            .min_by(|a, b| (a.t_s - tm).abs().total_cmp(&(b.t_s - tm).abs()))
            .expect("a phase has a point");
        Done {
            t0_s: self.t0_s,
            t1_s: self.t1_s,
            mid: Point { t_s: tm, ..mid },
        }
    }
}

/// Cuts a stream of outputs into strides ([`Stride`]); see the module docs.
#[derive(Debug, Clone, Default)]
pub struct StrideTracker {
    /// The stance phase in progress (it may still be extended by a fragment).
    cur: Option<Phase>,
    /// Swing samples after `cur`'s last stance sample.
    pending: Thinned,
    /// The last finished phase.
    prev: Option<Done>,
    /// Swing samples since `prev`.
    swing: Thinned,
    /// Stance phases found (after merging fragments).
    phases: u64,
}

impl StrideTracker {
    /// An empty tracker.
    pub fn new() -> Self {
        Self::default()
    }

    /// Stance phases found so far (fragments merged, false detections left out).
    pub fn phases(&self) -> u64 {
        self.phases
    }

    /// The next output: time (s), position NED (m), yaw (rad), stance; `sink` receives a stride
    /// when one is complete.
    pub fn push(
        &mut self,
        t_s: f64,
        pos_m: [f64; 3],
        yaw_rad: f64,
        stance: bool,
        mut sink: impl FnMut(&Stride),
    ) {
        let p = Point {
            t_s,
            pos_m,
            yaw_rad,
        };
        if stance {
            match self.cur.as_mut() {
                Some(c) if t_s - c.t1_s < MIN_SWING_S => {
                    // A fragment of the same foot-flat: the gap was stance too.
                    c.points.append(&self.pending);
                    self.pending.clear();
                    c.t1_s = t_s;
                    c.points.push(p);
                }
                _ => {
                    self.close(&mut sink);
                    let mut c = Phase {
                        t0_s: t_s,
                        t1_s: t_s,
                        ..Phase::default()
                    };
                    c.points.push(p);
                    self.cur = Some(c);
                }
            }
        } else {
            self.pending.push(p);
            if self
                .cur
                .as_ref()
                .is_some_and(|c| t_s - c.t1_s >= MIN_SWING_S)
            {
                self.close(&mut sink);
            }
        }
    }

    /// End of the stream: a record that ends in stance closes its last stride.
    pub fn finish(&mut self, mut sink: impl FnMut(&Stride)) {
        self.close(&mut sink);
    }

    /// Finish the phase in progress, if any: a stride from the previous one, or, for a phase
    /// too short to be a foot-flat, its samples back into the swing.
    fn close(&mut self, sink: &mut impl FnMut(&Stride)) {
        let Some(c) = self.cur.take() else {
            self.swing.append(&self.pending);
            self.pending.clear();
            return;
        };
        if c.t1_s - c.t0_s < MIN_STANCE_S {
            self.swing.append(&c.points);
            self.swing.append(&self.pending);
            self.pending.clear();
            return;
        }
        let d = c.done();
        self.phases += 1;
        if let Some(a) = self.prev {
            sink(&stride(&a, &d, &self.swing.points));
        }
        self.prev = Some(d);
        self.swing.clear();
        self.swing.append(&self.pending);
        self.pending.clear();
    }
}

/// The stride from phase `a` to phase `b` over the swing samples between them.
fn stride(a: &Done, b: &Done, swing: &[Point]) -> Stride {
    let (pa, pb) = (a.mid.pos_m, b.mid.pos_m);
    let (dn, de) = (pb[0] - pa[0], pb[1] - pa[1]);
    let len2 = dn * dn + de * de;
    let length_m = len2.sqrt();
    let (ha, hb) = (-pa[2], -pb[2]);
    let duration_s = b.mid.t_s - a.mid.t_s;
    let swing_s = b.t0_s - a.t1_s;
    let (mut clearance_m, mut lateral_m) = (0.0f64, 0.0f64);
    for p in swing {
        let (rn, re) = (p.pos_m[0] - pa[0], p.pos_m[1] - pa[1]);
        // Where along the line: by the horizontal projection, or by time for a stride on the
        // spot (shorter than 1 cm).
        let s = if length_m > 0.01 {
            ((rn * dn + re * de) / len2).clamp(0.0, 1.0)
        } else {
            ((p.t_s - a.mid.t_s) / duration_s).clamp(0.0, 1.0)
        };
        clearance_m = clearance_m.max(-p.pos_m[2] - (ha + s * (hb - ha)));
        if length_m > 0.01 {
            // Right of the direction (dn, de) in NED: (−de, dn) · r / |d|.
            let side = (-de * rn + dn * re) / length_m;
            if side.abs() > lateral_m.abs() {
                lateral_m = side;
            }
        }
    }
    Stride {
        t_start_s: a.mid.t_s,
        t_end_s: b.mid.t_s,
        length_m,
        duration_s,
        speed_m_s: length_m / duration_s,
        stance_s: duration_s - swing_s,
        swing_s,
        turn_deg: wrap_pi(b.mid.yaw_rad - a.mid.yaw_rad).to_degrees(),
        clearance_m,
        lateral_m,
        height_change_m: hb - ha,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::portable::Portable;

    /// `n` strides of `len` m north at 100 Hz: 0.5 s stance, 0.6 s swing; `split` breaks each
    /// stance into fragments 3 samples apart.
    fn walk(n: usize, len: f64, split: bool) -> (Vec<Stride>, u64) {
        let mut t = StrideTracker::new();
        let mut out = Vec::new();
        let mut k = 0u64;
        let mut step = |t_s: f64, x: f64, up: f64, yaw: f64, st: bool, t: &mut StrideTracker| {
            t.push(t_s, [x, 0.02 * up, -up], yaw, st, |s| out.push(*s));
        };
        for i in 0..=n {
            for j in 0..50 {
                let st = !(split && (j % 12 == 5 || j % 12 == 6));
                step(
                    k as f64 * 0.01,
                    i as f64 * len,
                    0.0,
                    i as f64 * 0.1,
                    st,
                    &mut t,
                );
                k += 1;
            }
            if i < n {
                for j in 0..60 {
                    let s = (j as f64 + 0.5) / 60.0;
                    let up = 0.12 * (std::f64::consts::PI * s).psin();
                    step(
                        k as f64 * 0.01,
                        (i as f64 + s) * len,
                        up,
                        i as f64 * 0.1,
                        false,
                        &mut t,
                    );
                    k += 1;
                }
            }
        }
        t.finish(|s| out.push(*s));
        (out, t.phases())
    }

    /// A walk of n strides gives n strides of its length, duration and swing, and splitting
    /// each foot-flat into fragments changes nothing.
    #[test]
    fn fragments_do_not_make_strides() {
        for split in [false, true] {
            let (s, phases) = walk(5, 1.3, split);
            assert_eq!(s.len(), 5, "split {split}");
            assert_eq!(phases, 6);
            for x in &s {
                assert!((x.length_m - 1.3).abs() < 1e-9);
                assert!((x.duration_s - 1.1).abs() < 1e-9, "{}", x.duration_s);
                assert!((x.swing_s - 0.61).abs() < 1e-9, "{}", x.swing_s);
                assert!((x.stance_s + x.swing_s - x.duration_s).abs() < 1e-12);
                assert!((x.speed_m_s - 1.3 / 1.1).abs() < 1e-9);
                assert!((x.turn_deg - 0.1f64.to_degrees()).abs() < 1e-9);
                assert!((x.clearance_m - 0.12).abs() < 1e-3, "{}", x.clearance_m);
                // east of a northward line is to its right
                assert!((x.lateral_m - 0.0024).abs() < 1e-4, "{}", x.lateral_m);
                assert!(x.height_change_m.abs() < 1e-12);
            }
        }
    }

    /// A one-sample stance inside a swing is no foot-flat: it makes no stride.
    #[test]
    fn a_lone_stance_sample_in_a_swing_is_ignored() {
        let mut t = StrideTracker::new();
        let mut out = Vec::new();
        for k in 0..300 {
            let ts = k as f64 * 0.01;
            let st = !(0.5..2.0).contains(&ts) || k == 120;
            let x = (ts - 0.5).clamp(0.0, 1.5);
            t.push(ts, [x, 0.0, 0.0], 0.0, st, |s| out.push(*s));
        }
        t.finish(|s| out.push(*s));
        assert_eq!(out.len(), 1);
        assert!((out[0].length_m - 1.5).abs() < 1e-9);
    }

    /// A stand of a million samples is thinned, not held, and still ends one stride.
    #[test]
    fn a_long_stand_is_bounded() {
        let mut t = StrideTracker::new();
        let mut out = Vec::new();
        for k in 0..1_000_000u64 {
            t.push(k as f64 * 0.001, [0.0; 3], 0.0, true, |s| out.push(*s));
        }
        assert!(t.cur.as_ref().unwrap().points.points.len() <= MAX_POINTS);
        for k in 0..1000u64 {
            let ts = 1000.0 + k as f64 * 0.001;
            t.push(ts, [k as f64 * 1e-3, 0.0, 0.0], 0.0, k > 600, |s| {
                out.push(*s)
            });
        }
        t.finish(|s| out.push(*s));
        assert_eq!(out.len(), 1);
        assert!(
            (out[0].t_start_s - 500.0).abs() < 0.01,
            "{}",
            out[0].t_start_s
        );
    }
}
