//! A streaming reader of delimited IMU files: one row at a time from any [`BufRead`], in the
//! file's own units, with the header's columns matched once. Memory does not grow with the
//! file; [`crate::io::parse_csv_with`] collects its rows into a [`crate::io::Record`].
//!
//! A malformed row is an [`Error::Parse`] naming the file, the line and the column; a last line
//! with fewer fields than the header (a logger stopped mid-line) is dropped with a warning.
//!
//! In a file delimited by `;`, tab or whitespace, a number with a decimal comma (`0,005`: one
//! comma and no point, as spreadsheets write numbers in many European locales) is read as
//! `0.005`, and the first one read is named in a note ([`CsvReader::notes`]). In a
//! comma-delimited file a comma always separates fields. A time written as a date
//! (`2024-03-01 12:00:00.005`, [`crate::timestamp`]) is read as seconds since 1970 UTC, with a
//! note too.

use std::io::BufRead;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;

#[cfg(doc)]
use crate::error::Error;
use crate::error::Result;
use crate::input::{self, ColumnMap, InputSpec};
use crate::io::line::{self, Line};
use crate::io::perr;
use crate::state::ImuSample;

mod header;

/// One data row, in the file's own units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// 1-based line number in the file.
    pub line: usize,
    /// Time and the six inertial values, as written (units not yet applied).
    pub sample: ImuSample,
    /// The stance column (0/1), if the file has one.
    pub stance: Option<bool>,
    /// Ground-truth position (m, the file's frame), if the file has it.
    pub truth_pos_m: Option<Vector3<f64>>,
}

/// Column slots of a row: the seven inputs, then stance, then three truth columns.
const SLOT_STANCE: usize = 7;
const SLOT_TRUTH: usize = 8;
const SLOTS: usize = 11;
const NO_SLOT: u8 = u8::MAX;

/// Most columns a header may have: an IMU export has tens (MT Manager's widest, with every
/// quantity ticked, about a hundred); a header of more is not one, and its names are not held.
pub const MAX_COLUMNS: usize = 10_000;

/// Longest line read (bytes): a CSV row of an IMU is under a kilobyte and the widest header
/// ([`MAX_COLUMNS`] names) a few hundred; a longer line is not a row, and is not held.
pub const MAX_LINE_BYTES: usize = 1 << 20;

/// The reader; see the module documentation.
#[derive(Debug)]
pub struct CsvReader<R> {
    path: PathBuf,
    input: R,
    /// The line last read (1-based).
    line_no: usize,
    /// The header's line (1-based).
    header_line: usize,
    buf: Vec<u8>,
    delim: Option<u8>,
    names: Vec<String>,
    /// Slot of each file column ([`NO_SLOT`] for columns not read).
    slot_of: Vec<u8>,
    has_stance: bool,
    has_truth: bool,
    skip_empty_rows: bool,
    skipped: usize,
    warnings: Vec<String>,
    /// What was read in a way to mention: the first decimal comma, the first date.
    notes: Vec<String>,
    /// Which [`Written`] forms have their note.
    noted: [bool; 3],
    /// The time unit declared (or the preset's), if not seconds or `auto`: a date, which is
    /// in seconds, is then an error.
    time_unit: Option<input::TimeUnit>,
    done: bool,
    /// The input ends where the file ends: a short last line is a truncated one (dropped with
    /// a warning). False for a part of a file that other lines follow.
    tail: bool,
    /// Lines starting with this are comments ([`InputSpec::comment`]).
    comment: Option<Vec<u8>>,
    /// The time column's wrap-around ([`InputSpec::time_wrap`]) and the offset unwrapped so far.
    time_wrap: Option<f64>,
    wrap_offset: f64,
    /// The previous row's time (unwrapped, the file's unit) and line, and its bytes.
    prev: Option<(f64, usize)>,
    prev_buf: Vec<u8>,
    /// Exact repeats of the row before, dropped, and the first one's line.
    duplicates: usize,
    first_duplicate: Option<usize>,
}

/// Lines after a header that lacks the columns searched for the real one (a preamble).
const HEADER_SEARCH_LINES: usize = 50;

/// A field without the double quotes a CSV writer may put around it (`"0.5"` is `0.5`).
fn unquote(f: &[u8]) -> &[u8] {
    match f {
        [b'"', inner @ .., b'"'] => inner,
        _ => f,
    }
}

/// A line of a file as a message shows it: printable characters only, at most 120 of them.
fn shown(text: &str) -> String {
    const MAX: usize = 120;
    let clean: String = text
        .chars()
        .map(|c| if c.is_control() { '?' } else { c })
        .take(MAX + 1)
        .collect();
    if clean.chars().count() > MAX {
        clean.chars().take(MAX).collect::<String>() + "…"
    } else {
        clean
    }
}

/// The delimiter of a header line: `,` `;` or tab, whichever it has most of; none of them means
/// whitespace.
pub fn delimiter(header: &str) -> Option<char> {
    [',', ';', '\t']
        .into_iter()
        .map(|c| (header.matches(c).count(), c))
        .filter(|x| x.0 > 0)
        .max_by_key(|x| x.0)
        .map(|x| x.1)
}

/// Split `line` at `delim` (trimming each field) or, for `None`, at runs of whitespace.
fn fields(line: &str, delim: Option<u8>) -> impl Iterator<Item = &str> {
    let (a, b) = match delim {
        Some(c) => (Some(line.split(c as char).map(str::trim)), None),
        None => (None, Some(line.split_ascii_whitespace())),
    };
    a.into_iter().flatten().chain(b.into_iter().flatten())
}

impl<R: BufRead> CsvReader<R> {
    /// Exact repeats of the row before, dropped (a logger resending a row after lost packets).
    pub fn duplicates(&self) -> usize {
        self.duplicates
    }

    /// The line of the first dropped repeat.
    pub fn first_duplicate(&self) -> Option<usize> {
        self.first_duplicate
    }

    /// The header's line (1-based).
    pub fn header_line(&self) -> usize {
        self.header_line
    }

    /// The header's column names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Does the file have a stance column?
    pub fn has_stance(&self) -> bool {
        self.has_stance
    }

    /// Does the file have ground-truth position columns?
    pub fn has_truth(&self) -> bool {
        self.has_truth
    }

    /// Rows skipped because one of the seven inputs was empty (`skip_empty_rows`).
    pub fn skipped(&self) -> usize {
        self.skipped
    }

    /// Warnings so far (a dropped truncated last line).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Notes on how the values were read: the first decimal comma and the first time written
    /// as a date, each with its line and column.
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// Read the next non-blank line into `buf` (without its line end); false at the end.
    fn next_line(&mut self) -> Result<bool> {
        loop {
            let got = line::read_line(&mut self.input, &mut self.buf, &self.path)?;
            if got == Line::End {
                return Ok(false);
            }
            self.line_no += 1;
            if got == Line::TooLong {
                return Err(perr(
                    &self.path,
                    self.line_no,
                    "line",
                    format!("longer than {MAX_LINE_BYTES} bytes: not a row of a CSV (is the file text?)"),
                ));
            }
            while matches!(self.buf.last(), Some(b'\n' | b'\r')) {
                self.buf.pop();
            }
            let start = self.buf.iter().position(|b| !b.is_ascii_whitespace());
            if let Some(i) = start {
                if self
                    .comment
                    .as_ref()
                    .is_some_and(|c| self.buf[i..].starts_with(c))
                {
                    continue;
                }
                return Ok(true);
            }
        }
    }

    fn line_str(&self) -> Result<&str> {
        std::str::from_utf8(&self.buf).map_err(|e| {
            let b = &self.buf;
            let utf16 = b.starts_with(&[0xFF, 0xFE])
                || b.starts_with(&[0xFE, 0xFF])
                || (b.len() > 3 && (b[1] == 0 || b[0] == 0));
            perr(
                &self.path,
                self.line_no,
                format!("byte {}", e.valid_up_to() + 1),
                if utf16 {
                    "UTF-16 text (as Excel's \"Unicode text\" saves it): save the file as UTF-8 (or CSV UTF-8)"
                } else {
                    "not UTF-8 text: save the file as UTF-8"
                },
            )
        })
    }

    /// The next data row, or `None` at the end of the file.
    ///
    /// # Errors
    /// [`Error::Parse`] naming the line and column of a row with the wrong number of fields
    /// (but a truncated last line), a value that is not a number or not finite, or a stance
    /// value other than 0 and 1; [`Error::Io`] if the input cannot be read.
    pub fn next_row(&mut self) -> Result<Option<Row>> {
        self.read_row(Fields::All)
    }

    /// [`CsvReader::next_row`] reading only the time and the angular rates; the specific force
    /// is left at zero and the stance and truth columns unread (a pass that only scans).
    ///
    /// # Errors
    /// As [`CsvReader::next_row`], for the columns read.
    pub fn next_row_time_gyro(&mut self) -> Result<Option<Row>> {
        self.read_row(Fields::TimeGyro)
    }

    fn read_row(&mut self, which: Fields) -> Result<Option<Row>> {
        loop {
            if self.done || !self.next_line()? {
                self.done = true;
                return Ok(None);
            }
            let ln = self.line_no;
            let n_names = self.names.len();
            let mut spans = [(0usize, 0usize); SLOTS];
            let count = split(&self.buf, self.delim, &self.slot_of, &mut spans);
            if count != n_names {
                if count < n_names && self.tail && !self.next_line()? {
                    self.warnings.push(format!(
                        "{}:{ln}: the last line has {count} of {n_names} fields (the logger stopped mid-line): dropped",
                        self.path.display(),
                    ));
                    self.done = true;
                    return Ok(None);
                }
                // A comma-separated file written with decimal commas splits its numbers in two.
                let hint = if self.delim == Some(b',') && count > n_names {
                    " (decimal commas in a comma-separated file? save it with `;` between the fields, or with decimal points)"
                } else {
                    ""
                };
                return Err(perr(
                    &self.path,
                    ln,
                    format!("column {}", count.min(n_names) + 1),
                    format!("expected {n_names} columns, found {count}{hint}"),
                ));
            }
            if self.skip_empty_rows && spans[..7].iter().any(|(a, b)| a == b) {
                self.skipped += 1;
                continue;
            }
            let mut v = [0.0f64; SLOTS];
            for k in 0..SLOTS {
                let wanted = match which {
                    Fields::All => {
                        k < 7
                            || (k == SLOT_STANCE && self.has_stance)
                            || (k >= SLOT_TRUTH && self.has_truth)
                    }
                    Fields::TimeGyro => k == 0 || (4..7).contains(&k),
                };
                if wanted {
                    let (x, how) = self.value(ln, k, spans[k])?;
                    v[k] = x;
                    if how != Written::Number && !self.noted[how as usize] {
                        self.noted[how as usize] = true;
                        let (a, b) = spans[k];
                        let what = match how {
                            Written::DecimalComma => {
                                "decimal commas are read as decimal points".to_string()
                            }
                            _ => "time stamps written as dates are read as seconds since 1970-01-01 00:00:00 UTC (taken as UTC without a zone)".to_string(),
                        };
                        self.notes.push(format!(
                            "{}:{ln}: {}: `{}` read as {x}: {what}",
                            self.path.display(),
                            self.slot_name(k),
                            String::from_utf8_lossy(&self.buf[a..b]),
                        ));
                    }
                }
            }
            let stance = if self.has_stance && which == Fields::All {
                let z = v[SLOT_STANCE];
                if z != 0.0 && z != 1.0 {
                    let (a, b) = spans[SLOT_STANCE];
                    return Err(perr(
                        &self.path,
                        ln,
                        self.slot_name(SLOT_STANCE),
                        format!(
                            "`{}` is not 0 or 1",
                            String::from_utf8_lossy(&self.buf[a..b])
                        ),
                    ));
                }
                Some(z == 1.0)
            } else {
                None
            };
            if let Some(m) = self.time_wrap {
                if let Some((p, _)) = self.prev {
                    while v[0] + self.wrap_offset < p - m / 2.0 {
                        self.wrap_offset += m;
                    }
                }
                v[0] += self.wrap_offset;
            }
            if let Some((p, pl)) = self.prev {
                if v[0] == p {
                    if self.buf == self.prev_buf {
                        self.duplicates += 1;
                        self.first_duplicate.get_or_insert(ln);
                        continue;
                    }
                    return Err(perr(
                        &self.path,
                        ln,
                        self.slot_name(0),
                        format!(
                            "time {} repeats line {pl}'s with other values: two samples at one time (delete the wrong one of lines {pl} and {ln})",
                            v[0]
                        ),
                    ));
                }
            }
            self.prev = Some((v[0], ln));
            std::mem::swap(&mut self.buf, &mut self.prev_buf);
            return Ok(Some(Row {
                line: ln,
                sample: ImuSample::new(v[0], [v[1], v[2], v[3]], [v[4], v[5], v[6]]),
                stance,
                truth_pos_m: (self.has_truth && which == Fields::All)
                    .then(|| Vector3::new(v[SLOT_TRUTH], v[SLOT_TRUTH + 1], v[SLOT_TRUTH + 2])),
            }));
        }
    }

    /// The column name of `slot`.
    fn slot_name(&self, slot: usize) -> &str {
        let c = self
            .slot_of
            .iter()
            .position(|&s| s as usize == slot)
            .expect("slot has a column");
        self.names[c].as_str()
    }

    /// The number in `slot`, at bytes `a..b` of the current line, and how it was written.
    fn value(&self, ln: usize, slot: usize, (a, b): (usize, usize)) -> Result<(f64, Written)> {
        let bytes = unquote(&self.buf[a..b]);
        let bad = |m: String| perr(&self.path, ln, self.slot_name(slot), m);
        if bytes.is_empty() {
            return Err(bad("missing value".into()));
        }
        // `+1.5` is a number in every CSV writer; the parser takes it too. It reads the bytes
        // as they are (correctly rounded, as Rust's own parser), with no UTF-8 pass first.
        let date = || {
            (slot == 0)
                .then(|| crate::timestamp::parse_datetime(bytes))
                .flatten()
        };
        let (x, how) = match fast_float2::parse::<f64, _>(bytes) {
            Ok(x) => (x, Written::Number),
            Err(_) => match (self.decimal_comma(bytes), date()) {
                (Some(x), _) => (x, Written::DecimalComma),
                (None, Some(_)) if self.time_unit.is_some() => {
                    return Err(bad(format!(
                        "`{}` is a date, read in seconds since 1970: the time unit {} does not apply to it (declare --time-unit s or auto)",
                        String::from_utf8_lossy(bytes),
                        self.time_unit.expect("checked").name(),
                    )));
                }
                (None, Some(x)) => (x, Written::Date),
                (None, None) => {
                    let hint = if bytes.contains(&b',') && self.delim != Some(b',') {
                        " (a decimal comma is read only as in `0,005`: one comma, no point)"
                    } else {
                        ""
                    };
                    return Err(bad(format!(
                        "`{}` is not a number{hint}",
                        String::from_utf8_lossy(bytes)
                    )));
                }
            },
        };
        if slot < 7 && !x.is_finite() {
            return Err(bad("not finite".into()));
        }
        Ok((x, how))
    }

    /// `bytes` read with its decimal comma as a point: one comma, no point, in a file whose
    /// fields a comma does not separate. `None` otherwise or if it is still not a number.
    fn decimal_comma(&self, bytes: &[u8]) -> Option<f64> {
        /// Longest field taken (bytes): a double needs at most 24 characters, plus room for
        /// padding zeros.
        const LONGEST: usize = 64;
        if self.delim == Some(b',')
            || bytes.len() > LONGEST
            || bytes.contains(&b'.')
            || bytes.iter().filter(|&&c| c == b',').count() != 1
        {
            return None;
        }
        let mut copy = [0u8; LONGEST];
        let t = &mut copy[..bytes.len()];
        for (d, &c) in t.iter_mut().zip(bytes) {
            *d = if c == b',' { b'.' } else { c };
        }
        fast_float2::parse::<f64, _>(&*t).ok()
    }
}

/// How a value was written: a plain number, with a decimal comma, or (the time) as a date.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Written {
    Number,
    DecimalComma,
    Date,
}

/// Which columns a row read parses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Fields {
    All,
    TimeGyro,
}

/// Split `line` at `delim` (each field trimmed of ASCII whitespace) or, for `None`, at runs of
/// whitespace; the byte span of each field with a slot goes to `spans`. Returns the number of
/// fields.
fn split(
    line: &[u8],
    delim: Option<u8>,
    slot_of: &[u8],
    spans: &mut [(usize, usize); SLOTS],
) -> usize {
    let mut put = |i: usize, mut a: usize, mut b: usize| {
        if let Some(&s) = slot_of.get(i) {
            if s != NO_SLOT {
                while a < b && line[a].is_ascii_whitespace() {
                    a += 1;
                }
                while b > a && line[b - 1].is_ascii_whitespace() {
                    b -= 1;
                }
                spans[s as usize] = (a, b);
            }
        }
    };
    match delim {
        Some(d) => {
            let (mut i, mut start) = (0usize, 0usize);
            for (k, &c) in line.iter().enumerate() {
                if c == d {
                    put(i, start, k);
                    i += 1;
                    start = k + 1;
                }
            }
            put(i, start, line.len());
            i + 1
        }
        None => {
            let (mut i, mut k) = (0usize, 0usize);
            while k < line.len() {
                while k < line.len() && line[k].is_ascii_whitespace() {
                    k += 1;
                }
                if k == line.len() {
                    break;
                }
                let start = k;
                while k < line.len() && !line[k].is_ascii_whitespace() {
                    k += 1;
                }
                put(i, start, k);
                i += 1;
            }
            i
        }
    }
}

#[cfg(test)]
mod tests;
