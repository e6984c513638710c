//! The summary of a run (`zupt run --summary-json`, `zupt.run(...).summary`), as types.
//!
//! Printed through [`RunSummary::to_json`]: a JSON object with its keys in alphabetical order,
//! the optional ones only when they apply, a number that is not finite as `null`.

use std::collections::BTreeMap;

use serde::Serialize;
use zupt_core::checks::Checks;
use zupt_core::detector::DetectorKind;
use zupt_core::metrics::Consistency;

/// What a run found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    /// The paper's variant (1–7).
    pub variant: u8,
    /// Outputs (one per input sample, filled ones included).
    pub samples: usize,
    /// Time from the first to the last output (s).
    pub duration_s: f64,
    /// Share of samples in stance.
    pub stance_fraction: f64,
    /// Horizontal distance of the end from the start (m): a closed loop's error.
    pub end_error_horizontal_m: f64,
    /// Vertical distance of the end from the start (m).
    pub end_error_vertical_m: f64,
    /// The end position, NED (m).
    pub end_position_ned_m: [f64; 3],
    /// The stance detector.
    pub detector: DetectorKind,
    /// Its threshold γ (the fixed detector's; the adaptive one's configured start).
    pub detector_threshold: f64,
    /// Stance phases detected.
    pub stance_count: usize,
    /// Longest time without stance (s).
    pub longest_stance_gap_s: f64,
    /// What looks wrong, each with its fix.
    pub warnings: Vec<String>,
    /// The sanity report.
    pub checks: RunChecks,
    /// The strides.
    pub strides: StrideSummary,
    /// With ground truth: the 2-D ARMSE (m) after PyShoe's alignment.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub armse_2d_m: Option<f64>,
    /// With ground truth: the filter's horizontal consistency against it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub truth_consistency: Option<Consistency>,
    /// A simulated directory: the walk's distance (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distance_m: Option<f64>,
    /// A simulated directory: RMS horizontal error at the checkpoints (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub checkpoint_rms_horizontal_m: Option<f64>,
    /// A simulated directory: RMS height error at the checkpoints (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub checkpoint_rms_height_m: Option<f64>,
    /// A simulated directory: RMS yaw error at the checkpoints (deg).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub checkpoint_rms_yaw_deg: Option<f64>,
    /// A simulated directory: horizontal error of the end against the truth (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_error_to_truth_horizontal_m: Option<f64>,
    /// A simulated directory: vertical error of the end against the truth (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub end_error_to_truth_vertical_m: Option<f64>,
}

/// The sanity report of a run: [`Checks`] and what the reader repaired.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunChecks {
    /// Rate, jitter, gravity, saturation, stance.
    #[serde(flatten)]
    pub checks: Checks,
    /// Samples held at the start before the alignment window (a record that starts moving).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub held_samples: Option<u64>,
    /// Time of the alignment window's first sample (s), when samples were held.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub aligned_at_s: Option<f64>,
    /// Exact repeats of the row before, dropped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duplicate_rows: Option<usize>,
    /// Samples interpolated in gaps (when lost samples are filled).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub filled_samples: Option<usize>,
    /// Gaps filled.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub filled_gaps: Option<usize>,
}

/// The summary's `strides`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StrideSummary {
    /// Strides.
    pub count: usize,
    /// Stance phases after merging fragments.
    pub stance_phases: u64,
    /// The median of each column of [`zupt_core::strides::STRIDE_CSV_HEADER`] but the times.
    pub median: BTreeMap<String, f64>,
    /// With ground truth: the same strides from the truth.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub truth: Option<StrideTruth>,
}

/// The strides against the truth: the same strides' length and height change from the true
/// positions at their `t_start_s` and `t_end_s`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StrideTruth {
    /// Strides compared.
    pub count: usize,
    /// Median true length (m).
    pub length_median_m: f64,
    /// Median |length error| (m).
    pub length_abs_error_median_m: f64,
    /// Median |length error| over the true length (strides longer than 0.1 m).
    pub length_rel_error_median: f64,
    /// Median |height-change error| (m).
    pub height_change_abs_error_median_m: f64,
}

impl RunSummary {
    /// As JSON: the `--summary-json` object.
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::to_value(self).expect("a summary serialises")
    }

    /// Print the summary's sanity report on stderr in two lines, then its `warnings`, one a line.
    pub fn report_warnings(&self) {
        let j = self;
        let c = &j.checks.checks;
        let b = c.gyro_bias_at_rest_rad_s;
        eprintln!(
            "zupt: checks: {:.2} Hz (jitter {:.1} %), at-rest |f| {:.3} m/s² against g = {:.4}, at-rest rate [{:.4}, {:.4}, {:.4}] rad/s",
            c.rate_hz,
            100.0 * c.jitter_fraction,
            c.gravity_at_rest_m_s2,
            c.gravity_configured_m_s2,
            b[0],
            b[1],
            b[2]
        );
        eprintln!(
            "zupt: checks: stance {:.1} % in {} phases, longest gap {:.2} s, {} warnings",
            100.0 * c.stance_fraction,
            c.stance_count,
            c.longest_stance_gap_s,
            j.warnings.len()
        );
        for n in &c.notes {
            eprintln!("zupt: note: {n}");
        }
        for w in &j.warnings {
            eprintln!("zupt: warning: {w}");
        }
    }
}
