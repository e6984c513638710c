//! [`Prepared`]: an input decided on in pass 1, streamed in pass 2.

use std::path::Path;

use nalgebra::Vector3;

use super::scan::{scan_in_two, scan_whole};
use super::{Source, PARALLEL_SCAN_BYTES};
use crate::error::{Error, Result};
use crate::gaps::Clock;
use crate::input;
use crate::io::csv::CsvReader;
use crate::io::{self, Format};
use crate::state::Origin;
use crate::ImuSample;

/// Under `--rate`, a jump of the time stamps longer than this (s) is a warning: no burst of a
/// PC's clock lasts a second, but a logger paused or a file of two sessions does.
pub const FORCED_GAP_WARN_S: f64 = 1.0;

/// One row of pass 2: the sample (SI, body frame), its stance flag and true position if the
/// file has them, and whether it was read or filled in across lost samples.
pub type FedRow = (ImuSample, Option<bool>, Option<Vector3<f64>>, Origin);

/// A whole input in memory ([`Prepared::collect`]).
#[derive(Debug, Clone, Default)]
pub struct Collected {
    /// The samples (SI, body frame).
    pub samples: Vec<ImuSample>,
    /// Their stance flags, when the input has a stance column.
    pub stance: Option<Vec<bool>>,
    /// Their true positions (m), when the input has ground truth.
    pub truth_pos_m: Option<Vec<Vector3<f64>>>,
}

/// A run's input, decided on and ready to stream.
pub struct Prepared {
    /// Its format.
    pub format: Format,
    /// Samples.
    pub n: usize,
    /// Mean sample interval (s).
    pub mean_dt_s: Option<f64>,
    /// Does it carry a stance column?
    pub has_stance: bool,
    /// Does it carry ground truth?
    pub has_truth: bool,
    /// Exact repeats of the row before, dropped by the reader.
    pub duplicates: usize,
    /// The rate (Hz) lost samples are filled at (`--rate` with `--fill-gaps`, a packet
    /// counter's rate, or the period of regular time stamps), if any.
    pub fill_rate_hz: Option<f64>,
    /// The longest interval filled (s).
    fill_max_s: f64,
    /// Where `fill_rate_hz` comes from.
    pub fill_clock: Clock,
    /// The reader's decisions, for the user.
    pub notes: Vec<String>,
    /// The reader's warnings.
    pub warnings: Vec<String>,
    kind: Kind,
    /// What pass 2 filled (`--fill-gaps`), once it has run.
    filled: std::sync::Mutex<crate::gaps::Filled>,
    /// Under a forced time base without filling: the longest interval of the time stamps (s)
    /// and the line after it, once pass 2 has run.
    longest_stamp_gap: std::sync::Mutex<(f64, usize)>,
}

/// A delimited file and what pass 1 decided for it.
struct Delimited {
    source: Source,
    spec: input::InputSpec,
    pyshoe: bool,
    transform: input::Transform,
}

enum Kind {
    /// A delimited file streamed in pass 2.
    Csv(Box<Delimited>),
    /// OpenShoe's `data_inert.txt`, streamed in pass 2 as in pass 1.
    Openshoe(Source),
    /// A record parsed whole (a Sensor Logger export, samples in memory).
    Record(Box<io::Record>),
}

impl Prepared {
    /// Pass 1 over `source` in `format`: OpenShoe's `data_inert.txt` with its own reader (a
    /// declaration it would not use is refused, naming its flag), anything else delimited with
    /// the user's declarations ([`Prepared::csv`]). What `zupt run`, [`io::read_with`] and the
    /// engine open a file with.
    ///
    /// # Errors
    /// [`Error::Parse`] for a Sensor Logger format (a directory or zip, not one text: see
    /// [`io::sensorlogger::read`]) or a declaration OpenShoe's layout refuses; the reader's
    /// errors.
    pub fn open(source: Source, format: Format, user: &input::InputSpec) -> Result<Self> {
        match format {
            Format::Sensorlogger => Err(io::perr(
                source.label(),
                0,
                "format",
                "a Sensor Logger export is a directory or a zip of CSV files, not one text: give its path (crate::io::sensorlogger::read)",
            )),
            Format::Openshoe => {
                io::refuse_openshoe_declarations(source.label(), user)?;
                Self::openshoe(source)
            }
            _ => Self::csv(source, format, user),
        }
    }

    /// Pass 1 over a delimited `source` in `format` with the user's declarations; a regular
    /// file of [`PARALLEL_SCAN_BYTES`] or more is scanned in two halves at once
    /// ([`Prepared::csv_with`]).
    ///
    /// # Errors
    /// The reader's error, or a time that goes backwards, naming the line.
    pub fn csv(source: Source, format: Format, user: &input::InputSpec) -> Result<Self> {
        Self::csv_with(source, format, user, PARALLEL_SCAN_BYTES)
    }

    /// [`Prepared::csv`], scanning a regular file of `parallel_min_bytes` or more in two halves
    /// on two threads. The result, and the first error in file order, are the one-thread
    /// scan's (tested).
    ///
    /// # Errors
    /// As [`Prepared::csv`].
    pub fn csv_with(
        source: Source,
        format: Format,
        user: &input::InputSpec,
        parallel_min_bytes: u64,
    ) -> Result<Self> {
        let label = source.label().to_path_buf();
        let (spec, preset_notes) = match format {
            Format::Sensorconnect | Format::Xio | Format::Xsens | Format::Ximu => {
                io::preset_spec(&label, format, &source.head()?, user)?
            }
            _ => (user.clone(), Vec::new()),
        };
        // A preamble, comments or a wrapping counter: the two halves could not be cut apart.
        let whole_only = spec.skip_rows > 0 || spec.comment.is_some() || spec.time_wrap.is_some();
        let pyshoe = format == Format::Pyshoe;
        let size = match &source {
            Source::File(p) => std::fs::metadata(p).map_or(0, |m| m.len()),
            _ => 0,
        };
        let (
            scan,
            skipped,
            (reader_warnings, reader_notes),
            has_stance,
            has_truth,
            header_line,
            (duplicates, first_duplicate),
        ) = if let (Source::File(path), true) = (&source, size >= parallel_min_bytes && !whole_only)
        {
            scan_in_two(path, &label, pyshoe, &spec, size)?
        } else {
            let r = CsvReader::new(&label, source.open()?, pyshoe, &spec)?;
            scan_whole(r, &label)?
        };
        if scan.n == 0 {
            return Err(format!(
                "{}:{}: data: no data rows after the header",
                label.display(),
                header_line
            )
            .into());
        }
        if duplicates >= scan.n {
            return Err(format!(
                "{}: {duplicates} of the {} rows repeat the row before exactly: the time column does not advance (give the time stamps' column with --columns t=NAME)",
                label.display(),
                duplicates + scan.n
            )
            .into());
        }
        let mut notes = preset_notes;
        notes.extend(reader_notes);
        let mut warnings = reader_warnings;
        if skipped > 0 {
            notes.push(io::skipped_note(skipped));
        }
        if let Some(line) = first_duplicate {
            notes.push(format!(
                "{}: {duplicates} rows repeat the row before exactly (the first at line {line}): dropped, as a logger resends a row after lost packets (checks.duplicate_rows)",
                label.display()
            ));
        }
        let transform =
            input::decide(&scan, &spec, &mut notes, &mut warnings).expect("rows were read");
        let fill = fill_plan(&spec, &scan, &transform)
            .map_err(|m| Error::from(format!("{}: {m}", label.display())))?;
        let mean_dt_s = match fill {
            // A counter whose lost samples are filled runs at its own rate.
            Some((rate, _, Clock::Declared)) if spec.counter_rate_hz.is_some() && scan.n > 1 => {
                Some(1.0 / rate)
            }
            // Regular stamps with lost samples: their mean interval counts the gaps, their
            // period does not (a record with none keeps its mean, and its bits).
            Some((rate, _, Clock::Stamps)) => scan.mean_dt_s(&transform).map(|m| {
                if m > (1.0 + LOST_MEAN_EXCESS) / rate {
                    1.0 / rate
                } else {
                    m
                }
            }),
            _ => scan.mean_dt_s(&transform),
        };
        Ok(Self {
            format,
            n: scan.n,
            mean_dt_s,
            has_stance,
            has_truth,
            duplicates,
            fill_rate_hz: fill.map(|f| f.0),
            fill_max_s: fill.map_or(0.0, |f| f.1),
            fill_clock: fill.map_or(Clock::Declared, |f| f.2),
            notes,
            warnings,
            kind: Kind::Csv(Box::new(Delimited {
                source,
                spec,
                pyshoe,
                transform,
            })),
            filled: Default::default(),
            longest_stamp_gap: Default::default(),
        })
    }

    /// Pass 1 over OpenShoe's `data_inert.txt` in `source` ([`io::openshoe::OpenshoeRows`],
    /// one row at a time): every row parsed and checked, then the samples' plausibility, as
    /// [`io::parse_text`] checks a whole text, so the first error is the same.
    ///
    /// # Errors
    /// The reader's error, naming the line and column, or an implausible sample.
    pub fn openshoe(source: Source) -> Result<Self> {
        let label = source.label().to_path_buf();
        let (mut n, mut first, mut last) = (0usize, 0.0f64, 0.0f64);
        let warnings = {
            let mut rows = io::openshoe::OpenshoeRows::new(&label, source.open()?);
            let mut implausible = None;
            while let Some((ln, s)) = rows.next_row()? {
                if n == 0 {
                    first = s.t_s;
                }
                last = s.t_s;
                n += 1;
                if implausible.is_none() {
                    implausible = io::plausible(&label, ln, &s).err();
                }
            }
            if let Some(e) = implausible {
                return Err(e);
            }
            rows.warnings().to_vec()
        };
        Ok(Self {
            format: Format::Openshoe,
            n,
            // io::Record::mean_dt_s's span over the intervals, to its bits.
            mean_dt_s: (n > 1).then(|| (last - first) / (n - 1) as f64),
            has_stance: false,
            has_truth: false,
            duplicates: 0,
            fill_rate_hz: None,
            fill_max_s: 0.0,
            fill_clock: Clock::Declared,
            notes: Vec::new(),
            warnings,
            kind: Kind::Openshoe(source),
            filled: Default::default(),
            longest_stamp_gap: Default::default(),
        })
    }

    /// A record parsed whole (already in SI units and checked).
    pub fn record(rec: io::Record, format: Format) -> Self {
        Self {
            format,
            n: rec.samples.len(),
            mean_dt_s: rec.mean_dt_s(),
            has_stance: rec.stance.is_some(),
            has_truth: rec.truth_pos_m.is_some(),
            duplicates: 0,
            fill_rate_hz: None,
            fill_max_s: 0.0,
            fill_clock: Clock::Declared,
            notes: rec.notes.clone(),
            warnings: rec.warnings.clone(),
            kind: Kind::Record(Box::new(rec)),
            filled: Default::default(),
            longest_stamp_gap: Default::default(),
        }
    }

    /// Is it a delimited file, streamed in pass 2 (not a record parsed whole)?
    pub fn is_delimited(&self) -> bool {
        matches!(self.kind, Kind::Csv(_))
    }

    /// Under `--rate` without `--fill-gaps`, a warning for a jump of the time stamps longer
    /// than [`FORCED_GAP_WARN_S`] (and 100 forced periods): the samples lost there vanish when
    /// the record is re-timed.
    pub fn forced_gap_warning(&self, label: &Path) -> Option<String> {
        let (gap, line) = *self.longest_stamp_gap.lock().expect("lock");
        let Kind::Csv(d) = &self.kind else {
            return None;
        };
        let rate = d.spec.rate_hz?;
        (gap > FORCED_GAP_WARN_S.max(100.0 / rate)).then(|| {
            format!(
                "{}:{line}: the time stamps jump by {gap:.3} s before this line, but --rate {rate} re-times every row: whatever was lost there vanishes from the track; drop --rate if the stamps are right, or fill short gaps with --fill-gaps",
                label.display()
            )
        })
    }

    /// Samples that pass 2 filled (`--fill-gaps`).
    pub fn filled(&self) -> crate::gaps::Filled {
        *self.filled.lock().expect("lock")
    }

    /// Pass 2 collected: the samples (SI, body frame), their stance flags and true positions
    /// where the input has them (a [`io::Record`] is this iterator collected).
    ///
    /// # Errors
    /// As [`Prepared::feed`].
    pub fn collect(&self) -> Result<Collected> {
        self.gather(None)
    }

    /// The reader's warnings with those that pass 2 found (samples filled, a forced time base
    /// over a jump of the stamps); complete once pass 2 has run.
    pub fn all_warnings(&self, label: &Path) -> Vec<String> {
        let mut w = self.warnings.clone();
        w.extend(
            self.fill_rate_hz
                .and_then(|rate| self.filled().warning(label, rate, self.fill_clock)),
        );
        w.extend(self.forced_gap_warning(label));
        w
    }

    /// Pass 2 collected into a [`io::Record`], with each sample's line, the reader's notes
    /// and every warning ([`Prepared::all_warnings`]).
    ///
    /// # Errors
    /// As [`Prepared::feed`].
    pub fn to_record(&self, label: &Path) -> Result<io::Record> {
        let mut lines = Vec::with_capacity(self.n);
        let c = self.gather(Some(&mut lines))?;
        Ok(io::Record {
            samples: c.samples,
            stance: c.stance,
            truth_pos_m: c.truth_pos_m,
            lines,
            notes: self.notes.clone(),
            warnings: self.all_warnings(label),
        })
    }

    /// Pass 2 into a [`Collected`], and each sample's line into `lines` when given.
    fn gather(&self, mut lines: Option<&mut Vec<usize>>) -> Result<Collected> {
        let mut c = Collected {
            samples: Vec::with_capacity(self.n),
            stance: self.has_stance.then(|| Vec::with_capacity(self.n)),
            truth_pos_m: self.has_truth.then(|| Vec::with_capacity(self.n)),
        };
        self.feed_lines(|line, (s, st, tr, _)| {
            c.samples.push(s);
            if let Some(l) = lines.as_mut() {
                l.push(line);
            }
            if let (Some(v), Some(x)) = (c.stance.as_mut(), st) {
                v.push(x);
            }
            if let (Some(v), Some(x)) = (c.truth_pos_m.as_mut(), tr) {
                v.push(x);
            }
            Ok::<(), Error>(())
        })?;
        Ok(c)
    }

    /// Pass 2: every row in SI units and the body frame, checked, to `f`.
    ///
    /// # Errors
    /// The reader's error or an implausible sample or gap (naming the line), or `f`'s error.
    pub fn feed<E: From<Error>>(
        &self,
        mut f: impl FnMut(FedRow) -> std::result::Result<(), E>,
    ) -> std::result::Result<(), E> {
        self.feed_lines(|_, row| f(row))
    }

    /// [`Prepared::feed`] with each row's 1-based line in the input (a filled sample: the line
    /// of the row after its gap).
    ///
    /// # Errors
    /// As [`Prepared::feed`].
    pub fn feed_lines<E: From<Error>>(
        &self,
        mut f: impl FnMut(usize, FedRow) -> std::result::Result<(), E>,
    ) -> std::result::Result<(), E> {
        match &self.kind {
            Kind::Record(rec) => {
                for (k, s) in rec.samples.iter().enumerate() {
                    f(
                        rec.lines.get(k).copied().unwrap_or(0),
                        (
                            *s,
                            rec.stance.as_ref().map(|z| z[k]),
                            rec.truth_pos_m.as_ref().map(|p| p[k]),
                            Origin::Measured,
                        ),
                    )?;
                }
                Ok(())
            }
            Kind::Openshoe(source) => {
                let label = source.label();
                let mut rows = io::openshoe::OpenshoeRows::new(label, source.open()?);
                while let Some((ln, s)) = rows.next_row()? {
                    f(ln, (s, None, None, Origin::Measured))?;
                }
                Ok(())
            }
            Kind::Csv(d) => {
                let Delimited {
                    source,
                    spec,
                    pyshoe,
                    transform,
                } = &**d;
                let label = source.label();
                let mut r = CsvReader::new(label, source.open()?, *pyshoe, spec)?;
                let mut filler = self.fill_rate_hz.map(|rate| {
                    crate::gaps::GapFiller::with_clock(rate, self.fill_max_s, self.fill_clock)
                });
                // The filler checks the intervals itself.
                let gaps = (spec.rate_hz.is_none() && filler.is_none())
                    .then_some(self.mean_dt_s)
                    .flatten();
                // A forced time base re-times the filled samples; a counter's stamps are the clock.
                let forced = spec.rate_hz.is_some();
                let (mut longest, mut prev_stamp) = ((0.0f64, 0usize), None::<f64>);
                // `i` counts the samples given to `f`, filled ones included: the forced time
                // base runs on through a gap.
                let (mut i, mut prev) = (0usize, None);
                let mut fill_prev = None::<f64>;
                while let Some(row) = r.next_row()? {
                    let mut s = transform.apply(i, &row.sample);
                    io::plausible(label, row.line, &s)?;
                    if let (Some(p), Some(mean)) = (prev, gaps) {
                        io::interval(label, row.line, p, s.t_s, mean)?;
                    }
                    prev = Some(s.t_s);
                    if forced && filler.is_none() {
                        let stamp = transform.stamp_s(row.sample.t_s);
                        if let Some(p) = prev_stamp {
                            if stamp - p > longest.0 {
                                longest = (stamp - p, row.line);
                            }
                        }
                        prev_stamp = Some(stamp);
                    }
                    if let Some(g) = &mut filler {
                        let stamp = transform.stamp_s(row.sample.t_s);
                        // The gap a filled sample stands in (s, the stamps' clock).
                        let gap_s = fill_prev.map_or(0.0, |p| stamp - p);
                        fill_prev = Some(stamp);
                        let r: std::result::Result<(), E> = g.push(
                            label,
                            row.line,
                            stamp,
                            &s,
                            row.stance,
                            row.truth_pos_m,
                            |x, st, tr| {
                                let t_s = if forced {
                                    transform.time(i, 0.0)
                                } else {
                                    x.t_s
                                };
                                let filled = Origin::Filled { gap_s };
                                f(row.line, (ImuSample { t_s, ..x }, st, tr, filled))?;
                                i += 1;
                                Ok(())
                            },
                        );
                        *self.filled.lock().expect("lock") = g.filled();
                        r?;
                        if forced {
                            s.t_s = transform.time(i, 0.0);
                        }
                    }
                    f(row.line, (s, row.stance, row.truth_pos_m, Origin::Measured))?;
                    i += 1;
                }
                *self.longest_stamp_gap.lock().expect("lock") = longest;
                Ok(())
            }
        }
    }
}

/// How far (relative) the mean interval of regular time stamps may exceed their period before
/// the record counts as having lost samples, and the filter runs on the period: 0.1 %.
const LOST_MEAN_EXCESS: f64 = 1e-3;

/// What pass 2 fills, if anything: rate (Hz), longest interval (s) and clock.
/// - `--rate` with `--fill-gaps`, or a packet counter: the declared rate, up to `--fill-gaps`
///   (a counter's default [`crate::gaps::DEFAULT_FILL_S`]);
/// - time stamps and no `--rate`: their own period when they are regular
///   ([`crate::gaps::stamp_period_s`]), up to `--fill-gaps` or by default
///   [`crate::gaps::DEFAULT_FILL_S`];
/// - `--rate` alone re-times every row and fills nothing.
///
/// # Errors
/// `--fill-gaps` on stamps too irregular to give a period, naming `--rate`.
fn fill_plan(
    spec: &input::InputSpec,
    scan: &input::Scan,
    tr: &input::Transform,
) -> std::result::Result<Option<(f64, f64, Clock)>, String> {
    let declared = spec.rate_hz.or(spec.counter_rate_hz);
    if let Some(rate) = declared {
        return Ok(spec.fill_gaps_s.map(|max| (rate, max, Clock::Declared)));
    }
    let head: Vec<f64> = scan.head_dt.iter().map(|&d| tr.stamp_s(d)).collect();
    match (crate::gaps::stamp_period_s(&head), spec.fill_gaps_s) {
        (Some(p), max) => Ok(Some((
            1.0 / p,
            max.unwrap_or(crate::gaps::DEFAULT_FILL_S),
            Clock::Stamps,
        ))),
        (None, Some(_)) => Err(
            "--fill-gaps: the time stamps are too irregular to give the sensor's period (fewer than nine in ten of the first intervals within 30 % of it): give --rate HZ, the sensor's sample rate, with --fill-gaps".into(),
        ),
        (None, None) => Ok(None),
    }
}
