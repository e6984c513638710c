//! The threshold of the adaptive detector: SHOE's statistic split into stance and motion by
//! its own distribution over the last seconds of the walk.
//!
//! A fixed γ fails on walks it was not tuned for because the statistic's two levels move: the
//! stance level with the sensor's noise density, its bandwidth (the sample rate) and the foot's
//! residual motion; the swing level with the gait speed. On a logarithmic axis both moves are
//! shifts, and the two levels stay decades apart (swing rates of several rad/s against stance
//! rates of hundredths). So the detector keeps a histogram of log₁₀ T over a sliding history and
//! puts γ at Otsu's split of it (the split that maximises the between-class variance, a
//! two-cluster decision), lowered by a margin towards the stance class. When the history is
//! not bimodal (standing still, or the first seconds of a record) it keeps the last split it
//! trusted; before it has one, it places γ a fixed number of decades above the quietest part
//! of the history. Two rules keep every stride's stance:
//!
//! - a stand longer than a foot-flat stops feeding the history, so that it does not outweigh
//!   the walk's own two levels;
//! - when no stance has been seen for longer than any swing lasts, and the span shows stride
//!   structure (a swing level well above its quietest window), windows near that quietest
//!   window are stance too: fast walking and running have a noisier stance than the split.
//!
//! Everything is causal and integer-counted, so the batch and the streaming detector agree
//! bit for bit, and the result does not depend on how the record is cut.

use crate::portable::Portable;
use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

use crate::config::AdaptiveParams;

/// Lowest log₁₀ T binned; below it everything falls in the first bin.
pub const LOG_MIN: f64 = -6.0;
/// Highest log₁₀ T binned; above it (and NaN) everything falls in the last bin.
pub const LOG_MAX: f64 = 14.0;
/// Bin width (decades).
pub const BIN_DECADES: f64 = 0.05;
/// Number of bins.
pub const BINS: usize = ((LOG_MAX - LOG_MIN) / BIN_DECADES) as usize;
/// How far (decades) a window may fall below the floor rule's quiet quantile while the history
/// still counts as a stand: a stand's noise spreads log₁₀ T by a few tenths of a decade, so one
/// decade (a factor √10 in RMS signal) below it is no longer the stand's noise.
pub const FLOOR_NOISE_DECADES: f64 = 1.0;
/// Largest history accepted (samples): 60 s at 10 kHz.
pub const MAX_HISTORY: usize = 600_000;

fn bin_of(t: f64) -> u16 {
    let l = t.plog10();
    if l.is_nan() {
        return (BINS - 1) as u16;
    }
    let b = ((l - LOG_MIN) / BIN_DECADES).floor();
    b.clamp(0.0, (BINS - 1) as f64) as u16
}

fn upper_edge(bin: usize) -> f64 {
    LOG_MIN + (bin + 1) as f64 * BIN_DECADES
}

fn centre(bin: usize) -> f64 {
    LOG_MIN + (bin as f64 + 0.5) * BIN_DECADES
}

/// Where the current threshold came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThresholdSource {
    /// Otsu's split of a bimodal history.
    Split,
    /// The last trusted split, kept while the history is unimodal.
    Kept,
    /// No split yet: the quiet floor of the history plus the separation.
    Floor,
}

/// The sliding histogram of log₁₀ T and the threshold it gives.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct AdaptiveThreshold {
    params: AdaptiveParams,
    capacity: usize,
    /// Consecutive stance windows after which windows stop entering the history.
    quiet_cap: usize,
    /// Consecutive stance windows so far.
    quiet_run: usize,
    /// Windows pushed so far.
    index: u64,
    /// Windows since the last stance of at least `min_stance_run` windows.
    since_stance: usize,
    /// Consecutive stance windows that count as a stance for the stride rule
    /// ([`crate::strides::MIN_STANCE_S`]).
    min_stance_run: usize,

    /// Windows in the stride span.
    stride_span: usize,
    /// Sliding minimum of the bins over the stride span.
    recent_min: SlidingExtreme,
    /// Sliding maximum of the bins over the stride span.
    recent_max: SlidingExtreme,
    /// Bins of the samples in the history, oldest first.
    ring: VecDeque<u16>,
    /// Counts per bin of `ring`.
    counts: Vec<u32>,
    /// Lowest and highest occupied bin.
    lo: u16,
    hi: u16,
    /// log₁₀ γ of the last trusted split.
    last_split: Option<f64>,
    /// The current log₁₀ γ and its source.
    current: (f64, ThresholdSource),
    /// The last γ as (log₁₀ γ, γ); not part of the state (NaN: none yet).
    #[serde(skip, default = "no_power")]
    power: (f64, f64),
}

fn no_power() -> (f64, f64) {
    (f64::NAN, f64::NAN)
}

impl AdaptiveThreshold {
    /// A tracker with `params` for a sample period `ts_s` (s).
    pub fn new(params: &AdaptiveParams, ts_s: f64) -> Self {
        let capacity = history_samples(params, ts_s);
        let stride_span = ((params.max_swing_s / ts_s).round() as usize).clamp(1, MAX_HISTORY);
        Self {
            params: *params,
            capacity,
            quiet_cap: ((params.max_foot_flat_s / ts_s).round() as usize).max(1),
            quiet_run: 0,
            index: 0,
            since_stance: 0,
            min_stance_run: ((crate::strides::MIN_STANCE_S / ts_s).round() as usize).max(1),
            stride_span,
            // A monotonic deque holds at most the span plus the window just pushed.
            recent_min: SlidingExtreme::new(false, stride_span + 1),
            recent_max: SlidingExtreme::new(true, stride_span + 1),
            ring: VecDeque::with_capacity(capacity),
            counts: vec![0; BINS],
            lo: 0,
            hi: 0,
            last_split: None,
            current: (LOG_MIN, ThresholdSource::Floor),
            power: no_power(),
        }
    }

    /// Add the statistic `t` of the newest window and return the threshold γ (linear) that
    /// decides it.
    pub fn push(&mut self, t: f64) -> f64 {
        let b = bin_of(t);
        // The extremes of the stride span (the last `max_swing_s`; not of the history).
        self.index += 1;
        let span = self.stride_span as u64;
        let quietest = centre(self.recent_min.push(self.index, b, span) as usize);
        let loudest = centre(self.recent_max.push(self.index, b, span) as usize);
        // Standing still longer than a foot-flat says nothing about the walk's two levels and
        // would outweigh them: such windows are decided but not added to the history. But while
        // γ is the floor rule's, a window more than [`FLOOR_NOISE_DECADES`] below the floor it
        // came from (the history's quiet quantile) means that floor was taken over motion (a
        // record that starts mid-walk), not over a stand, whose noise spreads log₁₀ T by a few
        // tenths of a decade: then the history goes on filling until it holds the stance level.
        let floor_edge = self.current.0 - self.params.min_separation_decades;
        let floor_over_motion =
            self.current.1 == ThresholdSource::Floor && quietest < floor_edge - FLOOR_NOISE_DECADES;
        let capped = self.quiet_run >= self.quiet_cap && !floor_over_motion;
        if !capped {
            if self.ring.len() == self.capacity {
                let old = self.ring.pop_front().expect("full ring") as usize;
                self.counts[old] -= 1;
                if self.counts[old] == 0 && !self.ring.is_empty() {
                    while self.counts[self.lo as usize] == 0 {
                        self.lo += 1;
                    }
                    while self.counts[self.hi as usize] == 0 {
                        self.hi -= 1;
                    }
                }
            }
            if self.ring.is_empty() {
                (self.lo, self.hi) = (b, b);
            } else {
                (self.lo, self.hi) = (self.lo.min(b), self.hi.max(b));
            }
            self.ring.push_back(b);
            self.counts[b as usize] += 1;
            self.current = self.decide();
        }
        // Every stride has a stance: the quietest window of the last stride (a span longer than
        // any swing phase) plus the margin is stance, whatever the split says.
        let floor = quietest + self.params.stance_margin_decades;
        // A missed stance shows as a gap longer than a swing in a span that holds strides (a
        // swing level the separation above its quietest window; slow continuous motion has
        // none): then the stride's quietest windows are stance.
        let strides = loudest - quietest >= self.params.min_separation_decades;
        let log_gamma = if strides && self.since_stance >= self.stride_span {
            self.current.0.max(floor)
        } else {
            self.current.0
        };
        // γ changes only when its exponent does: the last power is kept.
        if log_gamma.to_bits() != self.power.0.to_bits() {
            self.power = (log_gamma, 10f64.ppowf(log_gamma));
        }
        let gamma = self.power.1;
        if t < gamma {
            self.quiet_run = self.quiet_run.saturating_add(1);
        } else {
            self.quiet_run = 0;
        }
        // A stance shorter than a foot-flat can be is a quiet moment of a swing, not the
        // stride's stance: it does not end the gap.
        if self.quiet_run >= self.min_stance_run {
            self.since_stance = 0;
        } else {
            self.since_stance = self.since_stance.saturating_add(1);
        }
        gamma
    }

    /// The current threshold: log₁₀ γ and where it came from.
    pub fn current(&self) -> (f64, ThresholdSource) {
        self.current
    }

    fn decide(&mut self) -> (f64, ThresholdSource) {
        let n = self.ring.len() as u64;
        // Otsu over the occupied bins, in bin units and integer sums (exact): the split after
        // bin i maximises w0 w1 (μ1 − μ0)² = (S w0 − s0 n)² / (w0 w1). Empty bins between the
        // classes give the same value bit for bit; the split is the middle of such a plateau.
        let (lo, hi) = (self.lo as usize, self.hi as usize);
        let total: u64 = (lo..=hi).map(|i| self.counts[i] as u64 * i as u64).sum();
        let mut best: Option<(f64, usize, usize, f64)> = None; // (between, first, last, separation)
        let (mut w0, mut s0) = (0u64, 0u64);
        for i in lo..hi {
            let c = self.counts[i] as u64;
            w0 += c;
            s0 += c * i as u64;
            let w1 = n - w0;
            if w0 == 0 {
                continue;
            }
            if w1 == 0 {
                break;
            }
            // Exact in f64: both products stay below 2⁵³ for the bounded history. (The counts
            // go through i64, whose conversion is one instruction; u64's takes several on
            // x86-64. The values are the same: all stay far below 2⁶³.)
            let f = |x: u64| x as i64 as f64;
            let num = f(total) * f(w0) - f(s0) * f(n);
            let den = f(w0) * f(w1);
            let between = num * num / den;
            match &mut best {
                Some(b) if between == b.0 && b.2 + 1 == i => b.2 = i,
                Some(b) if between <= b.0 => {}
                _ => best = Some((between, i, i, BIN_DECADES * num / den)),
            }
        }
        if let Some((_, first, last, sep)) = best {
            if sep >= self.params.min_separation_decades {
                let split = 0.5 * (upper_edge(first) + upper_edge(last));
                let g = split - self.params.stance_margin_decades;
                self.last_split = Some(g);
                return (g, ThresholdSource::Split);
            }
        }
        if let Some(g) = self.last_split {
            return (g, ThresholdSource::Kept);
        }
        // The quiet floor: the bin holding the `floor_quantile` of the history.
        let target = (self.params.floor_quantile * n as f64).max(1.0);
        let mut acc = 0.0;
        let mut floor = BINS - 1;
        for (i, c) in self.counts.iter().enumerate() {
            acc += *c as f64;
            if acc >= target {
                floor = i;
                break;
            }
        }
        (
            upper_edge(floor) + self.params.min_separation_decades,
            ThresholdSource::Floor,
        )
    }
}

/// The minimum (or maximum) of the last `span` values pushed, by a monotonic deque: O(1)
/// amortised a push, no allocation after the first `capacity` entries.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct SlidingExtreme {
    max: bool,
    /// (index, value), values increasing (min) or decreasing (max) from the front.
    q: VecDeque<(u64, u16)>,
}

impl SlidingExtreme {
    fn new(max: bool, capacity: usize) -> Self {
        Self {
            max,
            q: VecDeque::with_capacity(capacity),
        }
    }

    /// Push value `v` at `index`; returns the extreme over the indices `index − span + 1 ..= index`.
    fn push(&mut self, index: u64, v: u16, span: u64) -> u16 {
        let max = self.max;
        while self
            .q
            .back()
            .is_some_and(|x| if max { x.1 <= v } else { x.1 >= v })
        {
            self.q.pop_back();
        }
        self.q.push_back((index, v));
        while self.q.front().is_some_and(|x| x.0 + span <= index) {
            self.q.pop_front();
        }
        self.q.front().expect("just pushed").1
    }
}

/// Samples in the history for `params` at sample period `ts_s` (s), at least 1, at most
/// [`MAX_HISTORY`].
pub fn history_samples(params: &AdaptiveParams, ts_s: f64) -> usize {
    ((params.history_s / ts_s).round() as usize).clamp(1, MAX_HISTORY)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> AdaptiveParams {
        AdaptiveParams::default()
    }

    /// Two clusters four decades apart: the split falls between them, whatever their level.
    #[test]
    fn split_lies_between_the_clusters_at_any_level() {
        for shift in [-3.0, 0.0, 2.5, 5.0] {
            let mut a = AdaptiveThreshold::new(&params(), 0.005);
            let mut g = 0.0;
            for k in 0..2000 {
                let jitter = 0.2 * ((k as f64) * 0.37).psin();
                let l = if (k / 60) % 2 == 0 { 1.0 } else { 5.0 } + shift + jitter;
                g = a.push(10f64.ppowf(l));
            }
            let lg = g.plog10() - shift;
            assert!(lg > 1.2 && lg < 4.8, "shift {shift}: log γ {lg}");
            assert_eq!(a.current().1, ThresholdSource::Split);
        }
    }

    /// Noise only (standing still) is unimodal: no split; the floor rule puts γ the separation
    /// above the quiet level, so the noise is stance.
    #[test]
    fn standing_still_is_stance_from_the_first_sample() {
        let mut a = AdaptiveThreshold::new(&params(), 0.004);
        for k in 0..3000 {
            let t = 10f64.ppowf(1.0 + 0.3 * ((k as f64) * 1.3).psin());
            let g = a.push(t);
            assert!(t < g, "sample {k}: T {t} γ {g}");
        }
        assert_eq!(a.current().1, ThresholdSource::Floor);
    }

    /// After walking, a long stand keeps the walk's split (the history turns unimodal).
    #[test]
    fn a_stand_after_walking_keeps_the_split() {
        let p = params();
        let mut a = AdaptiveThreshold::new(&p, 0.01);
        for k in 0..1000 {
            let l = if (k / 30) % 2 == 0 { 1.0 } else { 6.0 };
            a.push(10f64.ppowf(l));
        }
        let walking = a.current().0;
        for _ in 0..history_samples(&p, 0.01) + 10 {
            a.push(10.0);
        }
        // (The stand stops entering the history after a foot-flat, so the split stays as it was.)
        assert_eq!(a.current().0, walking);
        assert_ne!(a.current().1, ThresholdSource::Floor);
    }

    /// After a long quiet stand, strides whose stance is four decades noisier than the stand
    /// (fast walking: log T 5.3 against 1.5; swing 7.5) still get a stance in every stride once
    /// the gap exceeds `max_swing_s`; slow continuous motion (log T 4–5.5, no swing level above
    /// it) is never taken for stance.
    #[test]
    fn every_stride_keeps_its_stance_but_slow_motion_is_motion() {
        let p = params();
        let ts = 0.005;
        let mut a = AdaptiveThreshold::new(&p, ts);
        for _ in 0..600 {
            a.push(10f64.ppowf(1.5)); // 3 s standing
        }
        // 20 strides of 0.8 s: 0.25 s stance at 10^5.3, 0.55 s swing at 10^7.5.
        let mut stance_per_stride = Vec::new();
        for _ in 0..20 {
            let mut n = 0;
            for k in 0..160 {
                let l = if k < 50 {
                    5.3 + 0.1 * (k as f64).psin()
                } else {
                    7.5
                };
                let t = 10f64.ppowf(l);
                if t < a.push(t) {
                    n += 1;
                }
            }
            stance_per_stride.push(n);
        }
        // No gap grows much past max_swing_s (1.5 s, two strides): the first two strides may
        // pass, then of two strides in a row one has stance; once the stand has left the
        // history (4 s), every stride has.
        assert!(stance_per_stride[2] > 0, "{stance_per_stride:?}");
        assert!(
            stance_per_stride[2..].windows(2).all(|w| w[0] + w[1] > 0),
            "{stance_per_stride:?}"
        );
        assert!(
            stance_per_stride[6..].iter().all(|n| *n > 0),
            "{stance_per_stride:?}"
        );
        let mut b = AdaptiveThreshold::new(&p, ts);
        for _ in 0..600 {
            b.push(10f64.ppowf(1.5));
        }
        for k in 0..2000 {
            let t = 10f64.ppowf(4.0 + 1.5 * ((k as f64) * 0.01).psin().abs());
            assert!(t >= b.push(t), "slow motion taken for stance at window {k}");
        }
    }

    /// A record that starts mid-walk, in a swing: the floor rule's first γ lies above the
    /// swing level, so everything reads as stance; the first stance a separation below that
    /// floor shows the floor was taken over motion, and from the third stride on every stride
    /// has its stance and every swing is motion. (With the history capped after a foot-flat as
    /// for a stand, the record stayed one stance to its end.)
    #[test]
    fn a_record_that_starts_mid_walk_finds_its_stances() {
        let p = params();
        let ts = 0.005;
        let mut a = AdaptiveThreshold::new(&p, ts);
        // 20 strides of 1 s: 0.6 s swing at 10^7 first, then 0.4 s stance at 10^2.5.
        let (mut stance_in_stance, mut stance_in_swing) = (Vec::new(), Vec::new());
        for _ in 0..20 {
            let (mut st, mut sw) = (0, 0);
            for k in 0..200 {
                let swing = k < 120;
                let l = if swing { 7.0 } else { 2.5 } + 0.2 * ((k as f64) * 0.7).psin();
                let t = 10f64.ppowf(l);
                if t < a.push(t) {
                    if swing {
                        sw += 1;
                    } else {
                        st += 1;
                    }
                }
            }
            stance_in_stance.push(st);
            stance_in_swing.push(sw);
        }
        assert!(
            stance_in_stance[2..].iter().all(|&n| n == 80),
            "{stance_in_stance:?}"
        );
        assert!(
            stance_in_swing[2..].iter().all(|&n| n == 0),
            "{stance_in_swing:?}"
        );
    }

    /// Zero, NaN and infinite statistics land in the end bins rather than panicking.
    #[test]
    fn degenerate_statistics_are_binned() {
        assert_eq!(bin_of(0.0), 0);
        assert_eq!(bin_of(f64::NAN) as usize, BINS - 1);
        assert_eq!(bin_of(f64::INFINITY) as usize, BINS - 1);
        let mut a = AdaptiveThreshold::new(&params(), 0.004);
        assert!(a.push(0.0).is_finite());
    }
}
