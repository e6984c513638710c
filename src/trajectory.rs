//! The trajectory CSV of `zupt run --output`, written as the outputs come.
//!
//! Numbers are written shortest round-trip (`zmij`): reading a field back gives the very
//! `f64` that was written.

use crate::error::{Error, Result};
use crate::outdir::{forget_partial, register_partial};
use std::io::Write;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;
use zupt_core::Output;

/// Header of the trajectory CSV: time (s), position NED (m), velocity NED (m/s), roll, pitch,
/// yaw (rad), the body-frame accelerometer (m/s²) and gyro (rad/s) bias estimates, the stance
/// flag, and the filter's position σ NED (m) and yaw σ (rad).
pub const CSV_HEADER: &str = "t_s,pos_n_m,pos_e_m,pos_d_m,vel_n_m_s,vel_e_m_s,vel_d_m_s,roll_rad,pitch_rad,yaw_rad,bias_acc_x_m_s2,bias_acc_y_m_s2,bias_acc_z_m_s2,bias_gyro_x_rad_s,bias_gyro_y_rad_s,bias_gyro_z_rad_s,stance,pos_std_n_m,pos_std_e_m,pos_std_d_m,yaw_std_rad";

/// The numbers of one output in [`CSV_HEADER`]'s order (the stance flag as 0 or 1).
pub fn values_of(o: &Output) -> [f64; 21] {
    let s = &o.state;
    let v = |x: &Vector3<f64>| [x.x, x.y, x.z];
    let mut r = [0.0; 21];
    r[0] = o.t_s;
    r[1..4].copy_from_slice(&v(&s.pos_m));
    r[4..7].copy_from_slice(&v(&s.vel_m_s));
    r[7..10].copy_from_slice(&v(&o.euler_rad));
    r[10..13].copy_from_slice(&v(&s.bias_acc_m_s2));
    r[13..16].copy_from_slice(&v(&s.bias_gyro_rad_s));
    r[16] = if o.stance { 1.0 } else { 0.0 };
    r[17..20].copy_from_slice(&v(&o.pos_std_m));
    r[20] = o.yaw_std_rad;
    r
}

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
        Self::with_header(path, force, CSV_HEADER)
    }

    /// [`TrajectoryWriter::create`] for a CSV of other columns, named by `header`.
    ///
    /// # Errors
    /// A message naming the file.
    pub fn with_header(path: &Path, force: bool, header: &str) -> Result<Self> {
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
            register_partial(&tmp);
            let f = std::fs::OpenOptions::new()
                .write(true)
                .create(true)
                .truncate(true)
                .open(&tmp)
                .map_err(|e| {
                    forget_partial(&tmp);
                    let dir = path.parent().filter(|d| !d.as_os_str().is_empty());
                    match dir {
                        // The directory is the problem, not the hidden partial file.
                        Some(d) if !d.is_dir() => crate::error::Error::Invalid(format!(
                            "{}: its directory {} does not exist: create it first",
                            path.display(),
                            d.display()
                        )),
                        _ => crate::error::Error::io(path, e),
                    }
                })?;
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
        writeln!(w.w, "{header}").map_err(|e| w.err(e))?;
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

    /// Append the row of one output (columns as [`CSV_HEADER`]).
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

    /// Append a row of plain numbers.
    ///
    /// # Errors
    /// A message naming the file.
    pub fn values(&mut self, v: &[f64]) -> Result<()> {
        self.line.clear();
        for &x in v {
            self.num(x);
        }
        if let Some(last) = self.line.last_mut() {
            *last = b'\n';
        }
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
        if let Some(tmp) = &self.tmp {
            forget_partial(tmp);
        }
        Ok(())
    }
}

/// Write the strides CSV of `zupt run --strides` to `path` (refusing to replace a file unless
/// `force`); columns as [`zupt_core::strides::STRIDE_CSV_HEADER`].
///
/// # Errors
/// A message naming the file.
pub fn write_strides(
    path: &Path,
    force: bool,
    strides: &[zupt_core::strides::Stride],
) -> Result<()> {
    let mut w = TrajectoryWriter::with_header(path, force, zupt_core::strides::STRIDE_CSV_HEADER)?;
    for s in strides {
        w.values(&s.values())?;
    }
    w.commit()
}

impl Drop for TrajectoryWriter {
    fn drop(&mut self) {
        if let (false, Some(tmp)) = (self.committed, &self.tmp) {
            let _ = std::fs::remove_file(tmp);
            forget_partial(tmp);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A row is its numbers written shortest round-trip and joined by commas, whatever their
    /// lengths (1 to 24 bytes: the copy takes three paths), with NaN and infinities as zmij
    /// writes them.
    #[test]
    fn a_row_is_its_numbers_joined() {
        let dir = std::env::temp_dir().join(format!("zupt-traj-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.csv");
        let _ = std::fs::remove_file(&path);
        let values = [
            0.0,
            -1.0,
            0.5,
            1e-7,
            -1.2345678901234567e-308,
            123456.75,
            f64::NAN,
            f64::INFINITY,
            -f64::INFINITY,
            std::f64::consts::PI,
            -0.1,
            1e300,
        ];
        let mut w = TrajectoryWriter::create(&path, false).unwrap();
        let mut expected = format!("{}\n", CSV_HEADER);
        let mut rows = 0;
        for (k, &a) in values.iter().enumerate() {
            let b = values[(k + 5) % values.len()];
            let c = values[(k + 7) % values.len()];
            let v = Vector3::new(a, b, c);
            let mut o = Output {
                index: k as u64,
                t_s: b,
                state: Default::default(),
                euler_rad: v,
                stance: k % 2 == 0,
                pos_std_m: v,
                yaw_std_rad: a,
            };
            o.state.pos_m = v;
            o.state.vel_m_s = v;
            o.state.bias_acc_m_s2 = v;
            o.state.bias_gyro_rad_s = v;
            w.row(&o).unwrap();
            let mut buf = zmij::Buffer::new();
            let mut f = |x: f64| buf.format(x).to_string();
            let mut fields = vec![f(b)];
            for _ in 0..5 {
                fields.extend([f(a), f(b), f(c)]);
            }
            fields.push(if o.stance { "1" } else { "0" }.to_string());
            fields.extend([f(a), f(b), f(c), f(a)]);
            expected += &fields.join(",");
            expected.push('\n');
            rows += 1;
        }
        w.commit().unwrap();
        let got = std::fs::read_to_string(&path).unwrap();
        assert_eq!(got.lines().count(), rows + 1);
        assert_eq!(got, expected);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
