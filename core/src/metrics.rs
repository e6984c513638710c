//! Error metrics: end-point error, PyShoe's ARMSE (its `compute_error`), checkpoint RMS (eqs. 20–21).

use crate::portable::Portable;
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
    let (e0, t0, rot) = heading_alignment(est, truth, align_dist_m)?;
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

/// [`armse_2d`]'s alignment: both tracks' first points and the rotation about z that turns
/// the estimate's heading onto the truth's (`None` for tracks of unequal length, empty, or
/// never `align_dist_m` from the start).
fn heading_alignment(
    est: &[Vector3<f64>],
    truth: &[Vector3<f64>],
    align_dist_m: f64,
) -> Option<(Vector3<f64>, Vector3<f64>, Rotation3<f64>)> {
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
    let ang = dt.y.patan2(dt.x) - de.y.patan2(de.x);
    Some((
        e0,
        t0,
        Rotation3::from_matrix_unchecked(crate::math::rot_z(ang)),
    ))
}

/// The median of `v` (the mean of the two middle values for an even count; NaN when empty).
pub fn median(mut v: Vec<f64>) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// 95 % quantile of χ² with 2 degrees of freedom: `−2 ln 0.05`.
pub const CHI2_2DOF_95: f64 = 5.991_464_547_107_979;

/// How far the filter's own horizontal σ can be trusted against a ground truth: the
/// horizontal NEES `e_n²/σ_n² + e_e²/σ_e²` of every sample (2 for a consistent filter), with
/// the truth brought into the estimate's frame by [`armse_2d`]'s alignment, and `std_m` the
/// filter's σ per sample (north, east, down; m).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Consistency {
    /// Mean horizontal NEES over the samples (2 when the σ are honest).
    pub horizontal_nees_mean: f64,
    /// Share of samples whose error lies inside the σ's 95 % ellipse (0.95 when honest).
    pub inside_95_percent: f64,
    /// Median of the ratio of the horizontal error to the σ's 1-σ radius `√(σ_n² + σ_e²)`.
    pub median_error_over_sigma: f64,
}

/// [`Consistency`] of `est` with σ `std_m` against `truth` (all per sample, m); `None` as
/// for [`armse_2d`] or when `std_m` has another length.
pub fn horizontal_consistency(
    est: &[Vector3<f64>],
    std_m: &[Vector3<f64>],
    truth: &[Vector3<f64>],
    align_dist_m: f64,
) -> Option<Consistency> {
    if std_m.len() != est.len() {
        return None;
    }
    let (e0, t0, rot) = heading_alignment(est, truth, align_dist_m)?;
    let back = rot.inverse();
    let (mut sum, mut inside) = (0.0, 0usize);
    let mut ratios = Vec::with_capacity(est.len());
    for ((e, s), t) in est.iter().zip(std_m).zip(truth) {
        let d = (e - e0) - back * (t - t0);
        let (sn, se) = (s.x.max(1e-12), s.y.max(1e-12));
        let nees = (d.x / sn).powi(2) + (d.y / se).powi(2);
        sum += nees;
        inside += usize::from(nees <= CHI2_2DOF_95);
        ratios.push((d.x * d.x + d.y * d.y).sqrt() / (sn * sn + se * se).sqrt());
    }
    ratios.sort_by(f64::total_cmp);
    let n = est.len();
    let median = if n % 2 == 1 {
        ratios[n / 2]
    } else {
        0.5 * (ratios[n / 2 - 1] + ratios[n / 2])
    };
    Some(Consistency {
        horizontal_nees_mean: sum / n as f64,
        inside_95_percent: inside as f64 / n as f64,
        median_error_over_sigma: median,
    })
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

    /// A track whose horizontal error is exactly one σ on each axis at every sample but the
    /// start and the alignment sample (error 0) has a NEES of 2 per sample, all inside the 95 %
    /// ellipse, and an error of one σ radius: whatever its heading and start against the truth.
    #[test]
    fn errors_of_one_sigma_have_nees_two() {
        let (sigma, n) = (0.3, 101usize);
        let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), 1.0);
        let t0 = Vector3::new(5.0, 3.0, 0.0);
        let (mut est, mut truth, mut std) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..n {
            let path = Vector3::new(0.1 * k as f64, 0.0, 0.0);
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            let d = if k == 0 || k == 8 {
                Vector3::zeros()
            } else {
                Vector3::new(sigma * sign, sigma, 0.0)
            };
            est.push(path + d);
            truth.push(t0 + rot * path);
            std.push(Vector3::new(sigma, sigma, 1.0));
        }
        let c = horizontal_consistency(&est, &std, &truth, 0.8).unwrap();
        assert!(
            (c.horizontal_nees_mean - 2.0 * 99.0 / 101.0).abs() < 1e-9,
            "{c:?}"
        );
        assert_eq!(c.inside_95_percent, 1.0);
        assert!((c.median_error_over_sigma - 1.0).abs() < 1e-9, "{c:?}");
        // three σ on each axis: a NEES of 18, outside the ellipse
        let small: Vec<_> = std.iter().map(|s| s / 3.0).collect();
        let c = horizontal_consistency(&est, &small, &truth, 0.8).unwrap();
        assert!((c.horizontal_nees_mean - 18.0 * 99.0 / 101.0).abs() < 1e-9);
        assert!((c.inside_95_percent - 2.0 / 101.0).abs() < 1e-12);
    }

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
            .map(|k| Vector3::new(k as f64 * 0.05, (k as f64 * 0.1).psin(), 0.0))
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
