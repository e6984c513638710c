//! The streaming `zupt run`: an input read in two passes, its trajectory written as it is
//! estimated, in memory that does not grow with the input.
//!
//! - **Pass 1** reads the rows in the file's own units, checks their order, and gathers what
//!   the unit, axis and time-base decisions need ([`zupt_core::input::Scan`]); a regular file
//!   of [`PARALLEL_SCAN_BYTES`] or more in two halves on two threads, with the one-thread
//!   scan's result and first error.
//! - **Pass 2** reads them again, brings each to SI units and the body frame, checks it
//!   ([`zupt_core::io::plausible`], [`zupt_core::io::interval`]), and pushes it through the
//!   [`Navigator`]; every output goes to the trajectory file and to the summary's statistics
//!   ([`Stats`]) at once.
//!
//! A regular file is opened twice. Anything else (standard input, a pipe, a FIFO, process
//! substitution) is read once, into an unnamed temporary file (into memory only where no
//! temporary file can be made), so it is never read twice. `--smooth` needs the whole record
//! and holds it.

use crate::error::{Error, Result};
use std::io::{BufRead, Read, Write};
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use zupt_core::config::Config;
use zupt_core::gaps::Clock;
use zupt_core::input;
use zupt_core::io::csv::CsvReader;
use zupt_core::io::{self, Format};
use zupt_core::navigator::Navigator;
use zupt_core::{ImuSample, Output};

mod scan;
mod stats;
mod summary;

pub use scan::PARALLEL_SCAN_BYTES;
use scan::{scan_in_two, scan_whole};
pub use stats::{PlotPoint, PlotPoints, Stats, TruthTrack, ARMSE_ALIGN_M};
pub use summary::{RunChecks, RunSummary, StrideSummary, StrideTruth};

/// Bytes of a file looked at to recognise its format and preset.
pub const HEAD_BYTES: usize = 64 * 1024;
/// Read buffer of an input file (bytes).
const READ_BUFFER: usize = 1 << 20;
/// Write buffer of the spooled copy of a pipe (bytes).
const SPOOL_BUFFER: usize = 1 << 20;
/// Most points a `--plot` picture draws: outputs are taken at a fixed stride to stay below.
pub const PLOT_POINTS: usize = 20_000;

/// Refuse the first bytes of an input that is not a text table: a NUL byte, or
/// [`HEAD_BYTES`] without a line break.
///
/// # Errors
/// A message naming the input and the byte.
pub fn check_text_head(label: &Path, head: &[u8]) -> Result<()> {
    if let Some(k) = head.iter().position(|&b| b == 0) {
        return Err(format!(
            "{}: byte {} is a NUL: not a text file (give a CSV or a vendor's text export)",
            label.display(),
            k + 1
        )
        .into());
    }
    if head.len() == HEAD_BYTES && !head.contains(&b'\n') {
        return Err(format!(
            "{}: no line break in the first {HEAD_BYTES} bytes: not a CSV",
            label.display()
        )
        .into());
    }
    Ok(())
}

/// Where a run's input comes from.
#[derive(Debug)]
pub enum Source {
    /// A regular file, opened once per pass.
    File(PathBuf),
    /// Standard input, a pipe or a FIFO, copied once into an unnamed temporary file.
    Spooled {
        /// Its name in messages.
        label: PathBuf,
        /// The copy (already unlinked: it vanishes with the process).
        file: std::fs::File,
    },
    /// Standard input, a pipe or a FIFO, read once into memory (where no temporary file can
    /// be made).
    Memory {
        /// Its name in messages.
        label: PathBuf,
        /// Its bytes.
        bytes: Vec<u8>,
    },
}

impl Source {
    /// The source of `--input` (`-` for standard input).
    ///
    /// # Errors
    /// A message naming the input when it cannot be read.
    pub fn new(input: &Path) -> Result<Self> {
        if input.as_os_str() == "-" {
            return Self::spool(PathBuf::from("<stdin>"), std::io::stdin().lock());
        }
        let md = std::fs::metadata(input).map_err(|e| crate::error::Error::io(input, e))?;
        if md.is_file() {
            return Ok(Source::File(input.to_path_buf()));
        }
        let f = std::fs::File::open(input).map_err(|e| crate::error::Error::io(input, e))?;
        Self::spool(input.to_path_buf(), f)
    }

    /// Copy `r` once into an unnamed temporary file (memory stays flat), or into memory where
    /// the temporary directory is not writable.
    fn spool(label: PathBuf, mut r: impl Read) -> Result<Self> {
        let err = |e| crate::error::Error::io(&label, e);
        // Look before copying: a stream of binary bytes or without lines (`/dev/zero`,
        // `/dev/urandom`) is refused at once, not copied for ever.
        let mut head = Vec::with_capacity(HEAD_BYTES);
        (&mut r)
            .take(HEAD_BYTES as u64)
            .read_to_end(&mut head)
            .map_err(err)?;
        check_text_head(&label, &head)?;
        let mut r = std::io::Cursor::new(head).chain(r);
        let tmp = std::env::temp_dir().join(format!(
            "zupt-input-{}-{:x}",
            std::process::id(),
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos())
        ));
        let made = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create_new(true)
            .open(&tmp);
        match made {
            Ok(mut file) => {
                let _ = std::fs::remove_file(&tmp);
                let mut w = std::io::BufWriter::with_capacity(SPOOL_BUFFER, &mut file);
                std::io::copy(&mut r, &mut w).map_err(err)?;
                w.flush().map_err(err)?;
                drop(w);
                Ok(Source::Spooled { label, file })
            }
            Err(_) => {
                let mut bytes = Vec::new();
                r.read_to_end(&mut bytes).map_err(err)?;
                Ok(Source::Memory { label, bytes })
            }
        }
    }

    /// Its name in messages.
    pub fn label(&self) -> &Path {
        match self {
            Source::File(p) => p,
            Source::Spooled { label, .. } | Source::Memory { label, .. } => label,
        }
    }

    /// A reader from its start.
    ///
    /// # Errors
    /// A message naming the file when it cannot be opened.
    pub fn open(&self) -> Result<Box<dyn BufRead + '_>> {
        match self {
            Source::File(p) => {
                let f = std::fs::File::open(p).map_err(|e| crate::error::Error::io(p, e))?;
                Ok(Box::new(std::io::BufReader::with_capacity(READ_BUFFER, f)))
            }
            Source::Spooled { label, file } => {
                use std::io::{Seek, SeekFrom};
                let mut f = file
                    .try_clone()
                    .map_err(|e| crate::error::Error::io(label, e))?;
                // The clones share one offset; the passes read one after the other.
                f.seek(SeekFrom::Start(0))
                    .map_err(|e| crate::error::Error::io(label, e))?;
                Ok(Box::new(std::io::BufReader::with_capacity(READ_BUFFER, f)))
            }
            Source::Memory { bytes, .. } => Ok(Box::new(&bytes[..])),
        }
    }

    /// Its first [`HEAD_BYTES`] bytes, cut at the last line end, as text (invalid UTF-8
    /// replaced; the readers report it with its line).
    ///
    /// # Errors
    /// A message naming the file when it cannot be read.
    pub fn head(&self) -> Result<String> {
        let mut buf = Vec::with_capacity(HEAD_BYTES);
        self.open()?
            .take(HEAD_BYTES as u64)
            .read_to_end(&mut buf)
            .map_err(|e| crate::error::Error::io(self.label(), e))?;
        if buf.len() == HEAD_BYTES {
            if let Some(end) = buf.iter().rposition(|&b| b == b'\n') {
                buf.truncate(end + 1);
            }
        }
        Ok(String::from_utf8_lossy(&buf).into_owned())
    }
}

/// Under `--rate`, a jump of the time stamps longer than this (s) is a warning: no burst of a
/// PC's clock lasts a second, but a logger paused or a file of two sessions does.
pub const FORCED_GAP_WARN_S: f64 = 1.0;

/// One row of pass 2: the sample (SI, body frame), its stance flag and true position if the
/// file has them.
pub type FedRow = (ImuSample, Option<bool>, Option<Vector3<f64>>);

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
    filled: std::sync::Mutex<zupt_core::gaps::Filled>,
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
        let e = Error::from;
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
            let r = CsvReader::new(&label, source.open()?, pyshoe, &spec).map_err(e)?;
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
                return Err(e.into());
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
    pub fn filled(&self) -> zupt_core::gaps::Filled {
        *self.filled.lock().expect("lock")
    }

    /// Pass 2 collected: the samples (SI, body frame), their stance flags and true positions
    /// where the input has them (a [`io::Record`] is this iterator collected).
    ///
    /// # Errors
    /// As [`Prepared::feed`].
    pub fn collect(&self) -> Result<Collected> {
        let mut c = Collected {
            samples: Vec::with_capacity(self.n),
            stance: self.has_stance.then(|| Vec::with_capacity(self.n)),
            truth_pos_m: self.has_truth.then(|| Vec::with_capacity(self.n)),
        };
        self.feed(|(s, st, tr)| {
            c.samples.push(s);
            if let (Some(v), Some(x)) = (c.stance.as_mut(), st) {
                v.push(x);
            }
            if let (Some(v), Some(x)) = (c.truth_pos_m.as_mut(), tr) {
                v.push(x);
            }
            Ok(())
        })?;
        Ok(c)
    }

    /// Pass 2: every row in SI units and the body frame, checked, to `f`.
    ///
    /// # Errors
    /// The reader's error or an implausible sample or gap (naming the line), or `f`'s error.
    pub fn feed(&self, mut f: impl FnMut(FedRow) -> Result<()>) -> Result<()> {
        match &self.kind {
            Kind::Record(rec) => {
                for (k, s) in rec.samples.iter().enumerate() {
                    f((
                        *s,
                        rec.stance.as_ref().map(|z| z[k]),
                        rec.truth_pos_m.as_ref().map(|p| p[k]),
                    ))?;
                }
                Ok(())
            }
            Kind::Openshoe(source) => {
                let label = source.label();
                let mut rows = io::openshoe::OpenshoeRows::new(label, source.open()?);
                while let Some((_, s)) = rows.next_row().map_err(Error::from)? {
                    f((s, None, None))?;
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
                let e = Error::from;
                let mut r = CsvReader::new(label, source.open()?, *pyshoe, spec).map_err(e)?;
                let mut filler = self.fill_rate_hz.map(|rate| {
                    zupt_core::gaps::GapFiller::with_clock(rate, self.fill_max_s, self.fill_clock)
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
                while let Some(row) = r.next_row().map_err(e)? {
                    let mut s = transform.apply(i, &row.sample);
                    io::plausible(label, row.line, &s).map_err(e)?;
                    if let (Some(p), Some(mean)) = (prev, gaps) {
                        io::interval(label, row.line, p, s.t_s, mean).map_err(e)?;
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
                        let r: Result<()> = g.push(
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
                                f((ImuSample { t_s, ..x }, st, tr))?;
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
                    f((s, row.stance, row.truth_pos_m))?;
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
///   (a counter's default [`zupt_core::gaps::DEFAULT_FILL_S`]);
/// - time stamps and no `--rate`: their own period when they are regular
///   ([`zupt_core::gaps::stamp_period_s`]), up to `--fill-gaps` or by default
///   [`zupt_core::gaps::DEFAULT_FILL_S`];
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
    match (zupt_core::gaps::stamp_period_s(&head), spec.fill_gaps_s) {
        (Some(p), max) => Ok(Some((
            1.0 / p,
            max.unwrap_or(zupt_core::gaps::DEFAULT_FILL_S),
            Clock::Stamps,
        ))),
        (None, Some(_)) => Err(
            "--fill-gaps: the time stamps are too irregular to give the sensor's period (fewer than nine in ten of the first intervals within 30 % of it): give --rate HZ, the sensor's sample rate, with --fill-gaps".into(),
        ),
        (None, None) => Ok(None),
    }
}

/// Samples (or outputs) handed between the threads of [`stream`] at a time.
const BATCH: usize = 8192;
/// Batches in flight between two threads: memory stays a few MB whatever the input.
const IN_FLIGHT: usize = 4;

/// Stream `input` through a navigator for `cfg` (or, with `smooth`, the smoother over the
/// whole record): each output to `writer` and `stats`. `external` feeds the file's stance
/// column to the detector.
///
/// Three threads share the work: one reads and checks the input and runs the stance detector,
/// one runs the filter ([`Navigator::push_detected`]) and the statistics, one formats and
/// writes the trajectory. They hand each other batches of
/// 8,192 in order through bounded channels, so results do not depend on the threads'
/// timing and memory does not grow with the input.
///
/// # Errors
/// The input's, the estimator's (prefixed by the input's name) or the writer's error.
pub fn stream(
    input: &Prepared,
    label: &Path,
    cfg: &Config,
    external: bool,
    smooth: bool,
    writer: Option<&mut crate::trajectory::TrajectoryWriter>,
    stats: &mut Stats,
) -> Result<()> {
    use std::sync::mpsc::sync_channel;
    let est = |source: zupt_core::Error| Error::Estimator {
        path: label.to_path_buf(),
        source,
    };
    std::thread::scope(|scope| {
        let (tx_out, rx_out) = sync_channel::<Vec<Output>>(IN_FLIGHT);
        let written = writer.map(|w| {
            scope.spawn(move || -> Result<()> {
                for batch in rx_out {
                    for o in &batch {
                        w.row(o)?;
                    }
                }
                Ok(())
            })
        });
        let mut out = Outbox {
            tx: written.is_some().then_some(tx_out),
            batch: Vec::with_capacity(BATCH),
            stopped: false,
        };
        let run = if smooth {
            smooth_whole(input, cfg, external, stats, &mut out, &est)
        } else {
            let (tx_in, rx_in) = sync_channel::<Result<Vec<Decided>>>(IN_FLIGHT);
            scope.spawn(move || {
                let mut det = zupt_core::navigator::detector(cfg);
                // True positions wait here while the detector holds their samples.
                let mut truths = std::collections::VecDeque::new();
                let mut batch = Vec::with_capacity(BATCH);
                let send = |batch: &mut Vec<Decided>| {
                    let full = std::mem::replace(batch, Vec::with_capacity(BATCH));
                    // A closed channel: the navigator stopped, and says why.
                    tx_in
                        .send(Ok(full))
                        .map_err(|_| Error::Invalid(String::new()))
                };
                let r = input.feed(|(s, st, truth)| {
                    truths.push_back(truth);
                    det.push(s, st.filter(|_| external), |x, z| {
                        batch.push((x, z, truths.pop_front().flatten()));
                    });
                    if batch.len() >= BATCH {
                        send(&mut batch)?;
                    }
                    Ok(())
                });
                let r = r.map(|()| {
                    det.finish(|x, z| batch.push((x, z, truths.pop_front().flatten())));
                    batch
                });
                let _ = tx_in.send(r);
            });
            navigate(rx_in, cfg, stats, &mut out, &est)
        };
        out.flush();
        drop(out);
        let wrote = written.map_or(Ok(()), |h| {
            h.join()
                .unwrap_or_else(|_| Err("writer thread failed".into()))
        });
        // The first error in stream order: the input's or the estimator's, else the writer's.
        run.and(wrote)
    })
}

/// Outputs on their way to the writer thread, a batch at a time.
struct Outbox {
    tx: Option<std::sync::mpsc::SyncSender<Vec<Output>>>,
    batch: Vec<Output>,
    /// The writer hung up (its error comes from its thread).
    stopped: bool,
}

impl Outbox {
    fn push(&mut self, o: &Output, stats: &mut Stats) {
        stats.output(o);
        if self.tx.is_some() {
            self.batch.push(*o);
            if self.batch.len() == BATCH {
                self.flush();
            }
        }
    }

    fn flush(&mut self) {
        if let Some(tx) = &self.tx {
            if !self.batch.is_empty() {
                let full = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH));
                self.stopped |= tx.send(full).is_err();
            }
        }
    }
}

/// A sample (SI, body frame) with its stance decision and true position.
type Decided = (ImuSample, bool, Option<Vector3<f64>>);

/// The navigator over the decided batches of the reader thread.
fn navigate(
    rx: std::sync::mpsc::Receiver<Result<Vec<Decided>>>,
    cfg: &Config,
    stats: &mut Stats,
    out: &mut Outbox,
    est: &dyn Fn(zupt_core::Error) -> Error,
) -> Result<()> {
    let mut nav = Navigator::new(cfg).map_err(est)?;
    for batch in rx {
        for (s, st, truth) in batch? {
            stats.input(&s, truth);
            nav.push_detected(s, st, |o| out.push(o, stats))
                .map_err(est)?;
        }
        if out.stopped {
            return Ok(());
        }
    }
    nav.finish_detected(|o| out.push(o, stats)).map_err(est)?;
    stats.aligned = nav.aligned();
    Ok(())
}

/// `--smooth`: the whole record through the smoother.
fn smooth_whole(
    input: &Prepared,
    cfg: &Config,
    external: bool,
    stats: &mut Stats,
    out: &mut Outbox,
    est: &dyn Fn(zupt_core::Error) -> Error,
) -> Result<()> {
    let (mut samples, mut stance) = (Vec::with_capacity(input.n), Vec::new());
    input.feed(|(s, st, truth)| {
        stats.input(&s, truth);
        samples.push(s);
        stance.push(st.unwrap_or(false));
        Ok(())
    })?;
    let res = zupt_core::smoother::run(cfg, &samples, external.then_some(&stance[..]));
    for o in &res.map_err(est)? {
        out.push(o, stats);
    }
    stats.aligned = zupt_core::navigator::alignment_of(cfg, &samples);
    Ok(())
}
