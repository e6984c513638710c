//! Pass 1 over a delimited file: every row's order checked and what the unit, axis and
//! time-base decisions need gathered, in one thread or in two halves at once.

use std::io::{BufRead, Read};
use std::path::Path;

use crate::error::{Error, Result};
use crate::input::{self, Scan};
use crate::io;
use crate::io::csv::{CsvReader, MAX_LINE_BYTES};

use super::READ_BUFFER;

/// A regular file this large (bytes) is scanned in pass 1 in two halves at once.
pub const PARALLEL_SCAN_BYTES: u64 = 16 << 20;

/// What a pass-1 scan gives: the scan, rows skipped, the reader's warnings and notes, stance
/// and truth columns, the header's line, and the exact repeats dropped.
pub(super) type Scanned = (Scan, usize, Said, bool, bool, usize, Dups);

/// Exact repeats of the row before that a reader dropped, and the first one's line.
pub(super) type Dups = (usize, Option<usize>);

/// A reader's warnings and notes.
pub(super) type Said = (Vec<String>, Vec<String>);

/// Scan every row of `r` into `scan`: the order of the times, and what `auto` needs (the
/// first `full` rows whole, the at-rest start; past them only the time and the angular rates).
/// The first row read goes to `first` as (line, time), even when a later row fails.
fn scan_rows<R: BufRead>(
    r: &mut CsvReader<R>,
    scan: &mut Scan,
    label: &Path,
    full: usize,
    first: &mut Option<(usize, f64)>,
) -> Result<()> {
    loop {
        let row = if scan.n < full {
            r.next_row()
        } else {
            r.next_row_time_gyro()
        };
        let Some(row) = row? else {
            return Ok(());
        };
        first.get_or_insert((row.line, row.sample.t_s));
        if let Some(p) = scan.last {
            io::in_order(label, row.line, p.t_s, row.sample.t_s)?;
        }
        scan.push(&row.sample);
    }
}

/// One thread's pass 1 over the whole of `r`.
pub(super) fn scan_whole<R: BufRead>(mut r: CsvReader<R>, label: &Path) -> Result<Scanned> {
    let mut scan = Scan::default();
    scan_rows(&mut r, &mut scan, label, input::REST_CAP, &mut None)?;
    let said = (r.warnings().to_vec(), r.notes().to_vec());
    let dups = (r.duplicates(), r.first_duplicate());
    Ok((
        scan,
        r.skipped(),
        said,
        r.has_stance(),
        r.has_truth(),
        r.header_line(),
        dups,
    ))
}

/// Pass 1 over the file at `path` in two halves, each on its own thread: the first from the
/// header to the first line that starts after the middle byte, the second from there (its
/// line numbers counted on its thread before it reads). The halves' scans join exactly, and
/// the first error in file order wins: the first half's, then the order across the cut, then
/// the second half's.
pub(super) fn scan_in_two(
    path: &Path,
    label: &Path,
    pyshoe: bool,
    spec: &input::InputSpec,
    size: u64,
) -> Result<Scanned> {
    use std::io::{Seek, SeekFrom};
    let io = |e| Error::io(label, e);
    let open = || std::fs::File::open(path).map_err(io);
    let reader = |f: std::fs::File| std::io::BufReader::with_capacity(READ_BUFFER, f);
    let whole = || -> Result<Scanned> {
        let r = CsvReader::new(label, reader(open()?), pyshoe, spec)?;
        scan_whole(r, label)
    };
    // The end of the header: its line is the first one that is not blank.
    let mut header_end = 0u64;
    let mut head = reader(open()?);
    let mut line = Vec::new();
    loop {
        line.clear();
        // Bounded: a line longer than the reader takes is its error, from the whole scan.
        let n = (&mut head)
            .take(MAX_LINE_BYTES as u64 + 1)
            .read_until(b'\n', &mut line)
            .map_err(io)?;
        if n > MAX_LINE_BYTES {
            return whole();
        }
        header_end += n as u64;
        if n == 0 || line.iter().any(|b| !b.is_ascii_whitespace()) {
            break;
        }
    }
    drop(head);
    // The cut: the start of the first line after the middle byte.
    let mut f = open()?;
    f.seek(SeekFrom::Start(size / 2)).map_err(io)?;
    let mut rest = std::io::BufReader::new(f);
    line.clear();
    let n = (&mut rest)
        .take(MAX_LINE_BYTES as u64 + 1)
        .read_until(b'\n', &mut line)
        .map_err(io)?;
    let cut = size / 2 + n as u64;
    if cut <= header_end || n > MAX_LINE_BYTES {
        return whole(); // (a header reaching past the middle: nothing to split)
    }
    let mut first = CsvReader::new(label, reader(open()?).take(cut), pyshoe, spec)?.followed();
    let template = first.continuation(std::io::empty(), 0);
    // The second half: its first row (line, time), and its scan, rows skipped and warnings.
    type Half = (Option<(usize, f64)>, Result<(Scan, usize, Said, Dups)>);
    let second_half = move || -> Half {
        let mut first_row = None;
        let scanned = (|| {
            // Lines before the cut, for the second half's line numbers.
            let mut head = reader(open()?).take(cut);
            let mut lines = 0usize;
            loop {
                let buf = head.fill_buf().map_err(io)?;
                if buf.is_empty() {
                    break;
                }
                lines += buf.iter().filter(|&&b| b == b'\n').count();
                let n = buf.len();
                head.consume(n);
            }
            let mut f = open()?;
            f.seek(SeekFrom::Start(cut)).map_err(io)?;
            let mut r = template.continuation(reader(f), lines);
            let mut scan = Scan::default();
            scan_rows(&mut r, &mut scan, label, 0, &mut first_row)?;
            Ok((
                scan,
                r.skipped(),
                (r.warnings().to_vec(), r.notes().to_vec()),
                (r.duplicates(), r.first_duplicate()),
            ))
        })();
        (first_row, scanned)
    };
    let (a, b) = std::thread::scope(|s| {
        let second = s.spawn(second_half);
        let mut scan = Scan::default();
        let a = scan_rows(&mut first, &mut scan, label, input::REST_CAP, &mut None).map(|()| scan);
        let b = second
            .join()
            .unwrap_or_else(|_| (None, Err("pass 1: the second half's thread failed".into())));
        (a, b)
    });
    // The first error in file order: the first half's, the order across the cut, the rest.
    let mut scan = a?;
    if scan.n < input::REST_CAP {
        return whole(); // (a first half shorter than the at-rest start)
    }
    let (later_first, later) = b;
    if let (Some(p), Some((ln, t))) = (scan.last, later_first) {
        if t == p.t_s {
            // A repeat (or a conflict) across the cut: the one-thread scan tells which.
            return whole();
        }
        io::in_order(label, ln, p.t_s, t)?;
    }
    let (later, later_skipped, (later_warnings, later_notes), later_dups) = later?;
    let skipped = first.skipped() + later_skipped;
    let mut warnings = first.warnings().to_vec();
    warnings.extend(later_warnings);
    // The first decimal comma of the file: the first half's, else the second's.
    let mut notes = first.notes().to_vec();
    if notes.is_empty() {
        notes = later_notes;
    }
    scan.join(&later);
    Ok((
        scan,
        skipped,
        (warnings, notes),
        first.has_stance(),
        first.has_truth(),
        first.header_line(),
        (
            first.duplicates() + later_dups.0,
            first.first_duplicate().or(later_dups.1),
        ),
    ))
}
