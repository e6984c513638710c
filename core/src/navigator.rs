//! The streaming pipeline: initial alignment, stance detection and the filter, sample by sample.
//!
//! The same code serves `zupt run` (a whole file) and the FMU (one sample per `doStep`).
//! Outputs lag the input by the detector's look-ahead (W − 1 samples, see
//! [`crate::detector::StreamingDetector`]) and, at the start, by the alignment samples.
//!
//! The alignment assumes the foot at rest (OpenShoe's too). A record that starts moving is
//! aligned on its first quiet window instead: the first `alignment_samples` in a row whose
//! specific force varies by at most [`crate::input::QUIET_SPREAD`] of its mean and whose rate
//! stays below [`QUIET_RATE_RAD_S`], found within
//! [`MAX_ALIGNMENT_WAIT_S`]. The samples before it are held at the initial state (zero
//! position and velocity; [`Navigator::aligned`] counts them): the trajectory starts at that
//! window. A record with no quiet window that soon is aligned on its start, as before.

use crate::portable::Portable;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::config::{Config, GyroBiasInit};
#[cfg(test)]
use crate::detector::DetectorKind;
use crate::detector::StreamingDetector;
use crate::error::{Error, Result};
use crate::filter::Filter;
use crate::math;
use crate::stand::{self, stand_bias, StandBias};
use crate::state::{ImuSample, NavState, Origin};

/// The estimate after one processed sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Output {
    /// Index of the sample in the input (0-based).
    pub index: u64,
    /// Its time stamp (s).
    pub t_s: f64,
    /// State estimate after the sample.
    pub state: NavState,
    /// Roll, pitch, yaw (rad).
    pub euler_rad: Vector3<f64>,
    /// The stance decision for the sample.
    pub stance: bool,
    /// Position σ, N, E, D (m).
    pub pos_std_m: Vector3<f64>,
    /// Yaw σ (rad).
    pub yaw_std_rad: f64,
}

/// Longest wait for a quiet alignment window (s of samples): a walk stands still at least once a
/// stride (a stride lasts at most about 2 s), so 5 s, the default stance gap that `zupt run`
/// warns about, holds several strides; with no quiet window by then the record is aligned on
/// its start.
pub const MAX_ALIGNMENT_WAIT_S: f64 = 5.0;

/// Where the alignment window of a whole record starts: the first `alignment_samples` in a row
/// at rest (`quiet`: [`crate::input::QUIET_SPREAD`], [`QUIET_RATE_RAD_S`]) that end within
/// [`MAX_ALIGNMENT_WAIT_S`], else 0 (the start). [`Navigator`] finds the same window as the
/// samples stream in.
pub fn alignment_start(cfg: &Config, samples: &[ImuSample]) -> usize {
    let a = cfg.alignment_samples;
    let last = alignment_wait(cfg).min(samples.len());
    (a..=last)
        .find(|&n| quiet(samples[n - a..n].iter()))
        .map_or(0, |n| n - a)
}

/// The [`Alignment`] of a whole record ([`alignment_start`]; `None` for no sample), as
/// [`Navigator::aligned`] reports it after the record.
pub fn alignment_of(cfg: &Config, samples: &[ImuSample]) -> Option<Alignment> {
    let from = alignment_start(cfg, samples);
    let window =
        &samples[from.min(samples.len())..(from + cfg.alignment_samples).min(samples.len())];
    samples.get(from).map(|s| Alignment {
        held: from as u64,
        t_s: s.t_s,
        at_rest: quiet(window.iter()),
        stand: stand_of(cfg, &samples[from..]),
    })
}

/// The initial stand of `samples` (from the alignment window on) when `cfg` reads the gyro
/// bias from it.
pub fn stand_of(cfg: &Config, samples: &[ImuSample]) -> Option<StandBias> {
    (cfg.gyro_bias_init == GyroBiasInit::Stand).then(|| stand_bias(cfg, samples))
}

/// The initial state of the record `samples` aligned from `from` on ([`initial_state`] of the
/// alignment window), with the gyro bias of its initial stand where `cfg` asks for it
/// ([`stand_of`]).
pub fn initial_state_from(cfg: &Config, samples: &[ImuSample], from: usize) -> NavState {
    let n = cfg
        .alignment_samples
        .min(samples.len().saturating_sub(from));
    let mut x0 = initial_state(cfg, samples[from..from + n].iter());
    if let Some(b) = stand_of(cfg, &samples[from..]) {
        x0.bias_gyro_rad_s = b.bias_rad_s();
    }
    x0
}

/// Most samples the alignment waits for, whatever the sample period: 5 s at 20 kHz (the
/// buffer they take, about 6 MB, is bounded before any is read).
pub const MAX_ALIGNMENT_WAIT_SAMPLES: usize = 100_000;

/// Most samples the alignment waits for a quiet window ([`MAX_ALIGNMENT_WAIT_S`], at most
/// [`MAX_ALIGNMENT_WAIT_SAMPLES`]), at least the alignment's own.
fn alignment_wait(cfg: &Config) -> usize {
    let n = (MAX_ALIGNMENT_WAIT_S / cfg.sample_period_s).round();
    (n.min(MAX_ALIGNMENT_WAIT_SAMPLES as f64) as usize).max(cfg.alignment_samples)
}

/// Largest RMS angular rate (rad/s) of a quiet alignment window: a foot-flat in walking turns
/// at tenths of a rad/s (the quietest 0.1 s of a PyShoe training trial's strides,
/// 2017-11-22-11-30-14: 0.12–0.27 rad/s), a swing at several rad/s; within a swing the
/// specific force can hold still for a window while the foot turns. Over a 0.1 s window
/// 0.5 rad/s turns the foot by 3°, the order of the alignment's own error on a moving foot.
pub const QUIET_RATE_RAD_S: f64 = 0.5;

/// A window of samples at rest: its specific force varies by at most
/// [`crate::input::QUIET_SPREAD`] (RMS, relative to its mean) and its RMS angular rate is at
/// most [`QUIET_RATE_RAD_S`].
fn quiet<'a>(window: impl Iterator<Item = &'a ImuSample> + Clone) -> bool {
    let q = crate::input::QUIET_SPREAD;
    let (mut w2, mut n) = (0.0, 0usize);
    for s in window.clone() {
        w2 += s.gyro_rad_s.norm_squared();
        n += 1;
    }
    n > 0
        && w2 <= QUIET_RATE_RAD_S * QUIET_RATE_RAD_S * n as f64
        && crate::input::relative_spread(window.map(|s| s.acc_m_s2)) <= q * q
}

/// Initial roll and pitch (rad) from a mean specific force `f` (m/s², body frame), OpenShoe's formula.
pub fn align(f_mean: &Vector3<f64>) -> (f64, f64) {
    let roll = (-f_mean.y).patan2(-f_mean.z);
    let pitch = f_mean
        .x
        .patan2((f_mean.y * f_mean.y + f_mean.z * f_mean.z).sqrt());
    (roll, pitch)
}

/// The initial state from the alignment samples: roll and pitch from their mean specific force
/// ([`align`]), the configured heading, zero position, velocity and biases.
pub fn initial_state<'a>(cfg: &Config, samples: impl Iterator<Item = &'a ImuSample>) -> NavState {
    let (mut sum, mut n) = (Vector3::zeros(), 0usize);
    for s in samples {
        sum += s.acc_m_s2;
        n += 1;
    }
    let (roll, pitch) = align(&(sum / n.max(1) as f64));
    let r = math::dcm_from_euler(roll, pitch, cfg.initial_heading_rad);
    let mut x0 = NavState {
        q_nb: math::quat_from_dcm(&r),
        ..Default::default()
    };
    x0.normalize();
    x0
}

/// Check sample number `index` (0-based): finite, and later than the previous time `last_t` (s).
///
/// # Errors
/// [`Error::Sample`] naming the sample.
pub fn check_sample(s: &ImuSample, index: u64, last_t: Option<f64>) -> Result<()> {
    if !s.is_finite() {
        return Err(Error::Sample(format!(
            "sample {index} is not finite: {s:?}"
        )));
    }
    match last_t {
        Some(t) if s.t_s <= t => Err(Error::Sample(format!(
            "time {} s of sample {index} does not increase (previous {t} s)",
            s.t_s
        ))),
        _ => Ok(()),
    }
}

/// Where a record was aligned.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Alignment {
    /// Samples before the alignment window, held at the initial state (0 when the record
    /// starts at rest).
    pub held: u64,
    /// Time of the window's first sample (s).
    pub t_s: f64,
    /// The window is at rest (no quiet window was found when false: the record was aligned
    /// on its moving start).
    #[serde(default = "yes")]
    pub at_rest: bool,
    /// The initial stand the gyro bias was read from
    /// ([`crate::config::GyroBiasInit::Stand`]; `None` otherwise).
    #[serde(default)]
    pub stand: Option<StandBias>,
}

fn yes() -> bool {
    true
}

impl Alignment {
    /// The initial stand's note (its bias used) or warning (too short), if the gyro bias was
    /// to be read from it: `(is_warning, text)`.
    pub fn stand_message(&self) -> Option<(bool, String)> {
        self.stand.map(|b| b.message())
    }

    /// The warning for a record that starts moving (`None` for one that starts at rest).
    pub fn warning(&self) -> Option<String> {
        if self.held > 0 {
            Some(format!(
                "the record starts moving: the filter is aligned on its first quiet window, from t = {:.3} s, and the {} samples before it are held at the start (zero position and velocity) and left out of the truth's metrics; start the record at rest for a track from its first sample",
                self.t_s, self.held
            ))
        } else if !self.at_rest {
            Some(format!(
                "the record starts moving and no window of its first {MAX_ALIGNMENT_WAIT_S} s is at rest: the filter is aligned on moving samples, so its attitude and zero velocity start wrong; start the record at rest"
            ))
        } else {
            None
        }
    }
}

/// Alignment, detection and filtering of a sample stream.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Navigator {
    cfg: Config,
    detector: StreamingDetector,
    /// Samples waiting for the alignment: those held (the record's moving start), then the
    /// candidate window.
    align_buf: Vec<(ImuSample, bool)>,
    /// Where the filter was aligned, once it was: samples held before the alignment window,
    /// and the window's first time (s).
    #[serde(default)]
    aligned: Option<Alignment>,
    /// Where the alignment window starts in `align_buf` while the navigator waits for the end
    /// of the initial stand ([`crate::config::GyroBiasInit::Stand`]).
    #[serde(default)]
    stand_from: Option<usize>,
    /// Samples of the initial stand whose windows were tested so far.
    #[serde(default)]
    stand_checked: usize,
    filter: Option<Filter>,
    last_t: Option<f64>,
    pushed: u64,
    processed: u64,
    /// Samples the detector released in one push (reused).
    #[serde(skip, default)]
    ready: Vec<(ImuSample, bool)>,
}

impl Navigator {
    /// A navigator for `cfg`.
    ///
    /// # Errors
    /// [`Error::Config`] if the configuration is invalid.
    pub fn new(cfg: &Config) -> Result<Self> {
        cfg.validate()?;
        Ok(Self {
            cfg: *cfg,
            detector: detector(cfg),
            align_buf: Vec::with_capacity(cfg.alignment_samples),
            aligned: None,
            stand_from: None,
            stand_checked: 0,
            filter: None,
            last_t: None,
            pushed: 0,
            processed: 0,
            ready: Vec::new(),
        })
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.cfg
    }

    /// Samples pushed so far.
    pub fn pushed(&self) -> u64 {
        self.pushed
    }

    /// Samples processed by the filter so far (the outputs emitted).
    pub fn processed(&self) -> u64 {
        self.processed
    }

    /// The filter, once aligned.
    pub fn filter(&self) -> Option<&Filter> {
        self.filter.as_ref()
    }

    /// Where the filter was aligned (`None` before): for a record that starts moving, after
    /// the samples held at the initial state.
    pub fn aligned(&self) -> Option<Alignment> {
        self.aligned
    }

    /// Push one sample (and, for the external detector, its stance flag); `sink` receives every
    /// output that became available (zero, one, or the alignment batch).
    ///
    /// # Errors
    /// [`Error::Sample`] for a non-finite sample or a time that does not increase; the navigator
    /// is unchanged then. [`Error::Numerical`] if a filter update fails.
    pub fn push(
        &mut self,
        s: ImuSample,
        external_stance: Option<bool>,
        mut sink: impl FnMut(&Output),
    ) -> Result<()> {
        check_sample(&s, self.pushed, self.last_t)?;
        self.last_t = Some(s.t_s);
        self.pushed += 1;
        let mut ready = std::mem::take(&mut self.ready);
        self.detector
            .push(s, external_stance, |x, st| ready.push((x, st)));
        let mut res = Ok(());
        for (x, st) in ready.drain(..) {
            if res.is_ok() {
                res = self.process(x, Origin::Measured, st, &mut sink);
            }
        }
        self.ready = ready;
        res
    }

    /// Push one sample whose stance a detector of its own decided ([`detector`], run apart,
    /// for example in another thread), in the order that detector releases them. A navigator
    /// fed this way gives, output for output, what [`Navigator::push`] gives for the samples
    /// its own detector would have seen; end with [`Navigator::finish_detected`].
    ///
    /// # Errors
    /// As [`Navigator::push`].
    pub fn push_detected(
        &mut self,
        s: ImuSample,
        stance: bool,
        sink: impl FnMut(&Output),
    ) -> Result<()> {
        self.push_detected_from(s, Origin::Measured, stance, sink)
    }

    /// [`Navigator::push_detected`] for a sample of the given [`Origin`]: the filter adds
    /// [`crate::config::FilledSamples`]' noise over a filled one. (Samples buffered for the
    /// alignment count as measured: the window is chosen at rest, where a fill is exact.)
    ///
    /// # Errors
    /// As [`Navigator::push`].
    pub fn push_detected_from(
        &mut self,
        s: ImuSample,
        origin: Origin,
        stance: bool,
        mut sink: impl FnMut(&Output),
    ) -> Result<()> {
        check_sample(&s, self.pushed, self.last_t)?;
        self.last_t = Some(s.t_s);
        self.pushed += 1;
        self.process(s, origin, stance, &mut sink)
    }

    /// End of a stream fed by [`Navigator::push_detected`] (after its detector's own finish).
    ///
    /// # Errors
    /// [`Error::Numerical`] if a filter update fails.
    pub fn finish_detected(&mut self, mut sink: impl FnMut(&Output)) -> Result<()> {
        if self.filter.is_none() && !self.align_buf.is_empty() {
            let from = self.stand_from.unwrap_or(0);
            self.start_filter(from, &mut sink)?;
        }
        Ok(())
    }

    /// End of the stream: release the samples the detector still holds.
    ///
    /// # Errors
    /// As [`Navigator::push`].
    pub fn finish(&mut self, mut sink: impl FnMut(&Output)) -> Result<()> {
        let mut rest = Vec::new();
        self.detector.finish(|x, st| rest.push((x, st)));
        for (s, st) in rest {
            self.process(s, Origin::Measured, st, &mut sink)?;
        }
        if self.filter.is_none() && !self.align_buf.is_empty() {
            let from = self.stand_from.unwrap_or(0);
            self.start_filter(from, &mut sink)?;
        }
        Ok(())
    }

    fn process(
        &mut self,
        s: ImuSample,
        origin: Origin,
        stance: bool,
        sink: &mut impl FnMut(&Output),
    ) -> Result<()> {
        match self.filter.as_mut() {
            Some(f) => {
                f.step_from(&s, origin, stance)?;
                self.emit(&s, stance, sink);
            }
            None => {
                self.align_buf.push((s, stance));
                let (n, a) = (self.align_buf.len(), self.cfg.alignment_samples);
                if let Some(from) = self.stand_from {
                    self.start_after_stand(from, sink)?;
                } else if n >= a {
                    if quiet(self.align_buf[n - a..].iter().map(|b| &b.0)) {
                        if self.cfg.gyro_bias_init == GyroBiasInit::Stand {
                            self.stand_from = Some(n - a);
                            self.start_after_stand(n - a, sink)?;
                        } else {
                            self.start_filter(n - a, sink)?;
                        }
                    } else if n >= alignment_wait(&self.cfg) {
                        self.start_filter(0, sink)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// Align on the `alignment_samples` buffered from index `from` on (at most as many as there
    /// are), emit the samples before them at the initial state (held), then run the filter over
    /// the rest from the window's second sample on (its first is the initial state, as in
    /// OpenShoe).
    /// Start the filter aligned at `from` once the initial stand buffered from there is
    /// decided.
    /// The windows are tested as the samples arrive, each once, so waiting costs one window's
    /// test per sample; [`stand_bias`] then measures the same stand over the buffer.
    fn start_after_stand(&mut self, from: usize, sink: &mut impl FnMut(&Output)) -> Result<()> {
        let w = stand::window_len(&self.cfg);
        let len = self.align_buf.len() - from;
        let decided = if len >= stand::max_stand_samples(&self.cfg) {
            true
        } else if len < w {
            false
        } else {
            let f0 = stand::mean(self.align_buf[from..from + w].iter().map(|b| &b.0.acc_m_s2));
            let first = w.max(self.stand_checked + 1);
            self.stand_checked = len;
            (first..=len).any(|k| {
                let win = self.align_buf[from + k - w..from + k].iter().map(|b| &b.0);
                !stand::window_quiet(win, &f0)
            })
        };
        if decided {
            self.start_filter(from, sink)?;
        }
        Ok(())
    }

    fn start_filter(&mut self, from: usize, sink: &mut impl FnMut(&Output)) -> Result<()> {
        let buf = std::mem::take(&mut self.align_buf);
        (self.stand_from, self.stand_checked) = (None, 0);
        let window = &buf[from..(from + self.cfg.alignment_samples).min(buf.len())];
        let (x0, stand) = if self.cfg.gyro_bias_init == GyroBiasInit::Stand {
            let samples: Vec<ImuSample> = buf.iter().map(|b| b.0).collect();
            let x0 = initial_state_from(&self.cfg, &samples, from);
            (x0, stand_of(&self.cfg, &samples[from..]))
        } else {
            (initial_state(&self.cfg, window.iter().map(|b| &b.0)), None)
        };
        self.filter = Some(Filter::new(&self.cfg, x0, buf[from].0));
        self.aligned = Some(Alignment {
            held: from as u64,
            t_s: buf[from].0.t_s,
            at_rest: quiet(window.iter().map(|b| &b.0)),
            stand,
        });
        for (s, st) in &buf[..from] {
            self.emit(s, *st, sink);
        }
        self.emit(&buf[from].0, buf[from].1, sink);
        for (s, st) in &buf[from + 1..] {
            self.filter.as_mut().expect("just set").step(s, *st)?;
            self.emit(s, *st, sink);
        }
        Ok(())
    }

    fn emit(&mut self, s: &ImuSample, stance: bool, sink: &mut impl FnMut(&Output)) {
        let f = self.filter.as_ref().expect("filter running");
        let (pos_std_m, yaw_std_rad) = f.sigmas();
        let state = *f.state();
        sink(&Output {
            index: self.processed,
            t_s: s.t_s,
            state,
            euler_rad: state.euler_rad(),
            stance,
            pos_std_m,
            yaw_std_rad,
        });
        self.processed += 1;
    }
}

/// The stance detector a [`Navigator`] for `cfg` runs, for a caller that runs it apart and
/// feeds [`Navigator::push_detected`].
pub fn detector(cfg: &Config) -> StreamingDetector {
    StreamingDetector::new(&cfg.detector, cfg.gravity_m_s2, cfg.sample_period_s)
}

/// Run a navigator over a whole record and collect its outputs.
///
/// # Errors
/// As [`Navigator::push`].
pub fn run(cfg: &Config, samples: &[ImuSample], stance: Option<&[bool]>) -> Result<Vec<Output>> {
    let mut nav = Navigator::new(cfg)?;
    let mut out = Vec::with_capacity(samples.len());
    for (k, s) in samples.iter().enumerate() {
        nav.push(*s, stance.map(|z| z[k]), |o| out.push(*o))?;
    }
    nav.finish(|o| out.push(*o))?;
    Ok(out)
}

/// The stance decisions of `cfg`'s detector over a whole record (`stance`: the external
/// detector's flags), each with its sample, in the order the detector releases them: several
/// navigators whose configurations share the detector settings ([`Config::detector`],
/// gravity, sample period) can share one pass ([`run_detected`]).
pub fn detect(
    cfg: &Config,
    samples: &[ImuSample],
    stance: Option<&[bool]>,
) -> Vec<(ImuSample, bool)> {
    let mut det = detector(cfg);
    let mut out = Vec::with_capacity(samples.len());
    for (k, s) in samples.iter().enumerate() {
        det.push(*s, stance.map(|z| z[k]), |x, st| out.push((x, st)));
    }
    det.finish(|x, st| out.push((x, st)));
    out
}

/// [`run`] on the decisions of [`detect`] made with `cfg`'s detector settings: the same
/// outputs, bit for bit.
///
/// # Errors
/// As [`Navigator::push`].
pub fn run_detected(cfg: &Config, decided: &[(ImuSample, bool)]) -> Result<Vec<Output>> {
    let mut nav = Navigator::new(cfg)?;
    let mut out = Vec::with_capacity(decided.len());
    for (s, st) in decided {
        nav.push_detected(*s, *st, |o| out.push(*o))?;
    }
    nav.finish_detected(|o| out.push(*o))?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 3,000 samples at `cfg`'s period in alternating phases of 140: stance (quiet, level) and
    /// swing (a pitching foot), the first a swing if `swing_first`.
    fn strides(cfg: &Config, swing_first: bool) -> Vec<ImuSample> {
        (0..3000)
            .map(|k| {
                let t = k as f64 * cfg.sample_period_s;
                let swing = ((k / 140) % 2 == 0) == swing_first;
                let w = if swing { 3.0 * (t * 9.0).psin() } else { 0.0 };
                ImuSample::new(t, [0.5 * w, 0.1, -9.81 + w], [0.01, w, 0.002])
            })
            .collect()
    }

    /// One detection pass shared by several variants gives each what its own detector gives,
    /// bit for bit, for the adaptive, a fixed-threshold and the external detector.
    #[test]
    fn a_shared_detection_is_each_variants_own() {
        let cfg0 = Config::variant(1).unwrap();
        let samples: Vec<ImuSample> = (0..4000)
            .map(|k| {
                let t = k as f64 * cfg0.sample_period_s;
                let swing = (k / 150) % 2 == 1;
                let w = if swing { 2.5 * (t * 8.0).psin() } else { 0.0 };
                ImuSample::new(t, [0.4 * w, 0.2, -9.8 + w], [0.02, w, 0.001])
            })
            .collect();
        let flags: Vec<bool> = (0..samples.len()).map(|k| (k / 150) % 2 == 0).collect();
        for kind in [
            DetectorKind::Adaptive,
            DetectorKind::Shoe,
            DetectorKind::External,
        ] {
            let stance = (kind == DetectorKind::External).then_some(&flags[..]);
            let mut cfg = cfg0;
            cfg.detector.kind = kind;
            let decided = detect(&cfg, &samples, stance);
            for variant in 1..=7 {
                let mut c = Config::variant(variant).unwrap();
                c.detector.kind = kind;
                let key = |c: &Config| (c.detector, c.gravity_m_s2, c.sample_period_s);
                assert_eq!(
                    key(&c),
                    key(&cfg),
                    "the variants share the detector settings"
                );
                let own = run(&c, &samples, stance).unwrap();
                let shared = run_detected(&c, &decided).unwrap();
                assert_eq!(own.len(), shared.len(), "{kind:?} variant {variant}");
                for (a, b) in own.iter().zip(&shared) {
                    assert_eq!(a.state.pos_m, b.state.pos_m, "{kind:?} variant {variant}");
                    assert_eq!(a.pos_std_m, b.pos_std_m);
                    assert_eq!(a.stance, b.stance);
                }
            }
        }
    }

    /// Detection run apart and fed through `push_detected` gives the outputs of `push`, bit
    /// for bit: the navigator is the same pipeline cut between the detector and the filter.
    #[test]
    fn detection_apart_is_the_same_pipeline() {
        for variant in [1, 4] {
            let cfg = Config::variant(variant).unwrap();
            let samples = strides(&cfg, false);
            let whole = run(&cfg, &samples, None).unwrap();
            let mut det = detector(&cfg);
            let mut nav = Navigator::new(&cfg).unwrap();
            let mut decided = Vec::new();
            for s in &samples {
                det.push(*s, None, |x, st| decided.push((x, st)));
            }
            det.finish(|x, st| decided.push((x, st)));
            let mut apart = Vec::new();
            for (x, st) in decided {
                nav.push_detected(x, st, |o| apart.push(*o)).unwrap();
            }
            nav.finish_detected(|o| apart.push(*o)).unwrap();
            assert_eq!(whole.len(), apart.len());
            assert!(whole.iter().any(|o| o.stance) && whole.iter().any(|o| !o.stance));
            for (a, b) in whole.iter().zip(&apart) {
                assert_eq!(a, b, "variant {variant}");
            }
        }
    }

    /// A record that starts in a swing is aligned on its first quiet window, streaming as on
    /// the whole record ([`alignment_start`]): the samples before it keep the initial state
    /// (zero position and velocity), one output per sample still, and the filter moves from
    /// the window on. A record that starts at rest is aligned on its start, as OpenShoe aligns.
    #[test]
    fn a_record_that_starts_moving_is_aligned_on_its_first_quiet_window() {
        let cfg = Config::variant(1).unwrap();
        let samples = strides(&cfg, true);
        assert_eq!(alignment_start(&cfg, &samples), 140);
        let mut nav = Navigator::new(&cfg).unwrap();
        let mut out = Vec::new();
        for s in &samples {
            nav.push(*s, None, |o| out.push(*o)).unwrap();
        }
        nav.finish(|o| out.push(*o)).unwrap();
        let a = nav.aligned().unwrap();
        assert_eq!((a.held, a.t_s), (140, samples[140].t_s));
        assert_eq!(alignment_of(&cfg, &samples), Some(a));
        assert!(a.warning().is_some_and(|w| w.contains("t = 0.560 s")));
        assert_eq!(out.len(), samples.len());
        for o in &out[..141] {
            assert_eq!(o.state.pos_m, Vector3::zeros());
            assert_eq!(o.state.vel_m_s, Vector3::zeros());
        }
        assert!(out[400].state.pos_m.norm() > 0.0);
        let at_rest = &samples[140..];
        assert_eq!(alignment_start(&cfg, at_rest), 0);
        assert!(alignment_of(&cfg, at_rest).unwrap().warning().is_none());
        // Never at rest (swings only): aligned on the start, and said so.
        let moving: Vec<ImuSample> = samples.iter().take(140).copied().collect();
        let m = alignment_of(&cfg, &moving).unwrap();
        assert_eq!((m.held, m.at_rest), (0, false));
        assert!(m.warning().is_some_and(|w| w.contains("no window")));
        let sm = crate::smoother::run(&cfg, &samples, None).unwrap();
        assert_eq!(sm.len(), samples.len());
        assert!(sm[..140].iter().all(|o| o.state == sm[140].state));
    }
}
