//! The checked row reader every input goes through: a file (or standard input) read in two
//! passes, in memory that does not grow with the input.
//!
//! - **Pass 1** ([`Prepared::csv`], [`Prepared::openshoe`]) reads the rows in the file's own
//!   units, checks their order, and gathers what the unit, axis and time-base decisions need
//!   ([`crate::input::Scan`]); a regular file of [`PARALLEL_SCAN_BYTES`] or more in two
//!   halves on two threads, with the one-thread scan's result and first error.
//! - **Pass 2** ([`Prepared::feed`]) reads them again, brings each to SI units and the body
//!   frame, checks it ([`super::plausible`], [`super::interval`]), fills lost samples where
//!   asked ([`crate::gaps::GapFiller`]) and hands each row on. [`Prepared::collect`] is that
//!   pass collected, and [`super::read_with`] a [`super::Record`] made from it.
//!
//! A regular file is opened twice. Anything else (standard input, a pipe, a FIFO, process
//! substitution) is read once, into an unnamed temporary file (into memory only where no
//! temporary file can be made), so it is never read twice.
//!
//! ```no_run
//! use zupt_core::io::reader::{Prepared, Source};
//! use zupt_core::io::Format;
//! use zupt_core::input::InputSpec;
//!
//! let source = Source::new("walk.csv".as_ref())?;
//! let prepared = Prepared::csv(source, Format::Csv, &InputSpec::default())?;
//! let mut n = 0;
//! prepared.feed(|(sample, _stance, _truth, _origin)| -> zupt_core::Result<()> {
//!     n += 1; // sample: SI units (m/s², rad/s), the IMU's body frame
//!     Ok(())
//! })?;
//! # Ok::<(), zupt_core::Error>(())
//! ```

use std::io::{BufRead, Read, Write};
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

mod prepared;
mod scan;

pub use prepared::{Collected, FedRow, Prepared, FORCED_GAP_WARN_S};
pub use scan::PARALLEL_SCAN_BYTES;

/// Bytes of a file looked at to recognise its format and preset.
pub const HEAD_BYTES: usize = 64 * 1024;
/// Read buffer of an input file (bytes).
pub(crate) const READ_BUFFER: usize = 1 << 20;
/// Write buffer of the spooled copy of a pipe (bytes).
const SPOOL_BUFFER: usize = 1 << 20;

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
        let md = std::fs::metadata(input).map_err(|e| Error::io(input, e))?;
        if md.is_file() {
            return Ok(Source::File(input.to_path_buf()));
        }
        let f = std::fs::File::open(input).map_err(|e| Error::io(input, e))?;
        Self::spool(input.to_path_buf(), f)
    }

    /// Copy `r` once into an unnamed temporary file (memory stays flat), or into memory where
    /// the temporary directory is not writable.
    fn spool(label: PathBuf, mut r: impl Read) -> Result<Self> {
        let err = |e| Error::io(&label, e);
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
                let f = std::fs::File::open(p).map_err(|e| Error::io(p, e))?;
                Ok(Box::new(std::io::BufReader::with_capacity(READ_BUFFER, f)))
            }
            Source::Spooled { label, file } => {
                use std::io::{Seek, SeekFrom};
                let mut f = file.try_clone().map_err(|e| Error::io(label, e))?;
                // The clones share one offset; the passes read one after the other.
                f.seek(SeekFrom::Start(0))
                    .map_err(|e| Error::io(label, e))?;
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
            .map_err(|e| Error::io(self.label(), e))?;
        if buf.len() == HEAD_BYTES {
            if let Some(end) = buf.iter().rposition(|&b| b == b'\n') {
                buf.truncate(end + 1);
            }
        }
        Ok(String::from_utf8_lossy(&buf).into_owned())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::{self, Format};

    /// A logger's export at 100 Hz that lost three samples (a 0.04 s interval) and resent one
    /// row after it: [`io::parse_text`] reads it as `zupt run` does (the repeat dropped, the
    /// three samples interpolated on the stamps' period, both said), so the library's whole
    /// record and the CLI's stream hold the same samples.
    #[test]
    fn a_record_is_the_streaming_reader_collected() {
        let mut text = String::from("t_s,ax,ay,az,gx,gy,gz\n");
        let mut stamps: Vec<f64> = (0..40).map(|k| k as f64 * 0.01).collect();
        stamps.extend((0..20).map(|k| 0.43 + k as f64 * 0.01));
        for (k, t) in stamps.iter().enumerate() {
            let row = format!("{t:.2},0.1,0,-9.8,0,0,{}\n", k as f64 * 1e-3);
            text += &row;
            if k == 40 {
                text += &row; // the repeat after the lost packets
            }
        }
        let p = Path::new("lost.csv");
        let rec = io::parse_text(p, &text, Format::Csv, &Default::default()).unwrap();
        assert_eq!(rec.samples.len(), 63, "60 rows and 3 filled");
        for w in rec.samples.windows(2) {
            assert!((w[1].t_s - w[0].t_s - 0.01).abs() < 1e-9, "{:?}", w);
        }
        assert_eq!(rec.lines.len(), 63);
        assert_eq!(
            rec.lines[40], 42,
            "a filled sample carries the line after its gap"
        );
        assert!(
            rec.notes
                .iter()
                .any(|n| n.contains("repeat the row before")),
            "{:?}",
            rec.notes
        );
        assert!(
            rec.warnings
                .iter()
                .any(|w| w.contains("3 samples lost in 1 gaps")),
            "{:?}",
            rec.warnings
        );
        let prepared = Prepared::csv(
            Source::Memory {
                label: p.to_path_buf(),
                bytes: text.into_bytes(),
            },
            Format::Csv,
            &Default::default(),
        )
        .unwrap();
        let streamed = prepared.collect().unwrap();
        assert_eq!(streamed.samples, rec.samples);
        // The three filled samples reach the filter as filled, with the gap they stand in.
        let mut origins = Vec::new();
        prepared
            .feed(|(_, _, _, o)| -> Result<()> {
                origins.push(o);
                Ok(())
            })
            .unwrap();
        for (k, o) in origins.iter().enumerate() {
            match (k, o) {
                (40..=42, crate::Origin::Filled { gap_s }) => {
                    assert!((gap_s - 0.04).abs() < 1e-9, "{k}: {o:?}, the gap is 0.04 s")
                }
                (40..=42, _) => panic!("sample {k} was filled: {o:?}"),
                (_, o) => assert_eq!(*o, crate::Origin::Measured, "sample {k}"),
            }
        }
    }

    /// A gap longer than the default fill (0.15 s) is an error naming the line after it.
    #[test]
    fn a_gap_too_long_to_fill_names_its_line() {
        let mut text = String::from("t_s,ax,ay,az,gx,gy,gz\n");
        for k in 0..30 {
            text += &format!("{:.2},0,0,-9.8,0,0,0\n", k as f64 * 0.01);
        }
        text += "1.00,0,0,-9.8,0,0,0\n";
        let e = io::parse_text(Path::new("g.csv"), &text, Format::Csv, &Default::default())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("g.csv:32"), "{e}");
    }
}
