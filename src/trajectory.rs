//! The trajectory CSV of `zupt run --output`, written as the outputs come.
//!
//! Numbers are written shortest round-trip (`zmij`): reading a field back gives the very
//! `f64` that was written.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use zupt_core::Output;

/// Write buffer of the trajectory file (bytes).
const WRITE_BUFFER: usize = 1 << 20;

/// The trajectory CSV, written to a temporary file beside its path and moved there when the
/// run succeeds: a failed run leaves nothing, and never a half-replaced file.
pub struct TrajectoryWriter {
    path: PathBuf,
    /// The temporary file (`None` when writing straight to a device such as `/dev/null`).
    tmp: Option<PathBuf>,
    force: bool,
    w: std::io::BufWriter<std::fs::File>,
    line: Vec<u8>,
    num: zmij::Buffer,
    committed: bool,
}

impl TrajectoryWriter {
    /// Start writing the trajectory to `path`, refusing an existing file unless `force`.
    ///
    /// # Errors
    /// A message naming the file.
    pub fn create(path: &Path, force: bool) -> Result<Self> {
        let existing = std::fs::metadata(path).ok();
        if existing.is_some() && !force {
            return Err(Error::Exists {
                path: path.to_path_buf(),
            });
        }
        let device = existing.is_some_and(|m| !m.is_file());
        let (file, tmp) = if device {
            let f = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(|e| crate::error::Error::io(path, e))?;
            (f, None)
        } else {
            let name = path
                .file_name()
                .ok_or_else(|| format!("{}: not a file name", path.display()))?;
            let tmp = path.with_file_name(format!(
                ".{}.partial-{}",
                name.to_string_lossy(),
                std::process::id()
            ));
            let f = std::fs::OpenOptions::new()
                .write(true)
                .create(true)
                .truncate(true)
                .open(&tmp)
                .map_err(|e| crate::error::Error::io(&tmp, e))?;
            (f, Some(tmp))
        };
        let mut w = Self {
            path: path.to_path_buf(),
            tmp,
            force,
            w: std::io::BufWriter::with_capacity(WRITE_BUFFER, file),
            line: Vec::with_capacity(512),
            num: zmij::Buffer::new(),
            committed: false,
        };
        writeln!(w.w, "{}", crate::run::CSV_HEADER).map_err(|e| w.err(e))?;
        Ok(w)
    }

    fn err(&self, e: std::io::Error) -> Error {
        Error::io(&self.path, e)
    }

    fn num(&mut self, x: f64) {
        let s = if x.is_finite() {
            self.num.format_finite(x)
        } else {
            self.num.format(x)
        };
        self.line.extend_from_slice(s.as_bytes());
        self.line.push(b',');
    }

    fn vec3(&mut self, v: &Vector3<f64>) {
        self.num(v.x);
        self.num(v.y);
        self.num(v.z);
    }

    /// Append the row of one output (columns as [`crate::run::CSV_HEADER`]).
    ///
    /// # Errors
    /// A message naming the file.
    pub fn row(&mut self, o: &Output) -> Result<()> {
        self.line.clear();
        let s = &o.state;
        self.num(o.t_s);
        self.vec3(&s.pos_m);
        self.vec3(&s.vel_m_s);
        self.vec3(&o.euler_rad);
        self.vec3(&s.bias_acc_m_s2);
        self.vec3(&s.bias_gyro_rad_s);
        self.line.push(if o.stance { b'1' } else { b'0' });
        self.line.push(b',');
        self.vec3(&o.pos_std_m);
        self.num(o.yaw_std_rad);
        *self.line.last_mut().expect("a row") = b'\n';
        let r = self.w.write_all(&self.line);
        r.map_err(|e| self.err(e))
    }

    /// Flush and move the file to its path.
    ///
    /// # Errors
    /// A message naming the file.
    pub fn commit(mut self) -> Result<()> {
        let r = self.w.flush();
        r.map_err(|e| self.err(e))?;
        if let Some(tmp) = &self.tmp {
            let r = if self.force {
                std::fs::rename(tmp, &self.path)
            } else {
                // No --force: a file that appeared at the path meanwhile is not replaced.
                std::fs::hard_link(tmp, &self.path).and_then(|_| std::fs::remove_file(tmp))
            };
            r.map_err(|e| {
                if e.kind() == std::io::ErrorKind::AlreadyExists {
                    Error::Exists {
                        path: self.path.clone(),
                    }
                } else {
                    Error::io(&self.path, e)
                }
            })?;
        }
        self.committed = true;
        Ok(())
    }
}

impl Drop for TrajectoryWriter {
    fn drop(&mut self) {
        if let (false, Some(tmp)) = (self.committed, &self.tmp) {
            let _ = std::fs::remove_file(tmp);
        }
    }
}
