//! Lost samples: a logger that drops packets (a wireless IMU, a full buffer) leaves intervals of
//! whole missing sample periods in its time stamps. With the sensor's rate declared (`--rate
//! HZ`) and `--fill-gaps MAX_S`, each such interval up to `MAX_S` seconds is filled with
//! samples interpolated linearly between its two ends, so the filter's uniform time base stays
//! true to the clock.
//!
//! An interval of `dt` seconds holds `round(dt · HZ) − 1` lost samples. One shorter than half
//! a period means the time stamps are bursty (samples stamped when they arrived, not when they
//! were taken): lost samples cannot then be told from late ones, and it is an error.
//! Interpolation is what a sensor would have read only where the motion is smooth over the
//! gap; in a swing it costs accuracy until the next stance's ZUPT, so every fill is reported.
//! Samples lost in most intervals (after a hundred gaps) mean a wrong `--rate`: an error, before
//! the fills multiply the output.
//!
//! Without a declared rate, a file whose time stamps are regular ([`stamp_period_s`]: nine in
//! ten of its first intervals within 30 % of their period) states its own period, and its gaps
//! are filled on that period by default ([`Clock::Stamps`]) up to [`DEFAULT_FILL_S`]: a logger
//! that loses packets (x-io's NGIMU) then reads as it is, with a warning. Jitter under half a
//! period passes there, as it does without filling.
//!
//! ```
//! use nalgebra::Vector3;
//! use zupt_core::gaps::GapFiller;
//! use zupt_core::ImuSample;
//! let mut g = GapFiller::new(100.0, 0.5);
//! let s = |t: f64, a: f64| ImuSample::new(t, [a, 0.0, -9.8], [0.0; 3]);
//! let mut filled = Vec::new();
//! let p = std::path::Path::new("walk.csv");
//! let mut keep = |x: ImuSample, _, _| Ok::<(), zupt_core::Error>(filled.push(x));
//! g.push(p, 2, 0.00, &s(0.00, 0.0), None, None, &mut keep).unwrap();
//! // 30 ms after the last sample at 100 Hz: two samples were lost
//! g.push(p, 3, 0.03, &s(0.03, 3.0), None, None, &mut keep).unwrap();
//! let ax: Vec<f64> = filled.iter().map(|x| x.acc_m_s2.x).collect();
//! assert_eq!(ax, [1.0, 2.0]);
//! assert_eq!(g.filled().samples, 2);
//! ```

use std::path::Path;

use nalgebra::Vector3;
use serde::Serialize;

use crate::io::perr;
use crate::state::ImuSample;

/// Longest gap of a packet counter filled without being asked (s): the shortest stance (about
/// 0.15 s at a run; a walking stance lasts 0.5–0.7 s), so a filled gap never stands for a
/// whole stance or swing; a longer one stays an error naming `--fill-gaps`.
pub const DEFAULT_FILL_S: f64 = 0.15;

/// Where the period that lost samples are counted in comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clock {
    /// A declared rate (`--rate`, or a packet counter's): an interval under half its period
    /// means bursty stamps or a wrong rate, and is an error.
    Declared,
    /// The time stamps' own period ([`stamp_period_s`]): jitter under half a period passes.
    Stamps,
}

/// Fewest intervals [`stamp_period_s`] judges a clock on.
const MIN_PERIOD_INTERVALS: usize = 16;

/// The sample period (s) of regular time stamps, from intervals of a record's first rows (s):
/// the mean of those within half a period of their median (a lost sample's interval is not
/// one), if at least nine in ten of all lie within 30 % of that mean. Stamps rounded to a
/// clock's tick (2 and 3 ms for 400 Hz stamped in ms) pass; stamps taken on arrival, in bursts,
/// do not, and give `None` (their lost samples cannot be told from late ones).
///
/// ```
/// use zupt_core::gaps::stamp_period_s;
/// let ms: Vec<f64> = (0..100).map(|k| if k % 2 == 0 { 0.002 } else { 0.003 }).collect();
/// assert!((stamp_period_s(&ms).unwrap() - 0.0025).abs() < 1e-12);
/// let bursts: Vec<f64> = (0..100).map(|k| if k % 3 == 0 { 0.0075 } else { 0.0 }).collect();
/// assert_eq!(stamp_period_s(&bursts), None);
/// ```
pub fn stamp_period_s(intervals_s: &[f64]) -> Option<f64> {
    let mut d: Vec<f64> = intervals_s
        .iter()
        .copied()
        .filter(|x| x.is_finite())
        .collect();
    if d.len() < MIN_PERIOD_INTERVALS {
        return None;
    }
    d.sort_by(f64::total_cmp);
    let median = d[d.len() / 2];
    let near: Vec<f64> = d
        .iter()
        .copied()
        .filter(|&x| x >= 0.5 * median && x <= 1.5 * median)
        .collect();
    let p = near.iter().sum::<f64>() / near.len().max(1) as f64;
    let regular = d.iter().filter(|&&x| (x - p).abs() <= 0.3 * p).count();
    (p > 0.0 && 10 * regular >= 9 * d.len()).then_some(p)
}

/// What was filled.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Filled {
    /// Intervals filled.
    pub gaps: usize,
    /// Samples interpolated.
    pub samples: usize,
    /// Longest interval filled (s).
    pub largest_s: f64,
    /// Line of the sample after the longest interval.
    pub largest_line: usize,
}

/// The previous row: its stamp (s), sample, stance and true position.
type Prev = (f64, ImuSample, Option<bool>, Option<Vector3<f64>>);

/// Fills the lost samples of a stream of rows; see the module documentation.
#[derive(Debug, Clone)]
pub struct GapFiller {
    period_s: f64,
    rate_hz: f64,
    max_s: f64,
    clock: Clock,
    prev: Option<Prev>,
    /// Intervals seen, and the first stamp (s).
    intervals: usize,
    first_s: f64,
    filled: Filled,
}

/// Samples filled beyond the samples read that a record may hold (a second at 100 kHz): a
/// logger loses a minority of its samples.
const FILL_SLACK_SAMPLES: usize = 100_000;

/// After this many gaps, gaps in more than half of the intervals mean a wrong `--rate`.
const WRONG_RATE_GAPS: usize = 100;

impl GapFiller {
    /// A filler for a sensor at `rate_hz` (Hz), filling intervals up to `max_s` seconds.
    pub fn new(rate_hz: f64, max_s: f64) -> Self {
        Self::with_clock(rate_hz, max_s, Clock::Declared)
    }

    /// A filler for a sensor at `rate_hz` (Hz) from `clock`, filling intervals up to `max_s`
    /// seconds.
    pub fn with_clock(rate_hz: f64, max_s: f64, clock: Clock) -> Self {
        Self {
            period_s: 1.0 / rate_hz,
            rate_hz,
            max_s,
            clock,
            prev: None,
            intervals: 0,
            first_s: 0.0,
            filled: Filled::default(),
        }
    }

    /// Take the row at `line` of `path`, stamped `stamp_s` (s, the file's own clock), with
    /// sample `s` (m/s², rad/s, body frame), its stance and true position. The samples lost
    /// before it go to `emit` first, interpolated between the previous row and this one (their
    /// `t_s` is the interpolated stamp; the caller's time base replaces it).
    ///
    /// # Errors
    /// [`crate::Error::Parse`] naming the line for an interval under half a period (bursty time
    /// stamps) or a gap longer than the fill limit; `emit`'s error.
    #[allow(clippy::too_many_arguments)]
    pub fn push<E: From<crate::Error>>(
        &mut self,
        path: &Path,
        line: usize,
        stamp_s: f64,
        s: &ImuSample,
        stance: Option<bool>,
        truth: Option<Vector3<f64>>,
        mut emit: impl FnMut(ImuSample, Option<bool>, Option<Vector3<f64>>) -> Result<(), E>,
    ) -> Result<(), E> {
        if let Some((t0, a, st, tr)) = self.prev {
            self.intervals += 1;
            let dt = stamp_s - t0;
            if self.clock == Clock::Stamps && (dt.is_nan() || dt <= 0.0) {
                return Err(E::from(perr(
                    path,
                    line,
                    "t_s",
                    format!("time {stamp_s} s does not increase (previous {t0} s)"),
                )));
            }
            if self.clock == Clock::Declared && (dt.is_nan() || dt < 0.5 * self.period_s) {
                return Err(E::from(perr(
                    path,
                    line,
                    "t_s",
                    format!(
                        "interval of {dt:.6} s before this sample, under half the period of --rate {} Hz: the time stamps are bursty or the rate is wrong, so lost samples cannot be told from late ones (drop --fill-gaps: --rate alone re-times every sample)",
                        self.rate_hz
                    ),
                )));
            }
            let lost = ((dt * self.rate_hz).round() as usize).saturating_sub(1);
            if lost > 0 {
                if dt > self.max_s {
                    let msg = match self.clock {
                        Clock::Declared => format!(
                            "gap of {dt:.6} s before this sample ({lost} samples lost at {} Hz), longer than --fill-gaps {} s: a foot cannot be followed across it by interpolation",
                            self.rate_hz, self.max_s
                        ),
                        Clock::Stamps => format!(
                            "gap of {dt:.6} s before this sample ({lost} samples lost at {:.3} Hz, the time stamps' period), longer than the {} s filled (--fill-gaps SECONDS, default {DEFAULT_FILL_S}): a foot cannot be followed across it by interpolation; split the record there, or give a longer --fill-gaps",
                            self.rate_hz, self.max_s
                        ),
                    };
                    return Err(E::from(perr(path, line, "t_s", msg)));
                }
                for j in 1..=lost {
                    let w = j as f64 / (lost + 1) as f64;
                    let x = ImuSample {
                        t_s: t0 + dt * w,
                        acc_m_s2: a.acc_m_s2 + (s.acc_m_s2 - a.acc_m_s2) * w,
                        gyro_rad_s: a.gyro_rad_s + (s.gyro_rad_s - a.gyro_rad_s) * w,
                    };
                    let t = match (tr, truth) {
                        (Some(p), Some(q)) => Some(p + (q - p) * w),
                        _ => None,
                    };
                    emit(x, st, t)?;
                }
                let f = &mut self.filled;
                f.gaps += 1;
                f.samples += lost;
                if dt > f.largest_s {
                    (f.largest_s, f.largest_line) = (dt, line);
                }
                // More samples filled than read (past a second at 100 kHz): the rate is not
                // the sensor's, and the fills would multiply the output without bound.
                if f.samples > self.intervals + FILL_SLACK_SAMPLES {
                    return Err(E::from(perr(
                        path,
                        line,
                        "t_s",
                        format!(
                            "{} samples filled after {} intervals read: {:.3} Hz is not the sensor's rate; give --rate HZ, the sensor's rate, or drop --fill-gaps",
                            f.samples, self.intervals, self.rate_hz
                        ),
                    )));
                }
                // A logger loses samples now and then; samples "lost" in most intervals mean
                // the declared rate is not the sensor's (and would multiply the output).
                if f.gaps > WRONG_RATE_GAPS && 2 * f.gaps > self.intervals {
                    return Err(E::from(perr(
                        path,
                        line,
                        "t_s",
                        format!(
                            "samples lost in {} of the {} intervals so far: --rate {} Hz is not the sensor's rate (the stamps say about {:.6} Hz){}",
                            f.gaps,
                            self.intervals,
                            self.rate_hz,
                            self.intervals as f64 / (stamp_s - self.first_s),
                            match self.clock {
                                Clock::Declared => "",
                                Clock::Stamps => "; the rate was the first time stamps' period: give --rate HZ, the sensor's rate",
                            }
                        ),
                    )));
                }
            }
        }
        if self.prev.is_none() {
            self.first_s = stamp_s;
        }
        self.prev = Some((stamp_s, *s, stance, truth));
        Ok(())
    }

    /// What was filled so far.
    pub fn filled(&self) -> Filled {
        self.filled
    }
}

impl Filled {
    /// The run's warning about the fills, if any, at `rate_hz` (Hz) from `clock`.
    pub fn warning(&self, path: &Path, rate_hz: f64, clock: Clock) -> Option<String> {
        let (rate, advice) = match clock {
            Clock::Declared => (format!("{rate_hz} Hz"), String::new()),
            Clock::Stamps => (
                format!("{rate_hz:.3} Hz, the time stamps' period"),
                format!(
                    "; gaps up to {DEFAULT_FILL_S} s are filled by default (--fill-gaps SECONDS sets the limit; --rate HZ re-times every row instead)"
                ),
            ),
        };
        (self.samples > 0).then(|| {
            format!(
                "{}: {} samples lost in {} gaps were interpolated at {rate} (the longest {:.4} s, before line {}): the track is less accurate where they fall in a swing{advice}",
                path.display(),
                self.samples,
                self.gaps,
                self.largest_s,
                self.largest_line
            )
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run(stamps: &[f64], max_s: f64) -> crate::Result<(Vec<f64>, Filled)> {
        let mut g = GapFiller::new(100.0, max_s);
        let mut out = Vec::new();
        for (k, &t) in stamps.iter().enumerate() {
            let s = ImuSample::new(t, [t, 0.0, 0.0], [0.0; 3]);
            g.push(Path::new("f.csv"), k + 2, t, &s, None, None, |x, _, _| {
                out.push(x.t_s);
                Ok::<(), crate::Error>(())
            })?;
            out.push(t);
        }
        Ok((out, g.filled()))
    }

    /// Jitter below half a period fills nothing; one and two lost periods fill one and two
    /// samples on the line between their neighbours.
    #[test]
    fn whole_lost_periods_are_filled() {
        let (t, f) = run(&[0.0, 0.0104, 0.0196, 0.04, 0.07], 1.0).unwrap();
        assert_eq!(f.gaps, 2);
        assert_eq!(f.samples, 3);
        assert_eq!((f.largest_s, f.largest_line), (0.07 - 0.04, 6));
        let want = [0.0, 0.0104, 0.0196, 0.0298, 0.04, 0.05, 0.06, 0.07];
        assert_eq!(t.len(), want.len());
        for (a, b) in t.iter().zip(want) {
            assert!((a - b).abs() < 1e-12, "{t:?}");
        }
    }

    /// A rate twice the sensor's loses a sample in every interval: refused once that is clear,
    /// naming the rate the stamps give.
    #[test]
    fn a_wrong_rate_is_refused() {
        let stamps: Vec<f64> = (0..300).map(|k| k as f64 * 0.02).collect();
        let e = run(&stamps, 1.0).unwrap_err().to_string();
        assert!(
            e.starts_with("f.csv:103: t_s: samples lost in 101 of the 101 intervals so far: --rate 100 Hz is not the sensor's rate (the stamps say about 50.000000 Hz)"),
            "{e}"
        );
    }

    /// With the stamps' own period, jitter under half a period passes unfilled, whole lost
    /// periods are filled, a time that does not increase and a gap past the limit are errors
    /// naming the line and the flag.
    #[test]
    fn the_stamps_own_period_fills_gaps_and_lets_jitter_pass() {
        let mut g = GapFiller::with_clock(100.0, 0.15, Clock::Stamps);
        let mut out = Vec::new();
        let mut push = |g: &mut GapFiller, k: usize, t: f64| {
            let s = ImuSample::new(t, [t, 0.0, 0.0], [0.0; 3]);
            g.push(Path::new("f.csv"), k + 2, t, &s, None, None, |x, _, _| {
                out.push(x.t_s);
                Ok::<(), crate::Error>(())
            })
        };
        for (k, t) in [0.0, 0.01, 0.012, 0.02, 0.05].into_iter().enumerate() {
            push(&mut g, k, t).unwrap();
        }
        assert_eq!(g.filled().samples, 2);
        let e = push(&mut g, 5, 0.05).unwrap_err().to_string();
        assert!(
            e.starts_with("f.csv:7: t_s: time 0.05 s does not increase"),
            "{e}"
        );
        let e = push(&mut g, 5, 0.25).unwrap_err().to_string();
        assert!(
            e.starts_with("f.csv:7: t_s: gap of 0.200000 s") && e.contains("--fill-gaps"),
            "{e}"
        );
        // Two samples filled in the 30 ms interval; the refused rows emitted nothing.
        assert_eq!(out, [0.03, 0.04]);
    }

    /// Regular stamps give their period, a lost sample's interval left out; too few or bursty
    /// intervals give none.
    #[test]
    fn the_period_of_regular_stamps() {
        let mut d = vec![0.0025; 200];
        d[10] = 0.0075;
        d[11] = 0.005;
        assert!((stamp_period_s(&d).unwrap() - 0.0025).abs() < 1e-15);
        assert_eq!(stamp_period_s(&d[..10]), None);
        let jitter: Vec<f64> = (0..200)
            .map(|k| 0.0025 * (1.0 + 0.5 * ((k % 5) as f64 - 2.0) / 2.0))
            .collect();
        assert_eq!(stamp_period_s(&jitter), None);
    }

    /// Bursty stamps and a gap past the limit are errors naming the line.
    #[test]
    fn bursty_stamps_and_long_gaps_are_refused() {
        let e = run(&[0.0, 0.01, 0.012], 1.0).unwrap_err().to_string();
        assert!(e.starts_with("f.csv:4: t_s") && e.contains("bursty"), "{e}");
        let e = run(&[0.0, 0.01, 0.52], 0.5).unwrap_err().to_string();
        assert!(
            e.starts_with("f.csv:4: t_s") && e.contains("50 samples lost at 100 Hz"),
            "{e}"
        );
    }
}
