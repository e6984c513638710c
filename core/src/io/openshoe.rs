//! OpenShoe's `data_inert.txt`, one checked row at a time ([`OpenshoeRows`]); a whole file is
//! that iterator collected ([`parse_openshoe`]).
//!
//! 17 whitespace-separated columns after a few header lines (see
//! `../shared/data/openshoe-100521-44/README.md`): accelerometer in g, gyro in rad/s, and a
//! sample number. Time is `(sample number − 1) · 4 ms`, the nominal 250 Hz the filter assumes,
//! and the sample numbers must run without gaps.

use std::io::BufRead;
use std::path::Path;

use super::{num, perr, Record, STANDARD_GRAVITY};
#[cfg(doc)]
use crate::error::Error;
use crate::error::Result;
use crate::io::csv::MAX_LINE_BYTES;
use crate::io::line::{self, Line};
use crate::state::ImuSample;

/// The columns, in file order.
pub const COLS: [&str; 17] = [
    "packet id",
    "a_x [g]",
    "a_y [g]",
    "a_z [g]",
    "ar_x [rad/s]",
    "ar_y [rad/s]",
    "ar_z [rad/s]",
    "counter",
    "checksum",
    "Nr",
    "filtered ts",
    "unfiltered ts",
    "predicted ts",
    "freq",
    "m_x",
    "m_y",
    "m_z",
];

/// The sample period of OpenShoe's clock (s): 250 Hz.
pub const SAMPLE_PERIOD_S: f64 = 0.004;

/// The rows of a `data_inert.txt`, read and checked one at a time from `R` (memory stays one
/// line, at most [`MAX_LINE_BYTES`]): the header lines before the first row (a hex packet id
/// such as `0xcb`) are skipped, every row must have the 17 fields as numbers, its sample
/// number must follow the previous one, and its sample must be finite. A short last row (the
/// logger stopped mid-line) is dropped with a warning ([`OpenshoeRows::warnings`]).
pub struct OpenshoeRows<'p, R> {
    path: &'p Path,
    reader: R,
    line: usize,
    buf: Vec<u8>,
    started: bool,
    last_nr: Option<i64>,
    done: bool,
    rows: usize,
    warnings: Vec<String>,
}

impl<'p, R: BufRead> OpenshoeRows<'p, R> {
    /// The rows of `reader`; `path` names it in messages.
    pub fn new(path: &'p Path, reader: R) -> Self {
        Self {
            path,
            reader,
            line: 0,
            buf: Vec::new(),
            started: false,
            last_nr: None,
            done: false,
            rows: 0,
            warnings: Vec::new(),
        }
    }

    /// The warnings so far.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The next line (1-based number, text without its line end), or `None` at the end.
    fn next_line(&mut self) -> Result<Option<(usize, String)>> {
        let got = line::read_line(&mut self.reader, &mut self.buf, self.path)?;
        if got == Line::End {
            return Ok(None);
        }
        self.line += 1;
        if got == Line::TooLong {
            return Err(perr(
                self.path,
                self.line,
                "line",
                format!("longer than {MAX_LINE_BYTES} bytes: not a row of OpenShoe's data_inert.txt (is the file text?)"),
            ));
        }
        let mut b = &self.buf[..];
        b = b.strip_suffix(b"\n").unwrap_or(b);
        b = b.strip_suffix(b"\r").unwrap_or(b);
        let text = std::str::from_utf8(b)
            .map_err(|_| perr(self.path, self.line, "line", "not UTF-8 text"))?;
        Ok(Some((self.line, text.to_string())))
    }

    /// The next row: its line number and sample (m/s², rad/s, the body frame of the IMU).
    ///
    /// # Errors
    /// [`Error::Parse`] naming the line and the column: a row without 17 fields, a field that
    /// is no number, a sample number that is not the previous one plus one, a sample that is
    /// not finite, or no row at all. [`Error::Io`] if the input cannot be read.
    pub fn next_row(&mut self) -> Result<Option<(usize, ImuSample)>> {
        if self.done {
            return Ok(None);
        }
        loop {
            let Some((ln, line)) = self.next_line()? else {
                return self.end();
            };
            let toks: Vec<&str> = line.split_whitespace().collect();
            if !self.started {
                if toks.first().is_some_and(|t| t.starts_with("0x")) {
                    self.started = true;
                } else {
                    continue;
                }
            }
            if toks.is_empty() {
                continue;
            }
            if toks.len() < COLS.len() && self.only_blank_lines_follow()? {
                self.warnings.push(format!(
                    "{}:{ln}: the last line has {} of {} fields (the logger stopped mid-line): dropped",
                    self.path.display(),
                    toks.len(),
                    COLS.len()
                ));
                return self.end();
            }
            if toks.len() != COLS.len() {
                return Err(perr(
                    self.path,
                    ln,
                    format!("column {}", toks.len().min(COLS.len()) + 1),
                    format!("expected {} columns, found {}", COLS.len(), toks.len()),
                ));
            }
            let v = |c: usize| num(self.path, ln, COLS[c], Some(toks[c]));
            let nr = v(9)?;
            if nr.fract() != 0.0 {
                return Err(perr(
                    self.path,
                    ln,
                    COLS[9],
                    "sample number is not an integer",
                ));
            }
            let nr = nr as i64;
            if let Some(p) = self.last_nr {
                if nr != p + 1 {
                    return Err(perr(
                        self.path,
                        ln,
                        COLS[9],
                        format!("sample number {nr} after {p}: gap or disorder"),
                    ));
                }
            }
            self.last_nr = Some(nr);
            let acc = [
                v(1)? * STANDARD_GRAVITY,
                v(2)? * STANDARD_GRAVITY,
                v(3)? * STANDARD_GRAVITY,
            ];
            let gyr = [v(4)?, v(5)?, v(6)?];
            let s = ImuSample::new((nr - 1) as f64 * SAMPLE_PERIOD_S, acc, gyr);
            if !s.is_finite() {
                return Err(perr(self.path, ln, "a_x..ar_z", "not finite"));
            }
            self.rows += 1;
            return Ok(Some((ln, s)));
        }
    }

    /// The end of the rows: an error if there were none.
    fn end(&mut self) -> Result<Option<(usize, ImuSample)>> {
        self.done = true;
        if self.rows == 0 {
            return Err(perr(
                self.path,
                1,
                "data",
                "no data rows (a row starts with a hex packet id such as 0xcb)",
            ));
        }
        Ok(None)
    }

    /// Do only blank lines (or none) follow? Reads them; used only where a short row is either
    /// the last one or an error.
    fn only_blank_lines_follow(&mut self) -> Result<bool> {
        while let Some((_, l)) = self.next_line()? {
            if !l.trim().is_empty() {
                return Ok(false);
            }
        }
        Ok(true)
    }
}

/// A whole `data_inert.txt` already read: [`OpenshoeRows`] collected.
///
/// # Errors
/// As [`OpenshoeRows::next_row`].
pub fn parse_openshoe(path: &Path, text: &str) -> Result<Record> {
    let mut rows = OpenshoeRows::new(path, text.as_bytes());
    let mut rec = Record::default();
    while let Some((ln, s)) = rows.next_row()? {
        rec.samples.push(s);
        rec.lines.push(ln);
    }
    rec.warnings = rows.warnings;
    Ok(rec)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(nr: u32) -> String {
        format!("0xcb 0.01 -0.02 1 0.1 0 -0.1 1 0x1 {nr} 1 1 1 250 0 0 0\n")
    }

    /// The rows read through a one-byte buffer are the whole text's, with its warnings: the
    /// reader holds a line, never the file.
    #[test]
    fn rows_from_a_stream_are_the_whole_texts() {
        let p = Path::new("d.txt");
        let text = format!("head\r\n\r\n{}{}\n  \n{}0xcb 1\n\n", row(1), row(2), row(3));
        let whole = parse_openshoe(p, &text).unwrap();
        let mut rows = OpenshoeRows::new(p, std::io::BufReader::with_capacity(1, text.as_bytes()));
        let mut got = Vec::new();
        while let Some(r) = rows.next_row().unwrap() {
            got.push(r);
        }
        assert_eq!(got.len(), 3);
        assert_eq!(got.iter().map(|r| r.0).collect::<Vec<_>>(), whole.lines);
        assert_eq!(got.iter().map(|r| r.1).collect::<Vec<_>>(), whole.samples);
        assert_eq!(rows.warnings(), &whole.warnings[..]);
        assert!(whole.warnings[0].contains("d.txt:8: the last line has 2 of 17"));
        assert_eq!(whole.samples[2].t_s, 2.0 * SAMPLE_PERIOD_S);
    }

    /// A line longer than [`MAX_LINE_BYTES`] is an error naming it, read no further; a file
    /// without rows is an error too.
    #[test]
    fn a_huge_line_and_no_rows_are_errors() {
        let p = Path::new("d.txt");
        let text = format!("{}{}\n", row(1), "9".repeat(MAX_LINE_BYTES + 10));
        let mut rows = OpenshoeRows::new(p, text.as_bytes());
        assert!(rows.next_row().unwrap().is_some());
        let e = rows.next_row().unwrap_err().to_string();
        assert!(
            e.starts_with("d.txt:2: line") && e.contains("longer than"),
            "{e}"
        );
        let e = parse_openshoe(p, "a header\nand no rows\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("no data rows"), "{e}");
        let e = parse_openshoe(p, "0xcb 1 2\n").unwrap_err().to_string();
        assert!(e.contains("no data rows"), "{e}");
    }
}
