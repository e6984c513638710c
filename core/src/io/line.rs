//! One line of a text input, read with a bound: the readers never hold more than
//! [`MAX_LINE_BYTES`] + 1 bytes of a line, whatever the file (a binary file, or one without
//! line ends, is an error at its first long line, not an allocation of its whole size).

use std::io::{BufRead, Read};
use std::path::Path;

use crate::error::{Error, Result};
use crate::io::csv::MAX_LINE_BYTES;

/// What [`read_line`] found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Line {
    /// The end of the input: nothing was read.
    End,
    /// A line of at most [`MAX_LINE_BYTES`] bytes, its line end (if any) included.
    Read,
    /// A line longer than [`MAX_LINE_BYTES`]; the buffer holds its first
    /// `MAX_LINE_BYTES + 1` bytes.
    TooLong,
}

/// Read the next line of `input` into `buf` (cleared first), at most `MAX_LINE_BYTES + 1`
/// bytes of it.
///
/// # Errors
/// [`Error::Io`] naming `path` if the input cannot be read.
pub(crate) fn read_line<R: BufRead>(input: &mut R, buf: &mut Vec<u8>, path: &Path) -> Result<Line> {
    buf.clear();
    let n = input
        .take(MAX_LINE_BYTES as u64 + 1)
        .read_until(b'\n', buf)
        .map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
    Ok(match n {
        0 => Line::End,
        n if n > MAX_LINE_BYTES => Line::TooLong,
        _ => Line::Read,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Short lines are read with their ends; the bound counts the line end, so a line of
    /// `MAX_LINE_BYTES - 1` bytes and its `\n` is a line and one byte more is too long; the
    /// last line needs no end; then the end.
    #[test]
    fn lines_are_read_up_to_the_bound() {
        let x = |n: usize| "x".repeat(n);
        let text = format!("a,b\r\n{}\n{}\nz", x(MAX_LINE_BYTES - 1), x(MAX_LINE_BYTES));
        let mut r = std::io::Cursor::new(text.into_bytes());
        let (mut buf, p) = (Vec::new(), Path::new("t.csv"));
        let mut next = || (read_line(&mut r, &mut buf, p).unwrap(), buf.len());
        assert_eq!(next(), (Line::Read, 5));
        assert_eq!(next(), (Line::Read, MAX_LINE_BYTES));
        assert_eq!(next(), (Line::TooLong, MAX_LINE_BYTES + 1));
        assert_eq!(next(), (Line::Read, 1));
        assert_eq!(next(), (Line::End, 0));
    }
}
