//! What the user declares about a CSV file: which columns hold the seven inputs, their units,
//! how the sensor's axes map onto the body frame, and whether the time base is forced to a
//! rate. Each choice left at `auto` is decided from the data, and the decision is reported in
//! [`crate::io::Record::notes`]; a declaration that the data contradict is a warning in
//! [`crate::io::Record::warnings`] that names the fix.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::io::{Record, STANDARD_GRAVITY};
use crate::state::ImuSample;

/// The seven inputs, in the order of [`ColumnMap::names`].
pub const INPUTS: [&str; 7] = ["t", "ax", "ay", "az", "gx", "gy", "gz"];

/// File column names for the seven inputs; a leading `*` matches any prefix
/// (`*scaledAccelX` matches `IMU.scaledAccelX`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ColumnMap {
    /// Patterns for t, ax, ay, az, gx, gy, gz.
    pub names: [String; 7],
}

impl std::str::FromStr for ColumnMap {
    type Err = String;
    /// `t=NAME,ax=NAME,ay=NAME,az=NAME,gx=NAME,gy=NAME,gz=NAME`, every key once.
    fn from_str(s: &str) -> Result<Self, String> {
        let mut names: [Option<String>; 7] = Default::default();
        for part in s.split(',') {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| format!("--columns: `{part}` is not KEY=NAME"))?;
            let i = INPUTS.iter().position(|x| *x == k.trim()).ok_or_else(|| {
                format!("--columns: unknown key `{k}` (t, ax, ay, az, gx, gy, gz)")
            })?;
            if names[i].is_some() {
                return Err(format!("--columns: `{k}` given twice"));
            }
            names[i] = Some(v.trim().to_string());
        }
        let mut out: [String; 7] = Default::default();
        for (i, n) in names.into_iter().enumerate() {
            out[i] = n.ok_or_else(|| format!("--columns: `{}` missing", INPUTS[i]))?;
        }
        Ok(ColumnMap { names: out })
    }
}

impl ColumnMap {
    /// Does the header name `col` match `pattern`?
    pub fn matches(pattern: &str, col: &str) -> bool {
        match pattern.strip_prefix('*') {
            Some(suffix) => col.ends_with(suffix),
            None => col == pattern,
        }
    }
}

/// Unit of the specific-force columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum AccUnit {
    /// Decide from the at-rest |f|: near g means m/s², near 1 means g.
    #[default]
    Auto,
    /// m/s².
    MPerS2,
    /// Standard gravities (9.80665 m/s²).
    G,
}

impl std::str::FromStr for AccUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(AccUnit::Auto),
            "m/s2" | "m/s^2" | "mps2" => Ok(AccUnit::MPerS2),
            "g" => Ok(AccUnit::G),
            _ => Err(format!("--acc-unit {s}: m/s2, g or auto")),
        }
    }
}

/// Unit of the angular-rate columns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum GyroUnit {
    /// Decide from the peak |ω|: a foot turns at up to about 20 rad/s, so a peak above 50
    /// means °/s.
    #[default]
    Auto,
    /// rad/s.
    RadPerS,
    /// °/s.
    DegPerS,
}

impl std::str::FromStr for GyroUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(GyroUnit::Auto),
            "rad/s" | "rps" => Ok(GyroUnit::RadPerS),
            "deg/s" | "dps" => Ok(GyroUnit::DegPerS),
            _ => Err(format!("--gyro-unit {s}: rad/s, deg/s or auto")),
        }
    }
}

/// Unit of the time column.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum TimeUnit {
    /// Decide from the mean interval: foot-mounted IMUs run at 50 Hz to 10 kHz, so the mean
    /// interval in seconds lies in [1e-4, 0.02]; the unit whose reading falls there is taken.
    #[default]
    Auto,
    /// Seconds.
    S,
    /// Milliseconds.
    Ms,
    /// Microseconds.
    Us,
    /// Nanoseconds.
    Ns,
}

impl TimeUnit {
    fn seconds(self) -> f64 {
        match self {
            TimeUnit::Auto | TimeUnit::S => 1.0,
            TimeUnit::Ms => 1e-3,
            TimeUnit::Us => 1e-6,
            TimeUnit::Ns => 1e-9,
        }
    }
    /// The unit as `--time-unit` spells it.
    pub fn name(self) -> &'static str {
        match self {
            TimeUnit::Auto | TimeUnit::S => "s",
            TimeUnit::Ms => "ms",
            TimeUnit::Us => "us",
            TimeUnit::Ns => "ns",
        }
    }
}

impl std::str::FromStr for TimeUnit {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(TimeUnit::Auto),
            "s" => Ok(TimeUnit::S),
            "ms" => Ok(TimeUnit::Ms),
            "us" | "µs" => Ok(TimeUnit::Us),
            "ns" => Ok(TimeUnit::Ns),
            _ => Err(format!("--time-unit {s}: s, ms, us, ns or auto")),
        }
    }
}

/// How sensor axes map onto the body frame: body axis i = `sign[i]` × sensor axis `axis[i]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct AxisMap {
    /// Sensor axis (0 x, 1 y, 2 z) of body x, y, z.
    pub axis: [usize; 3],
    /// Sign applied, ±1.
    pub sign: [i8; 3],
}

/// The axes declaration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Axes {
    /// Identity, except that a sensor whose z reads +g at rest (z up) is turned z down
    /// (`x=x,y=-y,z=-z`).
    #[default]
    Auto,
    /// As given.
    Map(AxisMap),
}

impl std::str::FromStr for Axes {
    type Err = String;
    /// `auto`, or `x=…,y=…,z=…` with each of `x y z -x -y -z` once.
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "auto" {
            return Ok(Axes::Auto);
        }
        let mut m = AxisMap {
            axis: [9; 3],
            sign: [1; 3],
        };
        for part in s.split(',') {
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| format!("--axes: `{part}` is not AXIS=±AXIS"))?;
            let i = ["x", "y", "z"]
                .iter()
                .position(|a| *a == k.trim())
                .ok_or_else(|| format!("--axes: unknown body axis `{k}` (x, y, z)"))?;
            let v = v.trim();
            let (sign, name) = match v.strip_prefix('-') {
                Some(n) => (-1, n),
                None => (1, v.strip_prefix('+').unwrap_or(v)),
            };
            let j = ["x", "y", "z"]
                .iter()
                .position(|a| *a == name)
                .ok_or_else(|| format!("--axes: unknown sensor axis `{v}`"))?;
            m.axis[i] = j;
            m.sign[i] = sign;
        }
        let mut seen = [false; 3];
        for a in m.axis {
            if a > 2 || seen[a] {
                return Err(format!(
                    "--axes {s}: give x, y and z once each, each from a different sensor axis"
                ));
            }
            seen[a] = true;
        }
        Ok(Axes::Map(m))
    }
}

impl AxisMap {
    /// The identity.
    pub const IDENTITY: AxisMap = AxisMap {
        axis: [0, 1, 2],
        sign: [1, 1, 1],
    };
    /// A z-up sensor turned z down about x.
    pub const Z_UP: AxisMap = AxisMap {
        axis: [0, 1, 2],
        sign: [1, -1, -1],
    };

    fn apply(&self, v: &Vector3<f64>) -> Vector3<f64> {
        Vector3::from_fn(|i, _| self.sign[i] as f64 * v[self.axis[i]])
    }

    fn describe(&self) -> String {
        let n = ["x", "y", "z"];
        (0..3)
            .map(|i| {
                format!(
                    "{}={}{}",
                    n[i],
                    if self.sign[i] < 0 { "-" } else { "" },
                    n[self.axis[i]]
                )
            })
            .collect::<Vec<_>>()
            .join(",")
    }

    /// Is this a proper rotation (determinant +1)? A reflection makes a left-handed frame.
    pub fn is_rotation(&self) -> bool {
        let m = nalgebra::Matrix3::from_fn(|i, j| {
            if self.axis[i] == j {
                self.sign[i] as f64
            } else {
                0.0
            }
        });
        m.determinant() > 0.0
    }
}

/// How far (relative) a declared `--rate` may lie from the rate the time stamps average
/// before it is a warning: a logger that loses a few per cent of its samples stays within it,
/// a rate of another setting (200 against 400 Hz) does not.
pub const RATE_TOLERANCE: f64 = 0.1;

/// Below this peak |ω| a declared °/s is not questioned (a record that only stands still
/// peaks below it in either unit); above it and up to 50, the record's swings turn slower in
/// °/s than any stride (at most 0.9 rad/s), while in rad/s they are a walk's.
pub const DEG_PER_S_LOWEST_STRIDE: f64 = 2.0;

/// Everything the user declares about a CSV input; the default decides everything from the data.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct InputSpec {
    /// Column names; `None` takes the format's own names.
    pub columns: Option<ColumnMap>,
    /// Specific-force unit.
    pub acc_unit: AccUnit,
    /// Angular-rate unit.
    pub gyro_unit: GyroUnit,
    /// Time unit.
    pub time_unit: TimeUnit,
    /// Axis mapping.
    pub axes: Axes,
    /// Force a uniform time base at this rate (Hz); time stamps are then only checked for order.
    pub rate_hz: Option<f64>,
    /// Skip (and count) rows where one of the seven inputs is empty, as SensorConnect writes
    /// for channels not sampled on a row; otherwise such a row is an error.
    pub skip_empty_rows: bool,
    /// With `rate_hz`: fill lost samples in gaps up to this long (s) by interpolation
    /// ([`crate::gaps`]).
    #[serde(default)]
    pub fill_gaps_s: Option<f64>,
    /// Lines before the header that are skipped unread (a vendor's preamble).
    #[serde(default)]
    pub skip_rows: usize,
    /// Lines that start with this (after leading blanks) are comments, skipped anywhere.
    #[serde(default)]
    pub comment: Option<String>,
    /// The time column counts ticks of this many seconds (a sample counter at a known rate,
    /// Xsens's 10 kHz `SampleTimeFine`); it replaces `time_unit`.
    #[serde(default)]
    pub time_tick_s: Option<f64>,
    /// The time column wraps around at this value (in its own unit: 65,536 for a 16-bit packet
    /// counter): it is unwrapped as it is read.
    #[serde(default)]
    pub time_wrap: Option<f64>,
    /// The time column only orders the rows (a packet number), it is no clock: with
    /// `rate_hz` its span is not compared with the rate.
    #[serde(default)]
    pub time_is_counter: bool,
    /// The time column counts samples at this rate (Hz), a packet counter: a jump of the
    /// counter is lost samples, filled up to `fill_gaps_s` (default [`crate::gaps::DEFAULT_FILL_S`])
    /// without re-timing the rows.
    #[serde(default)]
    pub counter_rate_hz: Option<f64>,
}

/// Duration of the start taken as "at rest" for the unit and axis decisions (s): the
/// alignment's own assumption.
pub const REST_S: f64 = 0.2;

/// Most at-rest samples a [`Scan`] keeps: at least [`REST_S`] at rates up to 250 kHz.
pub const REST_CAP: usize = 50_000;

/// What the unit, axis and time-base decisions need of a whole input, gathered in one pass
/// over its rows in the file's own units (so a file can be decided on, then streamed).
#[derive(Debug, Clone, Default)]
pub struct Scan {
    /// Rows seen.
    pub n: usize,
    /// First and last row (raw units).
    pub first: Option<ImuSample>,
    /// The last row seen.
    pub last: Option<ImuSample>,
    /// Specific force of the first rows (raw units), at most [`REST_CAP`].
    pub rest_acc: Vec<Vector3<f64>>,
    /// Largest |angular rate| (raw units).
    pub peak_gyro: f64,
    /// The intervals between the first rows (raw units), at most [`HEAD_INTERVALS`]: their
    /// median decides the time unit, which one long gap would skew as the mean.
    pub head_dt: Vec<f64>,
}

/// Intervals of a record's first rows kept for the time unit's decision.
pub const HEAD_INTERVALS: usize = 1024;

impl Scan {
    /// Take one row into account.
    pub fn push(&mut self, s: &ImuSample) {
        if self.first.is_none() {
            self.first = Some(*s);
        }
        if let (Some(l), true) = (self.last, self.head_dt.len() < HEAD_INTERVALS) {
            self.head_dt.push(s.t_s - l.t_s);
        }
        self.last = Some(*s);
        self.n += 1;
        if self.rest_acc.len() < REST_CAP {
            self.rest_acc.push(s.acc_m_s2);
        }
        self.peak_gyro = self.peak_gyro.max(s.gyro_rad_s.norm());
    }

    /// Take the scan of the rows that follow this scan's rows into account (the scans of a
    /// file's parts, joined in file order, give the whole file's). This scan must have read
    /// the at-rest start ([`REST_CAP`] rows) if the other's specific force was not read.
    pub fn join(&mut self, later: &Scan) {
        if self.first.is_none() {
            self.first = later.first;
        }
        if let (Some(a), Some(b)) = (self.last, later.first) {
            if self.head_dt.len() < HEAD_INTERVALS {
                self.head_dt.push(b.t_s - a.t_s);
            }
        }
        let room = HEAD_INTERVALS.saturating_sub(self.head_dt.len());
        self.head_dt
            .extend(later.head_dt.iter().take(room).copied());
        if later.last.is_some() {
            self.last = later.last;
        }
        self.n += later.n;
        let room = REST_CAP.saturating_sub(self.rest_acc.len());
        self.rest_acc
            .extend(later.rest_acc.iter().take(room).copied());
        self.peak_gyro = self.peak_gyro.max(later.peak_gyro);
    }

    /// The scan of a record's samples.
    pub fn of(samples: &[ImuSample]) -> Self {
        let mut s = Self::default();
        for x in samples {
            s.push(x);
        }
        s
    }

    /// Mean interval (s) of the samples once `tr` brought them to seconds: the span over the
    /// number of intervals, which time-stamp jitter does not move.
    pub fn mean_dt_s(&self, tr: &Transform) -> Option<f64> {
        let (a, b) = (self.first?, self.last?);
        (self.n > 1).then(|| (tr.time(self.n - 1, b.t_s) - tr.time(0, a.t_s)) / (self.n - 1) as f64)
    }
}

/// The unit scales, time base and axis mapping decided for an input ([`decide`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transform {
    /// Seconds per time unit.
    pub time_scale: f64,
    /// A forced time base: first time (s) and rate (Hz).
    pub forced: Option<(f64, f64)>,
    /// m/s² per accelerometer unit.
    pub acc_scale: f64,
    /// rad/s per gyro unit.
    pub gyro_scale: f64,
    /// Sensor axes onto the body frame.
    pub map: AxisMap,
}

impl Transform {
    /// Time (s) of row `i` (0-based) stamped `t` in the file's unit.
    pub fn time(&self, i: usize, t: f64) -> f64 {
        match self.forced {
            Some((t0, rate)) => t0 + i as f64 / rate,
            None if self.time_scale != 1.0 => t * self.time_scale,
            None => t,
        }
    }

    /// A time stamp `t` in the file's unit, in seconds (the file's clock, whatever the forced
    /// time base).
    pub fn stamp_s(&self, t: f64) -> f64 {
        if self.time_scale != 1.0 {
            t * self.time_scale
        } else {
            t
        }
    }

    /// Row `i` (0-based) in seconds, m/s², rad/s and the body frame.
    pub fn apply(&self, i: usize, s: &ImuSample) -> ImuSample {
        ImuSample {
            t_s: self.time(i, s.t_s),
            acc_m_s2: self.map.apply(&(s.acc_m_s2 * self.acc_scale)),
            gyro_rad_s: self.map.apply(&(s.gyro_rad_s * self.gyro_scale)),
        }
    }
}

/// Bring a freshly parsed record to seconds, m/s², rad/s and the body frame as `spec` says,
/// recording each decision and each contradiction.
pub fn apply(rec: &mut Record, spec: &InputSpec) {
    let scan = Scan::of(&rec.samples);
    let Some(tr) = decide(&scan, spec, &mut rec.notes, &mut rec.warnings) else {
        return;
    };
    for (i, s) in rec.samples.iter_mut().enumerate() {
        *s = tr.apply(i, s);
    }
}

/// RMS variation of the specific force over a window, relative to its mean, up to which the
/// window counts as at rest: 5 %, the tolerance of the at-rest gravity check
/// ([`crate::checks`]). A stand's noise lies far below (a MEMS accelerometer's 0.01 m/s² is
/// 0.1 % of g), a step far above (its swing carries several g).
pub const QUIET_SPREAD: f64 = 0.05;

/// The variation of the specific forces `acc` about their mean, relative to it (mean square):
/// `Σ|f − f̄|² / (n |f̄|²)`, free of the unit; infinite for a zero mean or no sample.
pub fn relative_spread(acc: impl Iterator<Item = Vector3<f64>> + Clone) -> f64 {
    let (mut sum, mut n) = (Vector3::zeros(), 0usize);
    for f in acc.clone() {
        sum += f;
        n += 1;
    }
    if n == 0 {
        return f64::INFINITY;
    }
    let mean = sum / n as f64;
    let m2 = mean.norm_squared();
    if m2 == 0.0 {
        return f64::INFINITY;
    }
    acc.map(|f| (f - mean).norm_squared()).sum::<f64>() / (n as f64 * m2)
}

/// The window of `len` consecutive samples of `acc` (raw units) taken as at rest: the first
/// one if its specific force varies by at most [`QUIET_SPREAD`] of its mean (RMS), otherwise
/// the one that varies least relative to its mean (`Σ|f − f̄|² / (len |f̄|²)`, a measure free of
/// the unit; the earliest of equals): a foot-flat when the record starts mid-walk. Its first
/// index and its mean. Running sums over the sliding window: O(1) a sample, no allocation.
pub fn quietest_window(acc: &[Vector3<f64>], len: usize) -> (usize, Vector3<f64>) {
    let len = len.clamp(1, acc.len().max(1));
    let mean_at = |s: usize| {
        acc[s..(s + len).min(acc.len())]
            .iter()
            .sum::<Vector3<f64>>()
            / len as f64
    };
    if acc.len() <= len {
        return (0, mean_at(0));
    }
    let k = len as f64;
    let spread = |sum: &Vector3<f64>, sq: f64| {
        let m2 = (sum / k).norm_squared();
        if m2 > 0.0 {
            (sq / k - m2).max(0.0) / m2
        } else {
            f64::INFINITY
        }
    };
    let mut sum: Vector3<f64> = acc[..len].iter().sum();
    let mut sq: f64 = acc[..len].iter().map(|f| f.norm_squared()).sum();
    let (mut best, mut best_spread) = (0, spread(&sum, sq));
    if best_spread <= QUIET_SPREAD * QUIET_SPREAD {
        return (0, mean_at(0));
    }
    for s in 1..=acc.len() - len {
        let (out, inn) = (acc[s - 1], acc[s + len - 1]);
        sum += inn - out;
        sq += inn.norm_squared() - out.norm_squared();
        let v = spread(&sum, sq);
        if v < best_spread {
            (best, best_spread) = (s, v);
        }
    }
    // (The mean summed afresh: the running sum carries the rounding of every step.)
    (best, mean_at(best))
}

/// Decide the units, time base and axes of an input from its [`Scan`] and the user's `spec`,
/// recording each decision in `notes` and each contradiction, with its fix, in `warnings`.
/// `None` for an input without rows.
pub fn decide(
    scan: &Scan,
    spec: &InputSpec,
    notes: &mut Vec<String>,
    warnings: &mut Vec<String>,
) -> Option<Transform> {
    let n = scan.n;
    let (first, last) = (scan.first?, scan.last?);
    // Time.
    let span = last.t_s - first.t_s;
    let mean_raw = if n > 1 { span / (n - 1) as f64 } else { 0.0 };
    let unit = match spec.time_unit {
        _ if spec.time_tick_s.is_some() || spec.time_is_counter => TimeUnit::S,
        TimeUnit::Auto => {
            // The median of the first intervals: a gap (a paused logger) skews the mean.
            let typical = if scan.head_dt.is_empty() {
                mean_raw
            } else {
                crate::metrics::median(scan.head_dt.clone())
            };
            let u = [TimeUnit::S, TimeUnit::Ms, TimeUnit::Us, TimeUnit::Ns]
                .into_iter()
                .find(|u| {
                    let dt = typical * u.seconds();
                    (1e-4..=0.02).contains(&dt)
                })
                .unwrap_or(TimeUnit::S);
            if n > 1 {
                notes.push(format!(
                    "time unit auto: {} (mean interval {mean_raw} {}; --time-unit to declare it)",
                    u.name(),
                    u.name()
                ));
            }
            u
        }
        u => u,
    };
    let k = spec.time_tick_s.unwrap_or_else(|| unit.seconds());
    let mut tr = Transform {
        time_scale: k,
        forced: None,
        acc_scale: 1.0,
        gyro_scale: 1.0,
        map: AxisMap::IDENTITY,
    };
    if let Some(rate) = spec.rate_hz {
        tr.forced = Some((tr.time(0, first.t_s), rate));
        notes.push(format!("time base forced to {rate} Hz (--rate)"));
        let stamped = span * k;
        if n > 1 && stamped > 0.0 && !spec.time_is_counter {
            let stamp_hz = (n - 1) as f64 / stamped;
            if (stamp_hz / rate - 1.0).abs() > RATE_TOLERANCE {
                warnings.push(format!(
                    "--rate {rate} Hz, but the time stamps average {stamp_hz:.1} Hz: the record is re-timed to {:.1} s from the {stamped:.1} s its stamps span (a --rate re-times every row and hides lost samples); drop --rate if the stamps are right",
                    (n - 1) as f64 / rate
                ));
            }
        }
    }
    // The quietest REST_S of the start, in the sensor's own units: the at-rest start itself
    // when the record starts at rest, a foot-flat when it starts mid-walk.
    let dt = scan.mean_dt_s(&tr).unwrap_or(0.01);
    let n_rest = ((REST_S / dt).round() as usize)
        .clamp(1, n)
        .min(scan.rest_acc.len());
    let (rest_from, mean_f) = quietest_window(&scan.rest_acc, n_rest);
    let fnorm = mean_f.norm();
    let looks_g = (fnorm - 1.0).abs() < 0.25;
    let looks_si = (fnorm - STANDARD_GRAVITY).abs() < 0.25 * STANDARD_GRAVITY;
    tr.acc_scale = match spec.acc_unit {
        AccUnit::Auto => {
            let (scale, name) = if looks_g {
                (STANDARD_GRAVITY, "g")
            } else {
                (1.0, "m/s²")
            };
            let over = if rest_from == 0 {
                format!("the first {n_rest} samples")
            } else {
                format!(
                    "samples {}–{}, the quietest of the record's start, which moves",
                    rest_from + 1,
                    rest_from + n_rest
                )
            };
            notes.push(format!(
                "accelerometer unit auto: {name} (at-rest |f| = {fnorm:.3} over {over}; --acc-unit to declare it)"
            ));
            if !looks_g && !looks_si {
                warnings.push(format!(
                    "the at-rest |specific force| is {fnorm:.3}, near neither 1 g nor 9.8 m/s²: the record does not start at rest, or its accelerometer unit is neither; declare it with --acc-unit"
                ));
            }
            scale
        }
        AccUnit::MPerS2 => {
            if looks_g {
                warnings.push(format!(
                    "declared m/s² but the at-rest |specific force| is {fnorm:.3}, near 1: the accelerometer looks like it is in g; use --acc-unit g"
                ));
            }
            1.0
        }
        AccUnit::G => {
            if looks_si {
                warnings.push(format!(
                    "declared g but the at-rest |specific force| is {fnorm:.3}, near 9.8: the accelerometer looks like it is in m/s²; use --acc-unit m/s2"
                ));
            }
            STANDARD_GRAVITY
        }
    };
    let peak = scan.peak_gyro;
    let deg = std::f64::consts::PI / 180.0;
    tr.gyro_scale = match spec.gyro_unit {
        GyroUnit::Auto => {
            let (scale, name) = if peak > 50.0 {
                (deg, "°/s")
            } else {
                (1.0, "rad/s")
            };
            notes.push(format!(
                "gyro unit auto: {name} (peak |ω| = {peak:.1}; --gyro-unit to declare it)"
            ));
            scale
        }
        GyroUnit::RadPerS => {
            if peak > 50.0 {
                warnings.push(format!(
                    "declared rad/s but the peak |angular rate| is {peak:.1}, far above a foot's (about 20 rad/s): the gyro looks like it is in °/s; use --gyro-unit deg/s"
                ));
            }
            1.0
        }
        GyroUnit::DegPerS => {
            if peak > DEG_PER_S_LOWEST_STRIDE && peak <= 50.0 {
                warnings.push(format!(
                    "declared °/s but the peak |angular rate| is {peak:.1}, {:.2} rad/s in °/s: slower than any stride (a foot swings at 5 to 20 rad/s, 300 to 1,000 °/s); the gyro looks like it is in rad/s; use --gyro-unit rad/s",
                    peak * deg
                ));
            }
            deg
        }
    };
    // Axes, decided on the at-rest specific force in the sensor frame.
    tr.map = match spec.axes {
        Axes::Map(m) => {
            if !m.is_rotation() {
                warnings.push(format!(
                    "--axes {} is a reflection (a left-handed body frame): negate one more axis",
                    m.describe()
                ));
            }
            m
        }
        Axes::Auto => {
            let fz = mean_f.z * tr.acc_scale;
            if fz > 0.5 * STANDARD_GRAVITY {
                notes.push(format!(
                    "axes auto: z reads {fz:+.2} m/s² at rest (z up), turned z down with x=x,y=-y,z=-z (--axes to declare it)"
                ));
                AxisMap::Z_UP
            } else {
                AxisMap::IDENTITY
            }
        }
    };
    let f_body = tr.map.apply(&(mean_f * tr.acc_scale));
    notes.push(format!(
        "at-rest specific force, body frame: [{:.3}, {:.3}, {:.3}] m/s² (level and z down reads about [0, 0, -9.8])",
        f_body.x, f_body.y, f_body.z
    ));
    if f_body.z > -0.5 * STANDARD_GRAVITY && fnorm > 0.0 {
        warnings.push(format!(
            "the at-rest specific force in the body frame is [{:.2}, {:.2}, {:.2}] m/s²: the body z axis does not point down; declare the mapping with --axes (for a z-up sensor x=x,y=-y,z=-z)",
            f_body.x, f_body.y, f_body.z
        ));
    }
    Some(tr)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::portable::Portable;
    use crate::state::ImuSample;

    fn rec(f: [f64; 3], w_peak: f64, dt: f64) -> Record {
        let samples = (0..400)
            .map(|k| {
                let w = if k > 200 { w_peak } else { 0.0 };
                ImuSample::new(k as f64 * dt, f, [0.0, w, 0.0])
            })
            .collect();
        Record {
            samples,
            ..Default::default()
        }
    }

    /// A `--rate` of twice the stamps' rate warns, naming the flag and both rates (the
    /// duration halved in silence before); one within a few per cent (lost samples) does not.
    #[test]
    fn a_rate_the_stamps_contradict_warns() {
        for (rate, warns) in [(400.0, true), (200.0, false), (195.0, false)] {
            let mut r = rec([0.0, 0.0, -9.8], 8.0, 0.005);
            apply(
                &mut r,
                &InputSpec {
                    rate_hz: Some(rate),
                    ..Default::default()
                },
            );
            let w = r.warnings.iter().any(|w| {
                w.starts_with(&format!(
                    "--rate {rate} Hz, but the time stamps average 200.0 Hz"
                ))
            });
            assert_eq!(w, warns, "{rate}: {:?}", r.warnings);
        }
    }

    /// A z-up sensor in g with rates in °/s and time in ms comes out in SI, z down, with every
    /// decision noted and no warning.
    #[test]
    fn auto_decides_units_axes_and_time() {
        let mut r = rec([0.0, 0.0, 1.0], 400.0, 4.0);
        apply(&mut r, &InputSpec::default());
        let s = &r.samples[300];
        assert!((s.t_s - 1.2).abs() < 1e-12);
        assert!((s.acc_m_s2.z + STANDARD_GRAVITY).abs() < 1e-12, "{s:?}");
        assert!((s.gyro_rad_s.y + 400f64.to_radians()).abs() < 1e-12);
        assert!(r.warnings.is_empty(), "{:?}", r.warnings);
        assert!(r.notes.iter().any(|n| n.contains("time unit auto: ms")));
        assert!(r.notes.iter().any(|n| n.contains("z up")));
    }

    /// Declared m/s² with at-rest |f| ≈ 1 warns and names the fix; so does rad/s with a peak
    /// of 400; SI data pass untouched and silent.
    #[test]
    fn contradictions_warn_with_the_fix() {
        let mut r = rec([0.0, 0.0, -1.0], 400.0, 0.004);
        let spec = InputSpec {
            acc_unit: AccUnit::MPerS2,
            gyro_unit: GyroUnit::RadPerS,
            ..Default::default()
        };
        apply(&mut r, &spec);
        assert!(
            r.warnings.iter().any(|w| w.contains("--acc-unit g")),
            "{:?}",
            r.warnings
        );
        assert!(r.warnings.iter().any(|w| w.contains("--gyro-unit deg/s")));
        // a walk in rad/s (peak 8) declared °/s
        let mut r = rec([0.0, 0.0, -9.8], 8.0, 0.004);
        apply(
            &mut r,
            &InputSpec {
                gyro_unit: GyroUnit::DegPerS,
                ..Default::default()
            },
        );
        assert!(
            r.warnings.iter().any(|w| w.contains("--gyro-unit rad/s")),
            "{:?}",
            r.warnings
        );
        let mut ok = rec([0.1, 0.0, -9.8], 8.0, 0.004);
        let before = ok.samples.clone();
        apply(&mut ok, &InputSpec::default());
        assert_eq!(ok.samples, before);
        assert!(ok.warnings.is_empty(), "{:?}", ok.warnings);
    }

    /// A record in g that starts mid-stride (its first 0.2 s swinging between 0.3 and 2.5 g)
    /// is decided on its quietest window, a foot-flat at 1 g: unit g, no contradiction. A
    /// record that starts at rest is decided on its start.
    #[test]
    fn a_record_that_starts_moving_is_decided_on_a_quiet_window() {
        let dt = 0.005;
        let samples = (0..2000)
            .map(|k| {
                let phase = (k % 200) as f64 / 200.0;
                let f = if phase < 0.6 {
                    let a = 1.4 + 1.1 * (std::f64::consts::TAU * phase / 0.6).psin();
                    [0.3 * a, 0.0, -a]
                } else {
                    [0.0, 0.0, -1.0 + 0.001 * (k as f64).psin()]
                };
                ImuSample::new(k as f64 * dt, f, [0.0, 0.0, 0.0])
            })
            .collect();
        let mut r = Record {
            samples,
            ..Default::default()
        };
        apply(&mut r, &InputSpec::default());
        assert!(
            r.notes
                .iter()
                .any(|n| n.contains("accelerometer unit auto: g")),
            "{:?}",
            r.notes
        );
        assert!(r.warnings.is_empty(), "{:?}", r.warnings);
        let still: Vec<_> = (0..100)
            .map(|k| Vector3::new(0.0, 0.0, -9.8 + 0.01 * (k as f64).pcos()))
            .collect();
        assert_eq!(quietest_window(&still, 40).0, 0);
    }

    #[test]
    fn column_and_axis_declarations_parse() {
        let c: ColumnMap = "t=time,ax=*AccX,ay=*AccY,az=*AccZ,gx=gx,gy=gy,gz=gz"
            .parse()
            .unwrap();
        assert!(ColumnMap::matches(&c.names[1], "IMU.scaledAccX"));
        assert!(!ColumnMap::matches(&c.names[0], "times"));
        assert!("t=a,ax=b".parse::<ColumnMap>().is_err());
        let Axes::Map(m) = "x=x,y=-y,z=-z".parse::<Axes>().unwrap() else {
            panic!()
        };
        assert_eq!(m, AxisMap::Z_UP);
        assert!(m.is_rotation());
        assert!("x=x,y=x,z=z".parse::<Axes>().is_err());
        let Axes::Map(r) = "x=x,y=y,z=-z".parse::<Axes>().unwrap() else {
            panic!()
        };
        assert!(!r.is_rotation());
    }
}
