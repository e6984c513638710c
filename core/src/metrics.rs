//! Error metrics: end-point error, PyShoe's ARMSE (its `compute_error`), checkpoint RMS (eqs. 20–21).

use nalgebra::{Rotation3, Vector3};

/// Horizontal and vertical distance (m) of `end` from `start`.
pub fn end_error(start: &Vector3<f64>, end: &Vector3<f64>) -> (f64, f64) {
    let d = end - start;
    ((d.x * d.x + d.y * d.y).sqrt(), d.z.abs())
}

/// PyShoe's 2-D ARMSE (m): shift both tracks to start at zero, rotate the estimate about z so
/// that its first point at least `align_dist_m` (PyShoe: 0.8 m) from the start points the same
/// way as the truth's, then average `sqrt((e_x² + e_y²)/2)` over all samples.
/// Both tracks must be in frames of the same handedness (see the caller).
pub fn armse_2d(est: &[Vector3<f64>], truth: &[Vector3<f64>], align_dist_m: f64) -> Option<f64> {
    if est.len() != truth.len() || est.is_empty() {
        return None;
    }
    let e0 = est[0];
    let t0 = truth[0];
    let k = (0..truth.len()).find(|&k| {
        let d = truth[k] - t0;
        (d.x * d.x + d.y * d.y).sqrt() >= align_dist_m
    })?;
    let de = est[k] - e0;
    let dt = truth[k] - t0;
    let ang = dt.y.atan2(dt.x) - de.y.atan2(de.x);
    let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), ang);
    let sum: f64 = est
        .iter()
        .zip(truth)
        .map(|(e, t)| {
            let r = rot * (e - e0);
            let d = t - t0;
            (((r.x - d.x).powi(2) + (r.y - d.y).powi(2)) / 2.0).sqrt()
        })
        .sum();
    Some(sum / est.len() as f64)
}

/// RMS (eq. 20) of the horizontal distance between estimates and reference points.
pub fn rms_horizontal(est: &[Vector3<f64>], reference: &[Vector3<f64>]) -> f64 {
    let n = est.len().max(1) as f64;
    (est.iter()
        .zip(reference)
        .map(|(e, r)| (e.x - r.x).powi(2) + (e.y - r.y).powi(2))
        .sum::<f64>()
        / n)
        .sqrt()
}

/// RMS (eq. 21) of the height (down) error.
pub fn rms_height(est: &[Vector3<f64>], reference: &[Vector3<f64>]) -> f64 {
    let n = est.len().max(1) as f64;
    (est.iter()
        .zip(reference)
        .map(|(e, r)| (e.z - r.z).powi(2))
        .sum::<f64>()
        / n)
        .sqrt()
}

/// Wrap an angle (rad) into (−π, π].
pub fn wrap_pi(a: f64) -> f64 {
    let mut x = a % std::f64::consts::TAU;
    if x > std::f64::consts::PI {
        x -= std::f64::consts::TAU;
    } else if x <= -std::f64::consts::PI {
        x += std::f64::consts::TAU;
    }
    x
}

/// Stance phases of a run and the gaps between them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StanceGaps {
    /// Number of stance phases (maximal runs of stance samples).
    pub count: usize,
    /// Longest time without a stance sample (s): between two phases, or from the first sample
    /// to the first phase, or from the last phase to the last sample.
    pub longest_gap_s: f64,
    /// Every gap longer than the limit given, as (start, end) times (s).
    pub long_gaps: Vec<(f64, f64)>,
}

/// The stance phases of `(t_s, stance)` pairs in time order, and the gaps longer than `max_gap_s` (s).
pub fn stance_gaps(samples: impl IntoIterator<Item = (f64, bool)>, max_gap_s: f64) -> StanceGaps {
    let mut g = GapTracker::new(max_gap_s);
    for (t, st) in samples {
        g.push(t, st);
    }
    g.finish()
}

/// [`stance_gaps`] one sample at a time.
#[derive(Debug, Clone, Default)]
pub struct GapTracker {
    max_gap_s: f64,
    g: StanceGaps,
    gap_start: Option<f64>,
    prev: Option<(f64, bool)>,
}

impl GapTracker {
    /// A tracker reporting gaps longer than `max_gap_s` (s).
    pub fn new(max_gap_s: f64) -> Self {
        Self {
            max_gap_s,
            ..Default::default()
        }
    }

    fn close(&mut self, a: f64, b: f64) {
        let d = b - a;
        self.g.longest_gap_s = self.g.longest_gap_s.max(d);
        if d > self.max_gap_s {
            self.g.long_gaps.push((a, b));
        }
    }

    /// The next sample's time (s) and stance flag.
    pub fn push(&mut self, t: f64, st: bool) {
        match (self.prev, st) {
            (None, false) => self.gap_start = Some(t),
            (Some((_, true)), false) => self.gap_start = self.prev.map(|p| p.0),
            (Some((_, false)), true) => {
                if let Some(a) = self.gap_start.take() {
                    self.close(a, t);
                }
            }
            _ => {}
        }
        if st && self.prev.is_none_or(|p| !p.1) {
            self.g.count += 1;
        }
        self.prev = Some((t, st));
    }

    /// The phases and gaps, the record's end closing an open gap.
    pub fn finish(mut self) -> StanceGaps {
        if let (Some(a), Some((t, false))) = (self.gap_start, self.prev) {
            self.close(a, t);
        }
        self.g
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Phases are counted once each; gaps run from the last stance sample to the next one, and
    /// the record's start and end count as gap ends.
    #[test]
    fn stance_gaps_count_phases_and_measure_gaps() {
        let seq = [
            (0.0, false),
            (1.0, true),
            (2.0, true),
            (3.0, false),
            (9.0, false),
            (10.0, true),
            (11.0, false),
            (12.5, false),
        ];
        let g = stance_gaps(seq, 5.0);
        assert_eq!(g.count, 2);
        assert_eq!(g.longest_gap_s, 8.0);
        assert_eq!(g.long_gaps, vec![(2.0, 10.0)]);
        let none = stance_gaps([(0.0, false), (7.0, false)], 5.0);
        assert_eq!((none.count, none.longest_gap_s), (0, 7.0));
        assert_eq!(none.long_gaps, vec![(0.0, 7.0)]);
        let all = stance_gaps([(0.0, true), (7.0, true)], 5.0);
        assert_eq!((all.count, all.longest_gap_s), (1, 0.0));
    }

    /// A track rotated and shifted relative to the truth has zero ARMSE; a 0.1 m offset after the
    /// start gives 0.1/√2 per sample where it applies.
    #[test]
    fn armse_is_rotation_invariant() {
        let truth: Vec<_> = (0..100)
            .map(|k| Vector3::new(k as f64 * 0.05, (k as f64 * 0.1).sin(), 0.0))
            .collect();
        let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), 1.1);
        let est: Vec<_> = truth
            .iter()
            .map(|t| rot * t + Vector3::new(3.0, -2.0, 0.0))
            .collect();
        assert!(armse_2d(&est, &truth, 0.8).unwrap() < 1e-12);
        let est2: Vec<_> = truth
            .iter()
            .enumerate()
            .map(|(k, t)| {
                if k >= 50 {
                    t + Vector3::new(0.0, 0.1, 0.0)
                } else {
                    *t
                }
            })
            .collect();
        let a = armse_2d(&est2, &truth, 0.8).unwrap();
        assert!((a - 0.5 * 0.1 / 2f64.sqrt()).abs() < 1e-12, "{a}");
    }
}
