//! Sensor Logger (the iOS and Android app by Kelvin Choi) exports: a directory, or its zip,
//! with one CSV per sensor, each `time` (ns since the epoch), `seconds_elapsed` (s), `z`, `y`,
//! `x`, on the sensor's own time stamps.
//!
//! - Angular rate: `Gyroscope.csv` (rad/s; the same convention on both platforms).
//! - Specific force: `TotalAcceleration.csv` (Android, m/s², gravity included), or else
//!   `Accelerometer.csv` + `Gravity.csv` (m/s², the motion and the gravity parts), summed.
//!   iOS writes these two with the opposite sign of Android's (an inertial-force convention)
//!   unless "Standardise Units & Frames" is on; `metadata.csv`'s `platform` says which, and
//!   an iOS export is negated (a note says so; with the setting on, the at-rest check shows
//!   the flipped sign).
//! - The samples are the gyroscope's; the specific force is interpolated linearly onto its
//!   time stamps (the sensors are not sampled together), and gyroscope samples outside the
//!   accelerometer's span are dropped, with a note.
//! - Axes are the phone's: x to the right of the screen, y up the screen, z out of it. A phone
//!   lying face up reads +g on z, so `--axes auto` turns it z down.

use std::io::Read;
use std::path::{Path, PathBuf};

use nalgebra::Vector3;

use crate::error::{Error, Result};
use crate::input::{self, AccUnit, GyroUnit, InputSpec, TimeUnit};
use crate::io::{check_order, check_plausible, check_time, Record};
use crate::state::ImuSample;

/// The export's files, read whole (they are small next to the samples they hold).
struct Export {
    root: PathBuf,
    files: Vec<(String, String)>,
}

impl Export {
    fn open(path: &Path) -> Result<Export> {
        let io = |source| Error::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut files: Vec<(String, String)> = Vec::new();
        let too_big = |what: &str, size: u64| {
            Error::Parse {
            path: path.to_path_buf(),
            line: 0,
            field: what.into(),
            message: format!(
                "{size} bytes, more than {MAX_MEMBER_BYTES}: not a phone's recording of one walk (about 60 bytes a sample)"
            ),
        }
        };
        if path.is_dir() {
            for name in NAMES {
                let p = path.join(name);
                if p.exists() {
                    let size = std::fs::metadata(&p).map_err(io)?.len();
                    if size > MAX_MEMBER_BYTES {
                        return Err(too_big(name, size));
                    }
                    files.push((name.to_string(), std::fs::read_to_string(&p).map_err(io)?));
                }
            }
        } else {
            let f = std::fs::File::open(path).map_err(io)?;
            let mut z = zip::ZipArchive::new(f).map_err(|e| Error::Parse {
                path: path.to_path_buf(),
                line: 0,
                field: "zip".into(),
                message: format!("not a Sensor Logger zip export: {e}"),
            })?;
            let mut seen: Vec<(String, String)> = Vec::new();
            for i in 0..z.len() {
                let mut e = z.by_index(i).map_err(|e| Error::Parse {
                    path: path.to_path_buf(),
                    line: 0,
                    field: "zip".into(),
                    message: e.to_string(),
                })?;
                let full = e.name().to_string();
                let name = full.rsplit('/').next().unwrap_or("").to_string();
                if NAMES.contains(&name.as_str()) {
                    if let Some((_, first)) = seen.iter().find(|(n, _)| *n == name) {
                        return Err(Error::Parse {
                            path: path.to_path_buf(),
                            line: 0,
                            field: "zip".into(),
                            message: format!(
                                "holds two recordings ({first} and {full}): unzip it and give the directory of the one to read"
                            ),
                        });
                    }
                    seen.push((name.clone(), full.clone()));
                    // The declared size first, then a bound on what is read (a header may lie).
                    if e.size() > MAX_MEMBER_BYTES {
                        return Err(too_big(&full, e.size()));
                    }
                    let mut s = String::new();
                    (&mut e)
                        .take(MAX_MEMBER_BYTES + 1)
                        .read_to_string(&mut s)
                        .map_err(io)?;
                    if s.len() as u64 > MAX_MEMBER_BYTES {
                        return Err(too_big(&full, s.len() as u64));
                    }
                    files.push((name, s));
                }
            }
        }
        Ok(Export {
            root: path.to_path_buf(),
            files,
        })
    }

    fn get(&self, name: &str) -> Option<&str> {
        self.files
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, t)| t.as_str())
    }

    fn path(&self, name: &str) -> PathBuf {
        self.root.join(name)
    }
}

/// Largest file of an export read (bytes): an hour of a phone's sensor at 100 Hz is about
/// 25 MB, so 512 MiB is hours more; a larger member (a zip bomb, a wrong file) is refused
/// before it is read.
pub const MAX_MEMBER_BYTES: u64 = 512 << 20;

const NAMES: [&str; 5] = [
    "Gyroscope.csv",
    "TotalAcceleration.csv",
    "Accelerometer.csv",
    "Gravity.csv",
    "metadata.csv",
];

/// Whether `path` looks like a Sensor Logger export: a directory with `Gyroscope.csv`, or a
/// `.zip`.
pub fn is_export(path: &Path) -> bool {
    (path.is_dir() && path.join("Gyroscope.csv").exists())
        || path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("zip"))
}

/// One sensor's rows: (seconds_elapsed, [x, y, z], 1-based line).
fn vectors(path: &Path, text: &str) -> Result<Vec<(f64, Vector3<f64>, usize)>> {
    let perr = |line: usize, field: &str, message: String| Error::Parse {
        path: path.to_path_buf(),
        line,
        field: field.into(),
        message,
    };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (hl, header) = lines
        .next()
        .ok_or_else(|| perr(1, "header", "empty file".into()))?;
    let cols: Vec<&str> = header
        .split(',')
        .map(|c| c.trim().trim_matches('"'))
        .collect();
    let col = |name: &str| {
        cols.iter().position(|c| *c == name).ok_or_else(|| {
            perr(
                hl + 1,
                name,
                format!("header lacks column `{name}` (has: {})", cols.join(",")),
            )
        })
    };
    let (it, ix, iy, iz) = (col("seconds_elapsed")?, col("x")?, col("y")?, col("z")?);
    let rows: Vec<(usize, &str)> = lines.collect();
    let mut out = Vec::with_capacity(rows.len());
    for (k, (i, l)) in rows.iter().enumerate() {
        let f: Vec<&str> = l.split(',').map(str::trim).collect();
        if f.len() < cols.len() {
            if k + 1 == rows.len() {
                break; // a last line cut mid-way: the caller notes the drop
            }
            return Err(perr(
                i + 1,
                "row",
                format!("{} fields, the header has {}", f.len(), cols.len()),
            ));
        }
        let num = |j: usize, name: &str| {
            let x = f[j]
                .trim_matches('"')
                .parse::<f64>()
                .map_err(|_| perr(i + 1, name, format!("`{}` is not a number", f[j])))?;
            if x.is_finite() {
                Ok(x)
            } else {
                Err(perr(i + 1, name, format!("`{}` is not finite", f[j])))
            }
        };
        let t = num(it, "seconds_elapsed")?;
        let v = Vector3::new(num(ix, "x")?, num(iy, "y")?, num(iz, "z")?);
        // Interpolation needs each sensor's rows in time order.
        if let Some(&(p, _, pl)) = out.last() {
            if t < p {
                return Err(perr(
                    i + 1,
                    "seconds_elapsed",
                    format!("{t} s is before line {pl}'s {p} s: the rows are out of time order (sort the file by seconds_elapsed)"),
                ));
            }
        }
        out.push((t, v, i + 1));
    }
    Ok(out)
}

/// Linear interpolation of `v` (sorted by time) at `t`, or `None` outside its span.
fn interp(v: &[(f64, Vector3<f64>, usize)], t: f64) -> Option<Vector3<f64>> {
    // k: how many samples are at or before t.
    let k = v.partition_point(|x| x.0 <= t);
    if k == 0 {
        return None;
    }
    let a = &v[k - 1];
    if a.0 == t {
        return Some(a.1);
    }
    let b = v.get(k)?;
    let c = (t - a.0) / (b.0 - a.0);
    Some(a.1 + (b.1 - a.1) * c)
}

/// Read a Sensor Logger export (directory or zip) into SI samples with the user's axes and
/// the standard checks.
///
/// # Errors
/// [`Error::Io`] or [`Error::Parse`] naming the file and line: a missing gyroscope or
/// specific-force file, malformed rows, time that goes backwards or gaps.
pub fn read(path: &Path, spec: &InputSpec) -> Result<Record> {
    let ex = Export::open(path)?;
    let missing = |what: &str| Error::Parse {
        path: path.to_path_buf(),
        line: 0,
        field: "files".into(),
        message: format!("a Sensor Logger export needs {what}"),
    };
    let mut rec = Record::default();
    let gyro_path = ex.path("Gyroscope.csv");
    let gyro = vectors(
        &gyro_path,
        ex.get("Gyroscope.csv")
            .ok_or_else(|| missing("Gyroscope.csv"))?,
    )?;
    let ios = ex.get("metadata.csv").is_some_and(|m| {
        m.lines()
            .nth(1)
            .is_some_and(|l| l.to_ascii_lowercase().contains("ios"))
    });
    let acc = if let Some(t) = ex.get("TotalAcceleration.csv") {
        rec.notes
            .push("Sensor Logger: specific force from TotalAcceleration.csv".into());
        vectors(&ex.path("TotalAcceleration.csv"), t)?
    } else {
        let (a, g) = (
            ex.get("Accelerometer.csv").ok_or_else(|| {
                missing("TotalAcceleration.csv, or Accelerometer.csv with Gravity.csv")
            })?,
            ex.get("Gravity.csv").ok_or_else(|| {
                missing(
                    "Gravity.csv beside Accelerometer.csv (which holds the motion without gravity)",
                )
            })?,
        );
        let a = vectors(&ex.path("Accelerometer.csv"), a)?;
        let g = vectors(&ex.path("Gravity.csv"), g)?;
        let sign = if ios { -1.0 } else { 1.0 };
        rec.notes.push(format!(
            "Sensor Logger: specific force = Accelerometer.csv + Gravity.csv (gravity interpolated){}",
            if ios {
                ", negated: metadata.csv says iOS, whose convention is the opposite of Android's"
            } else {
                ""
            }
        ));
        a.iter()
            .filter_map(|(t, v, l)| interp(&g, *t).map(|gv| (*t, (v + gv) * sign, *l)))
            .collect()
    };
    let mut dropped = 0usize;
    for (t, w, line) in &gyro {
        match interp(&acc, *t) {
            Some(f) => {
                rec.samples.push(ImuSample::new(*t, f.into(), (*w).into()));
                rec.lines.push(*line);
            }
            None => dropped += 1,
        }
    }
    if dropped > 0 {
        rec.notes.push(format!(
            "Sensor Logger: {dropped} gyroscope samples outside the accelerometer's time span dropped"
        ));
    }
    if rec.samples.is_empty() {
        return Err(missing(
            "gyroscope and accelerometer samples that overlap in time",
        ));
    }
    let spec = InputSpec {
        acc_unit: AccUnit::MPerS2,
        gyro_unit: GyroUnit::RadPerS,
        time_unit: TimeUnit::S,
        ..spec.clone()
    };
    check_order(&gyro_path, &rec)?;
    input::apply(&mut rec, &spec);
    check_plausible(&gyro_path, &rec)?;
    if spec.rate_hz.is_none() {
        check_time(&gyro_path, &rec)?;
    }
    Ok(rec)
}
