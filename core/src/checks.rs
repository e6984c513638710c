//! The sanity report of a run: what the input and the stance detection look like, and a
//! warning, naming the fix, for each thing that looks wrong.

use nalgebra::Vector3;
use serde::Serialize;

use crate::config::Config;
use crate::metrics;
use crate::state::ImuSample;

/// Duration of the start taken as at rest (s), as for the alignment.
pub const REST_S: f64 = crate::input::REST_S;
/// Largest relative deviation of the at-rest |f| from the configured g before a warning.
pub const GRAVITY_TOLERANCE: f64 = 0.05;
/// Largest time-stamp jitter (standard deviation of the intervals over their mean).
pub const JITTER_TOLERANCE: f64 = 0.10;
/// Plausible range of the stance fraction of a walk: below it stance is being missed, above
/// it motion is taken for stance (or the record is mostly standing).
pub const STANCE_FRACTION_RANGE: (f64, f64) = (0.10, 0.80);
/// An axis' extreme value held for this many consecutive samples counts as saturation (a flat
/// top: a real peak passes its extreme within a sample or two).
pub const SATURATION_REPEATS: usize = 3;

/// The report; serialised as the summary's `checks`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Checks {
    /// Sample rate, from the mean interval (Hz).
    pub rate_hz: f64,
    /// Standard deviation of the sample intervals over their mean.
    pub jitter_fraction: f64,
    /// Mean |specific force| over the at-rest start (m/s²).
    pub gravity_at_rest_m_s2: f64,
    /// The gravity the filter uses (m/s²).
    pub gravity_configured_m_s2: f64,
    /// Mean angular rate over the at-rest start, body frame (rad/s).
    pub gyro_bias_at_rest_rad_s: [f64; 3],
    /// Samples in runs of at least [`SATURATION_REPEATS`] consecutive samples at the axis'
    /// extreme value, per axis ax, ay, az, gx, gy, gz.
    pub saturated_samples: [usize; 6],
    /// Share of samples in stance.
    pub stance_fraction: f64,
    /// Stance phases.
    pub stance_count: usize,
    /// Longest time without stance (s).
    pub longest_stance_gap_s: f64,
    /// What looks wrong, each with its fix.
    pub warnings: Vec<String>,
    /// What is worth knowing but not wrong (an at-rest |f| between [`GRAVITY_NOTE`] and
    /// [`GRAVITY_TOLERANCE`] off g).
    pub notes: Vec<String>,
}

/// At-rest |f| this far (relative) off g is a note: a scale error of the accelerometer of a
/// few per cent, which the filter takes for a tilt and a vertical acceleration.
pub const GRAVITY_NOTE: f64 = 0.02;

/// Check `samples` (SI, body frame) and the run's `(t_s, stance)` outputs against `cfg`;
/// `warnings` are the reader's, which come first. A stance gap longer than `max_gap_s` (s)
/// is a warning with its time span. The whole-record form of [`Accumulator`].
pub fn check(
    cfg: &Config,
    samples: &[ImuSample],
    stance: &[(f64, bool)],
    warnings: Vec<String>,
    max_gap_s: f64,
) -> Checks {
    // The mean interval as the readers give it: the span over the number of intervals.
    let mean_dt = match samples {
        [a, .., b] => (b.t_s - a.t_s) / (samples.len() - 1) as f64,
        _ => 0.0,
    };
    let mut acc = Accumulator::new(mean_dt, samples.len(), max_gap_s);
    for s in samples {
        acc.push_sample(s);
    }
    for &(t, st) in stance {
        acc.push_stance(t, st);
    }
    acc.finish(cfg, warnings)
}

/// A saturation counter of one axis: runs at the largest |value| seen so far.
#[derive(Debug, Clone, Copy, Default)]
struct Saturation {
    peak: f64,
    count: usize,
    run: usize,
}

/// Values within this relative distance of an axis' peak count as at the peak.
const PEAK_TOLERANCE: f64 = 1e-9;

impl Saturation {
    fn push(&mut self, v: f64) {
        if v > self.peak {
            if self.peak < v * (1.0 - PEAK_TOLERANCE) {
                // A new extreme: the runs at the old one were not at the axis' extreme.
                self.count = 0;
                self.run = 0;
            }
            self.peak = v;
        }
        if self.peak > 0.0 && v >= self.peak * (1.0 - PEAK_TOLERANCE) {
            self.run += 1;
        } else {
            self.end_run();
        }
    }

    fn end_run(&mut self) {
        if self.run >= SATURATION_REPEATS {
            self.count += self.run;
        }
        self.run = 0;
    }
}

/// The sanity report gathered one sample and one output at a time, in memory that does not
/// grow with the record; [`Accumulator::finish`] gives the [`Checks`].
#[derive(Debug, Clone)]
pub struct Accumulator {
    mean_dt: f64,
    n_rest: usize,
    max_gap_s: f64,
    n: usize,
    last_t: Option<f64>,
    dev_sq: f64,
    f_rest: f64,
    w_rest: Vector3<f64>,
    saturation: [Saturation; 6],
    gaps: metrics::GapTracker,
    stance_samples: usize,
    outputs: usize,
}

impl Accumulator {
    /// An accumulator for a record of `n` samples whose mean interval is `mean_dt` (s); a
    /// stance gap longer than `max_gap_s` (s) will be a warning.
    pub fn new(mean_dt: f64, n: usize, max_gap_s: f64) -> Self {
        let n_rest = if mean_dt > 0.0 {
            ((REST_S / mean_dt).round() as usize).clamp(1, n.max(1))
        } else {
            n.max(1)
        }
        .min(n);
        Self {
            mean_dt,
            n_rest,
            max_gap_s,
            n: 0,
            last_t: None,
            dev_sq: 0.0,
            f_rest: 0.0,
            w_rest: Vector3::zeros(),
            saturation: [Saturation::default(); 6],
            gaps: metrics::GapTracker::new(max_gap_s),
            stance_samples: 0,
            outputs: 0,
        }
    }

    /// The next input sample (SI units, body frame).
    pub fn push_sample(&mut self, s: &ImuSample) {
        if let Some(t) = self.last_t {
            self.dev_sq += (s.t_s - t - self.mean_dt).powi(2);
        }
        self.last_t = Some(s.t_s);
        if self.n < self.n_rest {
            self.f_rest += s.acc_m_s2.norm();
            self.w_rest += s.gyro_rad_s;
        }
        for ax in 0..3 {
            self.saturation[ax].push(s.acc_m_s2[ax].abs());
            self.saturation[3 + ax].push(s.gyro_rad_s[ax].abs());
        }
        self.n += 1;
    }

    /// The next output's time (s) and stance decision.
    pub fn push_stance(&mut self, t_s: f64, stance: bool) {
        self.gaps.push(t_s, stance);
        self.stance_samples += usize::from(stance);
        self.outputs += 1;
    }

    /// The report against `cfg`; `warnings` are the reader's, which come first.
    pub fn finish(self, cfg: &Config, mut warnings: Vec<String>) -> Checks {
        let (n, mean_dt) = (self.n, self.mean_dt);
        let sd = (self.dev_sq / n.saturating_sub(1).max(1) as f64).sqrt();
        let jitter = if mean_dt > 0.0 { sd / mean_dt } else { 0.0 };
        if jitter > JITTER_TOLERANCE {
            warnings.push(format!(
                "time-stamp jitter is {:.0} % of the mean interval {mean_dt:.6} s (more than {:.0} %): if the sensor samples at a fixed rate and only the stamps are bursty, give --rate HZ",
                100.0 * jitter,
                100.0 * JITTER_TOLERANCE
            ));
        }
        let k = self.n_rest.min(n).max(1) as f64;
        let g_rest = self.f_rest / k;
        let w_rest = self.w_rest / k;
        let g = cfg.gravity_m_s2;
        let mut notes = Vec::new();
        let off = (g_rest - g) / g;
        if n > 0 && off.abs() > GRAVITY_NOTE && off.abs() <= GRAVITY_TOLERANCE {
            notes.push(format!(
                "the at-rest |specific force| is {g_rest:.3} m/s², {:+.1} % off the configured g = {g} m/s²: an accelerometer scale error of that size (calibrate the sensor, or set gravity_m_s2 in a --config to the value it reads at rest)",
                100.0 * off
            ));
        }
        if n > 0 && ((g_rest - g) / g).abs() > GRAVITY_TOLERANCE {
            warnings.push(format!(
                "the at-rest |specific force| is {g_rest:.3} m/s², {:+.1} % off the configured g = {g} m/s²: the record does not start at rest, or the accelerometer's unit or scale is off (--acc-unit)",
                100.0 * (g_rest - g) / g
            ));
        }
        let mut saturated = [0usize; 6];
        for (count, mut sat) in saturated.iter_mut().zip(self.saturation) {
            sat.end_run();
            // (A channel that sits at its extreme most of the time is constant, not clipped.)
            *count = if 2 * sat.count >= n { 0 } else { sat.count };
        }
        let names = ["ax", "ay", "az", "gx", "gy", "gz"];
        for (i, c) in saturated.iter().enumerate() {
            if *c > 0 {
                warnings.push(format!(
                    "{c} samples of {} sit at its extreme value: the sensor saturates there, and the filter integrates a clipped signal; use a larger range if the sensor has one",
                    names[i]
                ));
            }
        }
        let max_gap_s = self.max_gap_s;
        let gaps = self.gaps.finish();
        let frac = self.stance_samples as f64 / self.outputs.max(1) as f64;
        if self.outputs > 0 && !(STANCE_FRACTION_RANGE.0..=STANCE_FRACTION_RANGE.1).contains(&frac)
        {
            warnings.push(format!(
                "stance on {:.0} % of the samples, outside the {:.0}–{:.0} % of a walk: check the detector (--stance) and the input's units",
                100.0 * frac,
                100.0 * STANCE_FRACTION_RANGE.0,
                100.0 * STANCE_FRACTION_RANGE.1
            ));
        }
        for (a, b) in &gaps.long_gaps {
            warnings.push(format!(
                "no stance detected from t = {a:.3} s to {b:.3} s ({:.1} s, more than --max-stance-gap {max_gap_s} s): the filter ran without zero-velocity updates and its position drifts; check the units and axes of the input, or try --stance shoe --threshold γ",
                b - a
            ));
        }
        Checks {
            rate_hz: if mean_dt > 0.0 { 1.0 / mean_dt } else { 0.0 },
            jitter_fraction: jitter,
            gravity_at_rest_m_s2: g_rest,
            gravity_configured_m_s2: g,
            gyro_bias_at_rest_rad_s: [w_rest.x, w_rest.y, w_rest.z],
            saturated_samples: saturated,
            stance_fraction: frac,
            stance_count: gaps.count,
            longest_stance_gap_s: gaps.longest_gap_s,
            warnings,
            notes,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::portable::Portable;

    fn walk(g: f64, jitter: f64, clip: bool) -> (Vec<ImuSample>, Vec<(f64, bool)>) {
        let s: Vec<ImuSample> = (0..2000)
            .map(|k| {
                let t = k as f64 * 0.004 + if k % 2 == 1 { jitter } else { 0.0 };
                let mut w = if k > 100 {
                    8.0 * (k as f64 * 0.05).psin()
                } else {
                    0.0
                };
                if clip {
                    w = w.clamp(-6.0, 6.0);
                }
                ImuSample::new(t, [0.0, 0.0, -g], [0.0, w, 0.0])
            })
            .collect();
        let st = s
            .iter()
            .enumerate()
            .map(|(k, x)| (x.t_s, (k / 100) % 2 == 0))
            .collect();
        (s, st)
    }

    /// An at-rest |f| 3 % off g (the x-IMU's 0.972 g) is a note naming the scale error, not a
    /// warning; 1 % off is neither, 8 % off a warning and no note.
    #[test]
    fn a_few_per_cent_off_g_is_a_note() {
        let cfg = Config::default();
        let g = cfg.gravity_m_s2;
        for (scale, notes, warnings) in [(0.97, 1, 0), (1.01, 0, 0), (1.08, 0, 1)] {
            let (s, st) = walk(g * scale, 0.0, false);
            let c = check(&cfg, &s, &st, Vec::new(), 5.0);
            assert_eq!(
                (c.notes.len(), c.warnings.len()),
                (notes, warnings),
                "{scale}: {c:?}"
            );
            if notes == 1 {
                assert!(c.notes[0].contains("-3.0 % off") && c.notes[0].contains("scale error"));
            }
        }
    }

    /// A clean walk gives no warning; each defect gives exactly its own. A peak value reached
    /// again and again, one sample at a time (a repeated walk), is not saturation.
    #[test]
    fn each_defect_warns_once() {
        let cfg = Config::default();
        let g = cfg.gravity_m_s2;
        let (s, st) = walk(g, 0.0, false);
        let c = check(&cfg, &s, &st, Vec::new(), 5.0);
        assert!(c.warnings.is_empty(), "{:?}", c.warnings);
        assert!((c.rate_hz - 250.0).abs() < 1e-6);
        let (s, st) = walk(g * 1.08, 0.0, false);
        let w = check(&cfg, &s, &st, Vec::new(), 5.0).warnings;
        assert!(w.len() == 1 && w[0].contains("+8.0 % off"), "{w:?}");
        let (s, st) = walk(g, 0.0008, false);
        let w = check(&cfg, &s, &st, Vec::new(), 5.0).warnings;
        assert!(w.len() == 1 && w[0].contains("jitter is 20 %"), "{w:?}");
        let (s, st) = walk(g, 0.0, true);
        let c = check(&cfg, &s, &st, Vec::new(), 5.0);
        assert!(
            c.saturated_samples[4] > 0 && c.warnings.len() == 1,
            "{:?}",
            c.warnings
        );
        let (s2, _) = walk(g, 0.0, false);
        let mut rep = s2.clone();
        for k in 1..4 {
            rep.extend(s2.iter().map(|x| ImuSample {
                t_s: x.t_s + 8.0 * k as f64,
                ..*x
            }));
        }
        let st2: Vec<(f64, bool)> = rep
            .iter()
            .enumerate()
            .map(|(k, x)| (x.t_s, (k / 100) % 2 == 0))
            .collect();
        assert!(check(&cfg, &rep, &st2, Vec::new(), 5.0).warnings.is_empty());
        let none: Vec<(f64, bool)> = st.iter().map(|x| (x.0, false)).collect();
        let w = check(&cfg, &s[..1], &none, Vec::new(), 5.0).warnings;
        assert!(w.iter().any(|x| x.contains("stance on 0 %")), "{w:?}");
        assert!(w.iter().any(|x| x.contains("no stance detected")), "{w:?}");
    }
}
