//! The stance detector's settings: which detector, its window and threshold, and the
//! adaptive detector's parameters.

use serde::{Deserialize, Serialize};

use crate::detector::DetectorKind;
/// Default of [`AdaptiveParams::min_stance_s`] (s).
pub const MIN_STANCE_S_DEFAULT: f64 = 0.0;

/// Settings of the adaptive detector ([`DetectorKind::Adaptive`]): SHOE's statistic with a
/// threshold from the statistic's own distribution (see [`crate::detector::adaptive`]).
/// None of these values was fitted to a recording; each has the physical reason given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AdaptiveParams {
    /// Window of the statistic as a duration (s); W = round(window_s / Ts), at least 1. Default
    /// 0.02 s: the same time span at every rate, and short against the shortest foot-flat (about
    /// 0.1 s in running), so a stance phase holds several whole windows. 0 uses
    /// [`DetectorConfig::window`] (samples) instead.
    pub window_s: f64,
    /// Length of the sliding history the threshold is taken from (s). Default 4 s: two strides
    /// of slow walking (stride period up to 2 s), so the history holds stance and swing.
    pub history_s: f64,
    /// Separation of the two classes' mean log₁₀ T (decades) below which the history counts as
    /// one cluster, and margin of the floor rule. Default 2 decades, a factor 10 in RMS signal:
    /// swing rates (several rad/s) exceed stance rates (hundredths) by far more, while sensor
    /// noise alone spreads log₁₀ T by a few tenths of a decade.
    pub min_separation_decades: f64,
    /// How far below Otsu's split γ is put (decades), towards the stance class, and how far
    /// above a stride's quietest window a missed stance may reach (see `max_swing_s`): a ZUPT
    /// in motion costs more than a stance sample missed. Default 0.5 decades, the one value
    /// fitted to data: on the 8 PyShoe training trials the grid 0, 0.25, 0.5, 0.75, 1 decade
    /// gives median ARMSE ratios 2.47, 1.08, 1.30, 1.55, 1.63 (worst 4.3, 2.2, 2.2, 3.3, 5.6).
    /// 0.25 has the lower median; 0.5 was kept as the more conservative of the two (less
    /// stance declared, the worst case equal), a choice that also looked at the OpenShoe walk,
    /// where stance is already too generous (docs/RESULTS.md).
    pub stance_margin_decades: f64,
    /// Longest foot-flat of walking (s): a stance that lasts longer is standing still, and its
    /// windows after this long are not added to the history (they are still decided), so that
    /// a long stand does not outweigh the walk's stance and swing in the split. Default 0.5 s,
    /// the foot-flat of slow walking.
    pub max_foot_flat_s: f64,
    /// A stance gap longer than this (s) means a stance was missed, if the span also holds
    /// stride structure (a swing level `min_separation_decades` above its quietest window;
    /// slow continuous motion does not): then windows within `stance_margin_decades` of the
    /// quietest window of the last `max_swing_s` are stance even above the split, so that a
    /// stride whose stance is noisier than the split (fast walking, running, the first strides
    /// after a long stand) still gets its zero-velocity update. Default 1.5 s: swing lasts
    /// about 0.4 s in walking and 0.5 s in running; chosen from 1.0 and 1.5 s on the PyShoe
    /// training trials (median ratio 1.31 and 1.30, worst 3.4 and 2.2).
    pub max_swing_s: f64,
    /// Quantile of the history taken as its quiet floor before a split exists (0..1). Default
    /// 0.05: robust to single quiet samples, below any stance share of a walk.
    pub floor_quantile: f64,
    /// Shortest stance (s): a run of stance samples shorter than this is taken for motion that
    /// looks quiet (a swing at nearly constant velocity, the rate's zero crossing at toe off).
    /// Stance decisions wait up to this long. Default 0 (off): 0.08 s removes the false stances
    /// of simulated slow walking (0.5 m/s: eq. 20 error 5.3 → 0.06 m), but on the PyShoe
    /// trials, whose detected stances come in short pieces, it raises the median ARMSE ratio
    /// of variant 1 from 1.12 to 2.78 (0.05 s: 2.78 too); docs/RESULTS.md.
    pub min_stance_s: f64,
}

impl Default for AdaptiveParams {
    fn default() -> Self {
        Self {
            window_s: 0.02,
            history_s: 4.0,
            min_separation_decades: 2.0,
            stance_margin_decades: 0.5,
            max_foot_flat_s: 0.5,
            max_swing_s: 1.5,
            floor_quantile: 0.05,
            min_stance_s: MIN_STANCE_S_DEFAULT,
        }
    }
}

/// Stance-detector settings (paper §II.B; Skog et al.'s detectors).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DetectorConfig {
    /// Which detector: `adaptive` (default), a fixed-threshold statistic, or `external` for a
    /// given stance sequence.
    pub kind: DetectorKind,
    /// Window length W (samples), ≥ 1; the adaptive detector uses
    /// [`AdaptiveParams::window_s`] unless that is 0.
    pub window: usize,
    /// Threshold γ of the fixed detectors: stance when the statistic is below it
    /// (dimensionless). The adaptive detector sets its own.
    pub threshold: f64,
    /// Accelerometer noise σ_a of the detector (m/s²).
    pub sigma_acc_m_s2: f64,
    /// Gyro noise σ_ω of the detector (rad/s).
    pub sigma_gyro_rad_s: f64,
    /// Settings of the adaptive detector.
    pub adaptive: AdaptiveParams,
}

impl Default for DetectorConfig {
    fn default() -> Self {
        Self {
            kind: DetectorKind::Adaptive,
            window: 3,
            threshold: 0.3e5,
            sigma_acc_m_s2: 0.01,
            sigma_gyro_rad_s: 0.1f64.to_radians(),
            adaptive: AdaptiveParams::default(),
        }
    }
}

impl DetectorConfig {
    /// OpenShoe's detector: SHOE, W = 3, γ = 3·10⁴ (the paper's fixed detector).
    pub fn openshoe() -> Self {
        Self {
            kind: DetectorKind::Shoe,
            ..Self::default()
        }
    }

    /// The window W (samples) at sample period `ts_s` (s): [`AdaptiveParams::window_s`] for the
    /// adaptive detector (unless 0), [`DetectorConfig::window`] otherwise.
    pub fn window_samples(&self, ts_s: f64) -> usize {
        if self.kind == DetectorKind::Adaptive && self.adaptive.window_s > 0.0 {
            ((self.adaptive.window_s / ts_s).round() as usize).clamp(1, crate::detector::MAX_WINDOW)
        } else {
            self.window
        }
    }
}
