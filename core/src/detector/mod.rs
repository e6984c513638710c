//! Zero-velocity (stance) detectors of Skog et al. (paper §II.B), batch and streaming, and the
//! adaptive detector ([`adaptive`]), the default.
//!
//! For a window Ω of W samples with mean specific force ā, stance is decided when the
//! statistic T is below the threshold γ. As OpenShoe, every sample of a window whose statistic
//! is below γ is stance (overlapping windows, step 1). The streaming detector therefore decides
//! a sample once every window containing it is complete: W − 1 samples later.

use std::collections::VecDeque;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::config::DetectorConfig;
use crate::state::ImuSample;

pub mod adaptive;
use adaptive::AdaptiveThreshold;

/// Largest window accepted (samples).
pub const MAX_WINDOW: usize = 1024;

/// The test statistic.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DetectorKind {
    /// SHOE's statistic with a threshold from its own distribution over the last seconds
    /// ([`adaptive`]): needs no per-walk γ. The default.
    Adaptive,
    /// Stance hypothesis optimal detector (GLRT) at the fixed threshold γ.
    Shoe,
    /// Angular rate energy.
    Are,
    /// Acceleration moving variance.
    Mv,
    /// Acceleration magnitude.
    Mag,
    /// A stance sequence given with the data (a file column or simulator truth).
    External,
}

impl std::str::FromStr for DetectorKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s.to_ascii_lowercase().as_str() {
            "adaptive" => DetectorKind::Adaptive,
            "shoe" | "glrt" => DetectorKind::Shoe,
            "are" => DetectorKind::Are,
            "mv" => DetectorKind::Mv,
            "mag" => DetectorKind::Mag,
            "external" | "file" | "truth" => DetectorKind::External,
            _ => {
                return Err(format!(
                    "unknown detector `{s}` (adaptive, shoe, are, mv, mag, file)"
                ))
            }
        })
    }
}

/// The statistic T of one window (dimensionless), `g_m_s2` the gravity magnitude.
///
/// # Panics
/// If `window` is empty or `kind` is [`DetectorKind::External`].
pub fn statistic<'a>(
    kind: DetectorKind,
    window: impl Iterator<Item = &'a ImuSample> + Clone,
    cfg: &DetectorConfig,
    g_m_s2: f64,
) -> f64 {
    let (sa2, sw2) = (cfg.sigma_acc_m_s2.powi(2), cfg.sigma_gyro_rad_s.powi(2));
    let mut n = 0usize;
    let mut mean = Vector3::zeros();
    for s in window.clone() {
        mean += s.acc_m_s2;
        n += 1;
    }
    assert!(n > 0, "empty detector window");
    mean /= n as f64;
    let w = n as f64;
    match kind {
        DetectorKind::Shoe | DetectorKind::Adaptive => {
            let dir = mean * (g_m_s2 / mean.norm());
            window
                .map(|s| {
                    (s.acc_m_s2 - dir).norm_squared() / sa2 + s.gyro_rad_s.norm_squared() / sw2
                })
                .sum::<f64>()
                / w
        }
        DetectorKind::Are => window.map(|s| s.gyro_rad_s.norm_squared()).sum::<f64>() / (sw2 * w),
        DetectorKind::Mv => {
            window
                .map(|s| (s.acc_m_s2 - mean).norm_squared())
                .sum::<f64>()
                / (sa2 * w)
        }
        DetectorKind::Mag => {
            window
                .map(|s| (s.acc_m_s2.norm() - g_m_s2).powi(2))
                .sum::<f64>()
                / (sa2 * w)
        }
        DetectorKind::External => panic!("the external detector has no statistic"),
    }
}

/// Batch detection over a whole record at sample period `ts_s` (s); for the fixed detectors
/// exactly OpenShoe's `zero_velocity_detector`. Returns the per-sample stance flags and the
/// statistic of each window start (length N − W + 1). Equal to [`StreamingDetector`]'s flags.
pub fn detect(
    samples: &[ImuSample],
    cfg: &DetectorConfig,
    g_m_s2: f64,
    ts_s: f64,
) -> (Vec<bool>, Vec<f64>) {
    let w = cfg.window_samples(ts_s);
    let mut adaptive =
        (cfg.kind == DetectorKind::Adaptive).then(|| AdaptiveThreshold::new(&cfg.adaptive, ts_s));
    let mut stance = vec![false; samples.len()];
    let mut t = Vec::new();
    if samples.len() >= w {
        for k in 0..=samples.len() - w {
            let s = statistic(cfg.kind, samples[k..k + w].iter(), cfg, g_m_s2);
            let gamma = adaptive.as_mut().map_or(cfg.threshold, |a| a.push(s));
            if s < gamma {
                stance[k..k + w].iter_mut().for_each(|b| *b = true);
            }
            t.push(s);
        }
        let min = min_stance_samples(cfg, ts_s);
        if min > 1 {
            let mut rule = MinStance::new(min);
            let mut out = Vec::with_capacity(stance.len());
            for (s, st) in samples.iter().zip(&stance) {
                rule.push(*s, *st, &mut |_, f| out.push(f));
            }
            rule.finish(&mut |_, f| out.push(f));
            stance = out;
        }
    }
    (stance, t)
}

/// Most samples a stance run may need before it counts ([`crate::config::AdaptiveParams::min_stance_s`]).
pub const MAX_MIN_STANCE: usize = 100_000;

/// The shortest-stance rule of the adaptive detector: stance runs shorter than `min` samples
/// become motion. Streaming: flags go in in order and come out in order, held back only while
/// a run is shorter than `min`.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct MinStance {
    min: usize,
    /// A stance run not yet `min` long.
    run: Vec<(ImuSample, bool)>,
    /// The current run has reached `min`: its samples pass straight through.
    confirmed: bool,
}

impl MinStance {
    fn new(min: usize) -> Self {
        Self {
            min,
            run: Vec::new(),
            confirmed: false,
        }
    }

    fn push(&mut self, s: ImuSample, stance: bool, out: &mut impl FnMut(ImuSample, bool)) {
        if self.min <= 1 {
            return out(s, stance);
        }
        if stance {
            if self.confirmed {
                return out(s, true);
            }
            self.run.push((s, true));
            if self.run.len() >= self.min {
                self.confirmed = true;
                for (x, _) in self.run.drain(..) {
                    out(x, true);
                }
            }
        } else {
            self.confirmed = false;
            for (x, _) in self.run.drain(..) {
                out(x, false);
            }
            out(s, false);
        }
    }

    /// End of the record: a run still short is motion.
    fn finish(&mut self, out: &mut impl FnMut(ImuSample, bool)) {
        for (x, _) in self.run.drain(..) {
            out(x, false);
        }
    }
}

/// Samples of the shortest stance for `cfg` at `ts_s` (1: no rule).
fn min_stance_samples(cfg: &DetectorConfig, ts_s: f64) -> usize {
    if cfg.kind == DetectorKind::Adaptive {
        ((cfg.adaptive.min_stance_s / ts_s).round() as usize).clamp(1, MAX_MIN_STANCE)
    } else {
        1
    }
}

/// Streaming form of [`detect`]: push samples, receive them back with their final stance flag
/// W − 1 samples later (and, for the adaptive detector, up to its shortest stance later);
/// [`StreamingDetector::finish`] releases the rest. Equal to the batch result.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StreamingDetector {
    cfg: DetectorConfig,
    g_m_s2: f64,
    /// The window W (samples).
    window: usize,
    /// The adaptive threshold, for [`DetectorKind::Adaptive`].
    adaptive: Option<AdaptiveThreshold>,
    /// Samples not yet final, oldest first, with their stance flag so far (at most W).
    pending: VecDeque<(ImuSample, bool)>,
    /// The shortest-stance rule after the window.
    #[serde(default)]
    min_stance: MinStance,
}

impl StreamingDetector {
    /// A detector for `cfg`; `g_m_s2` is the gravity magnitude (m/s²), `ts_s` the sample
    /// period (s).
    pub fn new(cfg: &DetectorConfig, g_m_s2: f64, ts_s: f64) -> Self {
        let window = cfg.window_samples(ts_s).max(1);
        Self {
            cfg: *cfg,
            g_m_s2,
            window,
            adaptive: (cfg.kind == DetectorKind::Adaptive)
                .then(|| AdaptiveThreshold::new(&cfg.adaptive, ts_s)),
            pending: VecDeque::with_capacity(window),
            min_stance: MinStance::new(min_stance_samples(cfg, ts_s)),
        }
    }

    /// Samples to wait for before a sample's flag is final.
    pub fn lag(&self) -> usize {
        if self.cfg.kind == DetectorKind::External {
            0
        } else {
            self.window - 1
        }
    }

    /// The adaptive threshold's current log₁₀ γ and its source, for the adaptive detector.
    pub fn adaptive_threshold(&self) -> Option<(f64, adaptive::ThresholdSource)> {
        self.adaptive.as_ref().map(AdaptiveThreshold::current)
    }

    /// Push one sample with an optional external stance flag; `out` receives, in order, every
    /// sample whose flag became final (none, one, or a held-back stance run). With
    /// [`DetectorKind::External`] the flag is used as given (absent = false).
    pub fn push(
        &mut self,
        s: ImuSample,
        external: Option<bool>,
        mut out: impl FnMut(ImuSample, bool),
    ) {
        if let Some((x, st)) = self.push_window(s, external) {
            self.min_stance.push(x, st, &mut out);
        }
    }

    /// Release the samples still pending (end of the record), oldest first.
    pub fn finish(&mut self, mut out: impl FnMut(ImuSample, bool)) {
        let rest: Vec<_> = self.pending.drain(..).collect();
        for (x, st) in rest {
            self.min_stance.push(x, st, &mut out);
        }
        self.min_stance.finish(&mut out);
    }

    /// The window stage: the sample that left the window, with its flag.
    fn push_window(&mut self, s: ImuSample, external: Option<bool>) -> Option<(ImuSample, bool)> {
        if self.cfg.kind == DetectorKind::External {
            return Some((s, external.unwrap_or(false)));
        }
        self.pending.push_back((s, false));
        if self.pending.len() == self.window {
            let t = statistic(
                self.cfg.kind,
                self.pending.iter().map(|p| &p.0),
                &self.cfg,
                self.g_m_s2,
            );
            let gamma = self
                .adaptive
                .as_mut()
                .map_or(self.cfg.threshold, |a| a.push(t));
            if t < gamma {
                self.pending.iter_mut().for_each(|p| p.1 = true);
            }
            return self.pending.pop_front();
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::portable::Portable;

    fn record() -> Vec<ImuSample> {
        (0..200)
            .map(|k| {
                let moving = (k / 25) % 2 == 1;
                let a = if moving {
                    3.0 * (k as f64 * 0.7).psin()
                } else {
                    0.001 * (k as f64).pcos()
                };
                ImuSample::new(k as f64 * 0.004, [a, 0.0, -9.81 + a], [a * 0.5, 0.0, 0.0])
            })
            .collect()
    }

    /// The streaming detector gives exactly the batch flags, for every statistic and window.
    #[test]
    fn streaming_equals_batch() {
        for kind in [
            DetectorKind::Adaptive,
            DetectorKind::Shoe,
            DetectorKind::Are,
            DetectorKind::Mv,
            DetectorKind::Mag,
        ] {
            for w in [1, 3, 5] {
                let cfg = DetectorConfig {
                    kind,
                    window: w,
                    threshold: 1e3,
                    adaptive: crate::config::AdaptiveParams {
                        window_s: 0.0,
                        history_s: 0.4,
                        ..Default::default()
                    },
                    ..Default::default()
                };
                let rec = record();
                let (batch, _) = detect(&rec, &cfg, 9.81, 0.004);
                let mut sd = StreamingDetector::new(&cfg, 9.81, 0.004);
                let mut out = Vec::new();
                for s in &rec {
                    sd.push(*s, None, |_, st| out.push(st));
                }
                sd.finish(|_, st| out.push(st));
                assert_eq!(out, batch, "{kind:?} W={w}");
                // (MV over one sample is identically zero: every sample is stance.)
                if !(kind == DetectorKind::Mv && w == 1) {
                    assert!(
                        batch.iter().any(|b| *b) && batch.iter().any(|b| !*b),
                        "{kind:?} W={w}"
                    );
                }
            }
        }
    }

    /// The shortest-stance rule turns stance runs shorter than its length into motion and
    /// keeps longer ones whole, in batch and streaming alike, and holds nothing back at the
    /// end of a record.
    #[test]
    fn short_stance_runs_become_motion() {
        let s = ImuSample::new(0.0, [0.0; 3], [0.0; 3]);
        let flags = [1, 1, 0, 1, 1, 1, 0, 0, 1, 1, 1, 1, 1, 0, 1, 1];
        let mut rule = MinStance::new(3);
        let mut out = Vec::new();
        for f in flags {
            rule.push(s, f == 1, &mut |_, st| out.push(u8::from(st)));
        }
        rule.finish(&mut |_, st| out.push(u8::from(st)));
        assert_eq!(out, [0, 0, 0, 1, 1, 1, 0, 0, 1, 1, 1, 1, 1, 0, 0, 0]);
        for min_stance_s in [0.0, 0.04, 0.2] {
            let cfg = DetectorConfig {
                adaptive: crate::config::AdaptiveParams {
                    window_s: 0.0,
                    history_s: 0.4,
                    min_stance_s,
                    ..Default::default()
                },
                ..Default::default()
            };
            let rec = record();
            let (batch, _) = detect(&rec, &cfg, 9.81, 0.004);
            let mut sd = StreamingDetector::new(&cfg, 9.81, 0.004);
            let mut streamed = Vec::new();
            for x in &rec {
                sd.push(*x, None, |_, st| streamed.push(st));
            }
            sd.finish(|_, st| streamed.push(st));
            assert_eq!(streamed, batch, "{min_stance_s}");
            // The record's stances last 25 samples (0.1 s): kept below that, gone above.
            assert_eq!(
                batch.iter().any(|b| *b),
                min_stance_s < 0.1,
                "{min_stance_s}"
            );
        }
    }

    /// A still IMU has SHOE statistic equal to the noise energy; a moving one is far above.
    #[test]
    fn shoe_separates_still_from_moving() {
        let cfg = DetectorConfig::openshoe();
        let still: Vec<_> = (0..3)
            .map(|_| ImuSample::new(0.0, [0.0, 0.0, -9.81], [0.0; 3]))
            .collect();
        assert!(statistic(DetectorKind::Shoe, still.iter(), &cfg, 9.81) < 1e-20);
        let moving: Vec<_> = (0..3)
            .map(|k| ImuSample::new(0.0, [k as f64, 0.0, -9.81], [1.0, 0.0, 0.0]))
            .collect();
        assert!(statistic(DetectorKind::Shoe, moving.iter(), &cfg, 9.81) > cfg.threshold);
    }
}
