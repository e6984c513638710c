//! What a run's summary needs of its inputs and outputs, gathered one sample at a time
//! ([`Stats`]), and the summary it gives.

use nalgebra::Vector3;
use zupt_core::checks::Accumulator;
use zupt_core::config::Config;
use zupt_core::strides::{Stride, StrideTracker};
use zupt_core::{metrics, ImuSample, Output};

use super::summary::{RunChecks, RunSummary, StrideSummary, StrideTruth};
use super::PLOT_POINTS;

/// Estimated and true positions of an input with ground truth, and the filter's position σ
/// (m, NED).
#[derive(Debug, Clone, Default)]
pub struct TruthTrack {
    /// Estimated positions, one per output.
    pub est: Vec<Vector3<f64>>,
    /// True positions, one per input sample.
    pub truth: Vec<Vector3<f64>>,
    /// The filter's position σ, one per output.
    pub std: Vec<Vector3<f64>>,
    /// Output times (s), one per output.
    pub t_s: Vec<f64>,
}

/// Distance from the start (m) of the truth's point whose direction aligns the estimate's
/// heading with the truth's (PyShoe's `compute_error`: 0.8 m).
pub const ARMSE_ALIGN_M: f64 = 0.8;

/// One `--plot` point: time (s), position NED (m), stance.
pub type PlotPoint = (f64, Vector3<f64>, bool);

/// Points of the `--plot` pictures, at most [`PLOT_POINTS`] (north, east, down in m).
#[derive(Debug, Clone, Default)]
pub struct PlotPoints {
    /// Take every `stride`-th output.
    pub stride: u64,
    /// (t_s, position NED m, stance).
    pub points: Vec<PlotPoint>,
}

/// What a run's summary needs of its inputs and outputs, gathered one at a time.
#[derive(Debug, Clone)]
pub struct Stats {
    /// The sanity report's accumulator.
    pub checks: Accumulator,
    /// Outputs.
    pub outputs: usize,
    /// First and last output time (s) and position (m, NED).
    pub first: Option<(f64, Vector3<f64>)>,
    /// The last output.
    pub last: Option<(f64, Vector3<f64>)>,
    /// Estimated and true positions, kept when the input has ground truth.
    pub truth: Option<TruthTrack>,
    /// The `--plot` points, when asked for.
    pub plot: Option<PlotPoints>,
    /// Where the filter was aligned (samples held before it are left out of the truth's
    /// metrics).
    pub aligned: Option<zupt_core::navigator::Alignment>,
    /// The strides of the track so far.
    pub strides: StrideTracker,
    /// The strides completed so far.
    pub stride_rows: Vec<Stride>,
    /// The outputs at a simulated walk's checkpoint times, when asked for.
    pub at_times: Option<crate::checkpoints::AtTimes>,
    /// Every output, when the caller keeps the trajectory in memory.
    pub kept: Option<Vec<Output>>,
}

impl Stats {
    /// Statistics for `n` samples at a mean interval of `mean_dt` (s); stance gaps longer than
    /// `max_gap_s` (s) are warnings.
    pub fn new(n: usize, mean_dt: f64, max_gap_s: f64, truth: bool, plot: bool) -> Self {
        Self {
            checks: Accumulator::new(mean_dt, n, max_gap_s),
            outputs: 0,
            first: None,
            last: None,
            truth: truth.then(|| TruthTrack {
                est: Vec::with_capacity(n),
                truth: Vec::with_capacity(n),
                std: Vec::with_capacity(n),
                t_s: Vec::with_capacity(n),
            }),
            plot: plot.then(|| PlotPoints {
                stride: (n / PLOT_POINTS).max(1) as u64,
                points: Vec::new(),
            }),
            aligned: None,
            strides: StrideTracker::new(),
            stride_rows: Vec::new(),
            at_times: None,
            kept: None,
        }
    }

    /// Every stride of the track, the last one (a record that ends in stance) included.
    pub fn all_strides(&self) -> Vec<Stride> {
        self.strides_and_phases().0
    }

    /// [`Self::all_strides`] and the stance phases they run between: the tracker finished, so
    /// a record that ends in stance counts its last phase.
    fn strides_and_phases(&self) -> (Vec<Stride>, u64) {
        let mut rows = self.stride_rows.clone();
        let mut tracker = self.strides.clone();
        tracker.finish(|s| rows.push(*s));
        (rows, tracker.phases())
    }

    /// The next input sample (SI, body frame) and its true position, if any.
    pub fn input(&mut self, s: &ImuSample, truth_pos_m: Option<Vector3<f64>>) {
        self.checks.push_sample(s);
        if let (Some(tr), Some(p)) = (self.truth.as_mut(), truth_pos_m) {
            tr.truth.push(p);
        }
    }

    /// The next output.
    pub fn output(&mut self, o: &Output) {
        self.checks.push_stance(o.t_s, o.stance);
        let p = o.state.pos_m;
        if self.first.is_none() {
            self.first = Some((o.t_s, p));
        }
        self.last = Some((o.t_s, p));
        self.outputs += 1;
        if let Some(at) = self.at_times.as_mut() {
            at.push(o);
        }
        if let Some(k) = self.kept.as_mut() {
            k.push(*o);
        }
        if let Some(tr) = self.truth.as_mut() {
            tr.est.push(p);
            tr.std.push(o.pos_std_m);
            tr.t_s.push(o.t_s);
        }
        let rows = &mut self.stride_rows;
        self.strides
            .push(o.t_s, p.into(), o.euler_rad.z, o.stance, |s| rows.push(*s));
        if let Some(pl) = self.plot.as_mut() {
            if o.index.is_multiple_of(pl.stride) {
                pl.points.push((o.t_s, p, o.stance));
            }
        }
    }

    /// The summary object (the `--summary-json` object); `warnings` are the reader's.
    pub fn summary(&self, cfg: &Config, warnings: Vec<String>, variant: u8) -> RunSummary {
        let first = self.first.map(|x| x.1).unwrap_or_default();
        let last = self.last.map(|x| x.1).unwrap_or_default();
        let (eh, ev) = metrics::end_error(&first, &last);
        let mut warnings = warnings;
        warnings.extend(self.aligned.and_then(|a| a.warning()));
        let stand = self.aligned.and_then(|a| a.stand_message());
        if let Some((true, w)) = &stand {
            warnings.push(w.clone());
        }
        let mut checks = self.checks.clone().finish(cfg, warnings);
        if let Some((false, n)) = stand {
            checks.notes.push(n);
        }
        let (strides, phases) = self.strides_and_phases();
        let held = self.aligned.filter(|a| a.held > 0);
        let mut j = RunSummary {
            variant,
            samples: self.outputs,
            duration_s: self.last.map_or(0.0, |x| x.0) - self.first.map_or(0.0, |x| x.0),
            stance_fraction: checks.stance_fraction,
            end_error_horizontal_m: eh,
            end_error_vertical_m: ev,
            end_position_ned_m: [last.x, last.y, last.z],
            detector: cfg.detector.kind,
            detector_threshold: cfg.detector.threshold,
            stance_count: checks.stance_count,
            longest_stance_gap_s: checks.longest_stance_gap_s,
            warnings: checks.warnings.clone(),
            checks: RunChecks {
                checks,
                held_samples: held.map(|a| a.held),
                aligned_at_s: held.map(|a| a.t_s),
                duplicate_rows: None,
                filled_samples: None,
                filled_gaps: None,
            },
            strides: stride_summary(&strides, phases),
            armse_2d_m: None,
            truth_consistency: None,
            distance_m: None,
            checkpoint_rms_horizontal_m: None,
            checkpoint_rms_height_m: None,
            checkpoint_rms_yaw_deg: None,
            end_error_to_truth_horizontal_m: None,
            end_error_to_truth_vertical_m: None,
        };
        if let Some(tr) = &self.truth {
            // Over the navigated samples: those held before the alignment are not a track.
            let from = self.aligned.map_or(0, |a| a.held as usize);
            fn cut(v: &[Vector3<f64>], from: usize) -> &[Vector3<f64>] {
                &v[from.min(v.len())..]
            }
            let (est, truth, std) = (cut(&tr.est, from), cut(&tr.truth, from), cut(&tr.std, from));
            // As PyShoe's `compute_error`: the estimate's (n, e) against the truth's (x, y)
            // directly. (Mirroring e, as if the Vicon frame were z-up with x-y of opposite
            // handedness, gives 1.01 m on the PyShoe walk instead of 0.025 m: the frames share
            // their handedness.)
            j.armse_2d_m = metrics::armse_2d(est, truth, ARMSE_ALIGN_M);
            // Can the filter's σ be trusted on this walk: its horizontal NEES against the truth.
            j.truth_consistency = metrics::horizontal_consistency(est, std, truth, ARMSE_ALIGN_M);
            j.strides.truth = stride_truth(&strides, tr);
        }
        j
    }
}

/// The summary's `strides`: counts and the median of each column of
/// [`zupt_core::strides::STRIDE_CSV_HEADER`] but the times.
fn stride_summary(strides: &[Stride], phases: u64) -> StrideSummary {
    let names = zupt_core::strides::STRIDE_CSV_HEADER.split(',');
    let mut median = std::collections::BTreeMap::new();
    for (i, name) in names.enumerate().skip(2) {
        let m = metrics::median(strides.iter().map(|s| s.values()[i]).collect());
        median.insert(name.to_string(), m);
    }
    StrideSummary {
        count: strides.len(),
        stance_phases: phases,
        median,
        truth: None,
    }
}

/// The strides against the truth: the same strides' length and height change from the true
/// positions at `t_start_s` and `t_end_s`. Strides that start before the alignment (the held
/// samples) are left out. `None` without a stride.
fn stride_truth(strides: &[Stride], tr: &TruthTrack) -> Option<StrideTruth> {
    let at = |t: f64| -> Option<Vector3<f64>> {
        let k = tr.t_s.partition_point(|&x| x < t);
        let k = if k > 0 && (k == tr.t_s.len() || t - tr.t_s[k - 1] < tr.t_s[k] - t) {
            k - 1
        } else {
            k
        };
        tr.truth.get(k).copied()
    };
    let (mut len_err, mut rel_err, mut dh_err, mut lengths) = (vec![], vec![], vec![], vec![]);
    for s in strides {
        let (Some(a), Some(b)) = (at(s.t_start_s), at(s.t_end_s)) else {
            continue;
        };
        let true_len = (b - a).xy().norm();
        len_err.push((s.length_m - true_len).abs());
        if true_len > 0.1 {
            rel_err.push((s.length_m - true_len).abs() / true_len);
        }
        // The truth's z is up (the Vicon frame), the estimate's height change too.
        dh_err.push((s.height_change_m - (b.z - a.z)).abs());
        lengths.push(true_len);
    }
    if len_err.is_empty() {
        return None;
    }
    Some(StrideTruth {
        count: len_err.len(),
        length_median_m: metrics::median(lengths),
        length_abs_error_median_m: metrics::median(len_err),
        length_rel_error_median: metrics::median(rel_err),
        height_change_abs_error_median_m: metrics::median(dh_err),
    })
}
