//! Readers of IMU logs, one module per reader: [`csv`] (every delimited text: a plain CSV,
//! PyShoe's, and the vendor presets of [`presets`]), [`openshoe`] (OpenShoe's
//! `data_inert.txt`) and [`sensorlogger`] (a phone's export). The first two read one checked
//! row at a time; a [`Record`] is their rows collected ([`read`], [`parse_text`]).
//!
//! A malformed file is an [`Error::Parse`] naming the file, the line and the column; nothing is
//! skipped in silence. A time stamp that does not increase, or a gap longer than
//! [`GAP_FACTOR`] times the mean sample interval, is an error too: it is reported, not integrated over.

use std::path::Path;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

pub mod csv;
mod line;
pub mod openshoe;
pub mod presets;
pub mod reader;
pub mod sensorlogger;

use crate::error::{Error, Result};
use crate::input::InputSpec;
use crate::state::ImuSample;
use csv::CsvReader;

/// A gap is an interval longer than this many mean sample intervals.
pub const GAP_FACTOR: f64 = 2.0;

/// Standard gravity (m/s²), the unit of OpenShoe's accelerometer columns.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Input formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// OpenShoe `data_inert.txt` (specific force in g, rate in rad/s, 250 Hz).
    Openshoe,
    /// PyShoe CSV with Vicon ground truth and `zv_shoe_opt`.
    Pyshoe,
    /// `t_s,ax,ay,az,gx,gy,gz` in SI units (optional `stance` column).
    Csv,
    /// MicroStrain SensorConnect CSV: `Time` (s) and `<device>:<channel>` columns, either
    /// `scaledAccelX..Z` (g) with `scaledGyroX..Z` (rad/s) or `estCompensatedAccelX..Z` (m/s²)
    /// with `estAngularRateX..Z` (rad/s); rows with empty values are skipped and counted.
    Sensorconnect,
    /// x-io CSV: x-IMU3's `Timestamp (us)` (µs) or NGIMU's `Time (s)` (s), with
    /// `Gyroscope X (deg/s)`… and `Accelerometer X (g)`…; other columns (magnetometer,
    /// barometer) are ignored.
    Xio,
    /// Sensor Logger (phone app) export, a directory or its zip: `Gyroscope.csv` with
    /// `TotalAcceleration.csv`, or `Accelerometer.csv` + `Gravity.csv` ([`sensorlogger`]).
    Sensorlogger,
    /// Xsens MT Manager text export: `//` comment lines or a free-text preamble, then a header
    /// with `PacketCounter` (or `SampleTimeFine`), `Acc_X..Z` (m/s²) and `Gyr_X..Z` (rad/s).
    Xsens,
    /// The original x-IMU's `CalInertialAndMag` CSV: `Packet number` (no clock),
    /// `Gyroscope X (deg/s)`…, `Accelerometer X (g)`…; needs `--rate`.
    Ximu,
}

/// One line per format: name and what it holds (`zupt formats`).
pub const FORMATS: [(&str, &str); 8] = [
    (
        "csv",
        "header t_s,ax,ay,az,gx,gy,gz (s, m/s², rad/s; optional stance 0/1); other names with --columns, units with --acc-unit/--gyro-unit/--time-unit (default auto); delimiter , ; tab or spaces (decimal commas with ; tab or spaces); times also as dates (2024-03-01 12:00:00.005[+01:00])",
    ),
    (
        "openshoe",
        "OpenShoe data_inert.txt: 17 whitespace-separated columns, rows start with a hex packet id; specific force in g, rate in rad/s, 250 Hz",
    ),
    (
        "pyshoe",
        "PyShoe CSV: t_s, ax_mps2..az_mps2 (m/s²), gx_rps..gz_rps (rad/s), Vicon gt_x_m..gt_z_m (m), zv_shoe_opt (0/1)",
    ),
    (
        "sensorconnect",
        "MicroStrain SensorConnect: Time (s), <device>:scaledAccelX..Z (g) with <device>:scaledGyroX..Z (rad/s), or <device>:estCompensatedAccelX..Z (m/s²) with <device>:estAngularRateX..Z (rad/s); rows with empty values skipped and counted",
    ),
    (
        "xio",
        "x-io x-IMU3 or NGIMU: Timestamp (us) (µs) or Time (s) (s), Gyroscope X..Z (deg/s) (°/s), Accelerometer X..Z (g) (g); other columns ignored",
    ),
    (
        "sensorlogger",
        "Sensor Logger phone export (directory or .zip): Gyroscope.csv (rad/s) with TotalAcceleration.csv (Android) or Accelerometer.csv + Gravity.csv (m/s², iOS negated); columns seconds_elapsed (s), x, y, z; phone axes (z out of the screen)",
    ),
    (
        "xsens",
        "Xsens MT Manager export: // comments or a preamble, then PacketCounter (samples at the // Update Rate or `Acquisition frequency` line's rate, else --rate; wraps at 65536) or SampleTimeFine (10 kHz ticks; wraps at 2^32), Acc_X..Z (m/s²), Gyr_X..Z (rad/s); tab, ; or , separated; counter jumps are lost samples",
    ),
    (
        "ximu",
        "original x-IMU CalInertialAndMag CSV: Packet number (orders the rows, no clock: --rate HZ required, the sensor's default is 256), Gyroscope X..Z (deg/s), Accelerometer X..Z (g)",
    ),
];

impl std::str::FromStr for Format {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "openshoe" => Ok(Format::Openshoe),
            "pyshoe" => Ok(Format::Pyshoe),
            "csv" => Ok(Format::Csv),
            "sensorconnect" => Ok(Format::Sensorconnect),
            "xio" => Ok(Format::Xio),
            "sensorlogger" => Ok(Format::Sensorlogger),
            "xsens" => Ok(Format::Xsens),
            "ximu" => Ok(Format::Ximu),
            _ => Err(format!(
                "unknown format `{s}` (csv, openshoe, pyshoe, sensorconnect, xio, sensorlogger, xsens, ximu; `zupt formats` lists them)"
            )),
        }
    }
}

/// A record read from a file.
#[derive(Debug, Clone, Default)]
pub struct Record {
    /// The samples.
    pub samples: Vec<ImuSample>,
    /// A stance column, if the file has one.
    pub stance: Option<Vec<bool>>,
    /// Ground-truth position per sample (m, in the file's frame), if the file has it.
    pub truth_pos_m: Option<Vec<Vector3<f64>>>,
    /// 1-based line number of each sample in the file.
    pub lines: Vec<usize>,
    /// Decisions taken while reading (units, axes, time base), for the user to see.
    pub notes: Vec<String>,
    /// Input that looks wrong, each with the fix.
    pub warnings: Vec<String>,
}

impl Record {
    /// Mean sample interval (s): the span over the number of intervals, which time-stamp
    /// jitter does not move.
    pub fn mean_dt_s(&self) -> Option<f64> {
        let n = self.samples.len();
        (n > 1).then(|| (self.samples[n - 1].t_s - self.samples[0].t_s) / (n - 1) as f64)
    }

    /// Median sample interval (s).
    pub fn median_dt_s(&self) -> Option<f64> {
        let mut d: Vec<f64> = self
            .samples
            .windows(2)
            .map(|w| w[1].t_s - w[0].t_s)
            .collect();
        if d.is_empty() {
            return None;
        }
        d.sort_by(f64::total_cmp);
        Some(d[d.len() / 2])
    }
}

/// A parse error naming the file, the line (1-based) and the field.
pub(crate) fn perr(
    path: &Path,
    line: usize,
    field: impl Into<String>,
    message: impl Into<String>,
) -> Error {
    Error::Parse {
        path: path.to_path_buf(),
        line,
        field: field.into(),
        message: message.into(),
    }
}

fn num(path: &Path, line: usize, field: &str, tok: Option<&str>) -> Result<f64> {
    let tok = tok.ok_or_else(|| perr(path, line, field, "missing value"))?;
    tok.trim()
        .parse::<f64>()
        .map_err(|_| perr(path, line, field, format!("`{tok}` is not a number")))
}

/// Read a file in the given format: [`reader::Prepared`]'s two passes collected, with the
/// checks, gap filling and notes of `zupt run` on the same file.
///
/// # Errors
/// [`Error::Io`] if it cannot be read, [`Error::Parse`] for malformed content, gaps it may not
/// fill or non-increasing time, naming the line and field.
pub fn read(path: &Path, format: Format) -> Result<Record> {
    read_with(path, format, &InputSpec::default())
}

/// Read a file in the given format with the user's declarations (columns, units, axes, rate;
/// CSV formats only, OpenShoe's format has fixed ones).
///
/// # Errors
/// As [`read`].
pub fn read_with(path: &Path, format: Format, spec: &InputSpec) -> Result<Record> {
    if format == Format::Sensorlogger {
        return sensorlogger::read(path, spec);
    }
    reader::Prepared::open(reader::Source::File(path.to_path_buf()), format, spec)?.to_record(path)
}

/// OpenShoe's `data_inert.txt` has its own layout, units and clock: a declaration the reader
/// would not use is an error naming its flag, not silence.
///
/// # Errors
/// [`Error::Parse`] naming the first such flag.
pub fn refuse_openshoe_declarations(path: &Path, spec: &InputSpec) -> Result<()> {
    use crate::input::{AccUnit, Axes, GyroUnit, TimeUnit};
    let flag = if spec.columns.is_some() {
        Some("--columns")
    } else if spec.acc_unit != AccUnit::Auto {
        Some("--acc-unit")
    } else if spec.gyro_unit != GyroUnit::Auto {
        Some("--gyro-unit")
    } else if spec.time_unit != TimeUnit::Auto {
        Some("--time-unit")
    } else if spec.axes != Axes::Auto {
        Some("--axes")
    } else if spec.rate_hz.is_some() {
        Some("--rate")
    } else if spec.fill_gaps_s.is_some() {
        Some("--fill-gaps")
    } else {
        None
    };
    match flag {
        Some(f) => Err(perr(
            path,
            0,
            f,
            "does not apply to OpenShoe's data_inert.txt, which is read with its own layout (g, rad/s, its 250 Hz sample counter, its axes): drop the flag, or write the samples to a CSV with the columns of `zupt formats`",
        )),
        None => Ok(()),
    }
}

/// Parse a whole input already read (a file or standard input; `path` names it in messages),
/// with the checks of [`read_with`].
///
/// # Errors
/// As [`read`].
pub fn parse_text(path: &Path, text: &str, format: Format, spec: &InputSpec) -> Result<Record> {
    let source = reader::Source::Memory {
        label: path.to_path_buf(),
        bytes: text.as_bytes().to_vec(),
    };
    reader::Prepared::open(source, format, spec)?.to_record(path)
}

/// Guess the format of a file from its contents.
///
/// # Errors
/// [`Error::Io`] if it cannot be read.
pub fn sniff(path: &Path) -> Result<Format> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(sniff_text(&text))
}

/// Guess the format from an input's text: PyShoe's column names, OpenShoe's hex packet ids, or
/// else a plain CSV.
pub fn sniff_text(text: &str) -> Format {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let first = text.lines().find(|l| !l.trim().is_empty()).unwrap_or("");
    // OpenShoe's rows start with a hex packet id (after a few header lines).
    let openshoe = text.lines().take(50).any(|l| {
        l.split_whitespace()
            .next()
            .is_some_and(|t| t.starts_with("0x"))
    });
    let xsens = text
        .lines()
        .take(XSENS_HEADER_SEARCH)
        .any(|l| l.contains("Acc_X") && l.contains("Gyr_X"));
    if first.contains("zv_shoe_opt") || first.contains("ax_mps2") {
        Format::Pyshoe
    } else if first.contains("Packet number") && first.contains("Accelerometer X (g)") {
        Format::Ximu
    } else if xsens {
        Format::Xsens
    } else if first.contains(":scaledAccelX") || first.contains(":estCompensatedAccelX") {
        Format::Sensorconnect
    } else if first.contains("Accelerometer X (g)")
        && (first.contains("Timestamp (us)") || first.contains("Time (s)"))
    {
        Format::Xio
    } else if openshoe {
        Format::Openshoe
    } else {
        Format::Csv
    }
}

pub use openshoe::parse_openshoe;

pub use presets::{
    preset_spec, XIMU_DEFAULT_RATE_HZ, XSENS_FINE_TICK_S, XSENS_HEADER_SEARCH, XSENS_PACKET_WRAP,
};

/// The rows of a CSV with a header row, collected as the grammar reads them: PyShoe's columns
/// (`pyshoe = true`) or the plain `t_s,ax,ay,az,gx,gy,gz` with an optional `stance` column
/// (0/1), in the file's own units. No unit, axis, order, plausibility or gap check: that is
/// [`read_with`] and [`parse_text`], the reader `zupt run` uses.
///
/// # Errors
/// [`Error::Parse`] naming the line and column.
pub fn parse_csv(path: &Path, text: &str, pyshoe: bool) -> Result<Record> {
    parse_csv_with(path, text, pyshoe, &InputSpec::default())
}

/// [`parse_csv`] with the user's column names (`spec.columns`): the rows of a
/// [`CsvReader`], collected. A last line with fewer fields than the header (a logger stopped
/// mid-line) is dropped with a warning; anywhere else it is an error.
///
/// # Errors
/// [`Error::Parse`] naming the line and column.
pub fn parse_csv_with(path: &Path, text: &str, pyshoe: bool, spec: &InputSpec) -> Result<Record> {
    let mut r = CsvReader::new(path, text.as_bytes(), pyshoe, spec)?;
    let mut rec = Record {
        stance: r.has_stance().then(Vec::new),
        truth_pos_m: r.has_truth().then(Vec::new),
        ..Default::default()
    };
    while let Some(row) = r.next_row()? {
        rec.samples.push(row.sample);
        rec.lines.push(row.line);
        if let (Some(z), Some(st)) = (row.stance, rec.stance.as_mut()) {
            st.push(z);
        }
        if let (Some(p), Some(tp)) = (row.truth_pos_m, rec.truth_pos_m.as_mut()) {
            tp.push(p);
        }
    }
    finish_rows(path, &r, &mut rec)?;
    Ok(rec)
}

/// The reader's warnings, notes and skipped-row count into `rec`; an error if it had no rows.
fn finish_rows<R: std::io::BufRead>(path: &Path, r: &CsvReader<R>, rec: &mut Record) -> Result<()> {
    rec.warnings.extend(r.warnings().iter().cloned());
    rec.notes.extend(r.notes().iter().cloned());
    if r.skipped() > 0 {
        rec.notes.push(skipped_note(r.skipped()));
    }
    if rec.samples.is_empty() {
        return Err(perr(
            path,
            r.header_line(),
            "data",
            "no data rows after the header",
        ));
    }
    Ok(())
}

/// The note on rows skipped for empty values.
pub fn skipped_note(skipped: usize) -> String {
    format!("skipped {skipped} rows with empty values (a channel not sampled on those rows)")
}

/// Largest plausible |specific force| of a foot-mounted IMU (m/s², about 100 g).
pub const MAX_SPECIFIC_FORCE_M_S2: f64 = 1000.0;
/// Largest plausible |angular rate| (rad/s, about 5,700 °/s).
pub const MAX_ANGULAR_RATE_RAD_S: f64 = 100.0;

/// A sample beyond what a foot can do (a spike, a wrong unit) is an error naming its line and
/// time, before the filter meets it.
pub(crate) fn check_plausible(path: &Path, rec: &Record) -> Result<()> {
    for (s, ln) in rec.samples.iter().zip(&rec.lines) {
        plausible(path, *ln, s)?;
    }
    Ok(())
}

/// Sample `s` (SI units) of line `line` is within [`MAX_SPECIFIC_FORCE_M_S2`] and
/// [`MAX_ANGULAR_RATE_RAD_S`].
///
/// # Errors
/// [`Error::Parse`] naming the line, the field and the time.
pub fn plausible(path: &Path, line: usize, s: &ImuSample) -> Result<()> {
    let (f, w) = (s.acc_m_s2.norm(), s.gyro_rad_s.norm());
    if f > MAX_SPECIFIC_FORCE_M_S2 {
        return Err(perr(
            path,
            line,
            "ax..az",
            format!(
                "implausible sample at t = {} s: |f| = {f:.4e} m/s², more than {MAX_SPECIFIC_FORCE_M_S2} m/s² (a spike, or a wrong --acc-unit)",
                s.t_s
            ),
        ));
    }
    if w > MAX_ANGULAR_RATE_RAD_S {
        return Err(perr(
            path,
            line,
            "gx..gz",
            format!(
                "implausible sample at t = {} s: |ω| = {w:.4e} rad/s, more than {MAX_ANGULAR_RATE_RAD_S} rad/s (a spike, or a wrong --gyro-unit)",
                s.t_s
            ),
        ));
    }
    Ok(())
}

/// Time stamps that go backwards are an error (equal ones are not: a forced rate replaces them).
pub(crate) fn check_order(path: &Path, rec: &Record) -> Result<()> {
    for k in 1..rec.samples.len() {
        in_order(
            path,
            rec.lines[k],
            rec.samples[k - 1].t_s,
            rec.samples[k].t_s,
        )?;
    }
    Ok(())
}

/// Time `t` of line `line` does not go back from the previous row's `prev` (file units).
///
/// # Errors
/// [`Error::Parse`] naming the line.
pub fn in_order(path: &Path, line: usize, prev: f64, t: f64) -> Result<()> {
    if t < prev {
        return Err(perr(
            path,
            line,
            "t_s",
            format!("time {t} goes backwards (previous {prev})"),
        ));
    }
    Ok(())
}

pub(crate) fn check_time(path: &Path, rec: &Record) -> Result<()> {
    let Some(mean) = rec.mean_dt_s() else {
        return Ok(());
    };
    for k in 1..rec.samples.len() {
        interval(
            path,
            rec.lines[k],
            rec.samples[k - 1].t_s,
            rec.samples[k].t_s,
            mean,
        )?;
    }
    Ok(())
}

/// The interval from `prev` to `t` (s) before line `line` is positive and at most
/// [`GAP_FACTOR`] times the record's `mean` interval (s).
///
/// # Errors
/// [`Error::Parse`] naming the line, with the ratio to the mean.
pub fn interval(path: &Path, line: usize, prev: f64, t: f64, mean: f64) -> Result<()> {
    let dt = t - prev;
    if dt.is_nan() || dt <= 0.0 {
        return Err(perr(
            path,
            line,
            "t_s",
            format!("time {t} s does not increase (previous {prev} s)"),
        ));
    }
    if dt > GAP_FACTOR * mean {
        return Err(perr(
            path,
            line,
            "t_s",
            format!(
                "gap of {dt:.6} s before this sample, {:.1}× the mean interval {mean:.6} s (more than {GAP_FACTOR}×); if samples were lost, --rate HZ --fill-gaps SECONDS interpolates them; for bursty time stamps of a fixed-rate sensor, give --rate HZ alone",
                dt / mean
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_errors_name_line_and_column() {
        let p = Path::new("walk.csv");
        let e = parse_csv(
            p,
            "t_s,ax,ay,az,gx,gy,gz\n0,0,0,-9.8,0,0,0\n0.01,0,x,-9.8,0,0,0\n",
            false,
        )
        .unwrap_err()
        .to_string();
        assert!(e.starts_with("walk.csv:3: ay:"), "{e}");
        let e = parse_csv(p, "t_s,ax,ay,az,gx,gy\n", false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("walk.csv:1") && e.contains("gz"), "{e}");
        let e = parse_csv(
            p,
            "t_s,ax,ay,az,gx,gy,gz\n0,0,0,-9.8,0,0\n0.01,0,0,-9.8,0,0,0\n",
            false,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("walk.csv:2"), "{e}");
    }

    /// A byte-order mark, `;` or tab delimiters and declared columns with a `*` prefix read;
    /// duplicate names and ambiguous patterns are errors naming line and column; a truncated
    /// last line is dropped with a warning.
    #[test]
    fn csv_dialects_and_declared_columns() {
        let p = Path::new("v.csv");
        let r = parse_csv(
            p,
            "\u{feff}t_s;ax;ay;az;gx;gy;gz\n0;0;0;-9.8;0;0;0\n",
            false,
        )
        .unwrap();
        assert_eq!(r.samples[0].acc_m_s2.z, -9.8);
        let r = parse_csv(
            p,
            "t_s\tax\tay\taz\tgx\tgy\tgz\n0\t1\t0\t-9.8\t0\t0\t0\n",
            false,
        )
        .unwrap();
        assert_eq!(r.samples[0].acc_m_s2.x, 1.0);
        let r = parse_csv(p, "t_s ax ay az gx gy gz\n0  1 0 -9.8 0 0 0\n", false).unwrap();
        assert_eq!(r.samples[0].acc_m_s2.x, 1.0);
        let e = parse_csv(p, "t_s,ax,ax,az,gx,gy,gz\n", false)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("v.csv:1: ax:") && e.contains("twice"), "{e}");
        let spec = InputSpec {
            columns: Some(
                "t=time,ax=*AccX,ay=*AccY,az=*AccZ,gx=*GyrX,gy=*GyrY,gz=*GyrZ"
                    .parse()
                    .unwrap(),
            ),
            ..Default::default()
        };
        let text = "time,s.AccX,s.AccY,s.AccZ,s.GyrX,s.GyrY,s.GyrZ\n0,0,0,-9.8,0,0,0.5\n0.01,0,0,-9.8,0,0,0.5\n0.02,0,0\n";
        let r = parse_csv_with(p, text, false, &spec).unwrap();
        assert_eq!(r.samples.len(), 2);
        assert_eq!(r.samples[1].gyro_rad_s.z, 0.5);
        assert!(
            r.warnings[0].contains("v.csv:4: the last line has 3 of 7"),
            "{:?}",
            r.warnings
        );
        let e = parse_csv(p, "t,ax\n0,0\n", false).unwrap_err().to_string();
        assert!(e.contains("--columns"), "{e}");
    }

    #[test]
    fn time_checks_report_disorder_and_gaps() {
        let p = Path::new("t.csv");
        let body = |ts: &[f64]| {
            let mut s = String::from("t_s,ax,ay,az,gx,gy,gz\n");
            for t in ts {
                s += &format!("{t},0,0,-9.8,0,0,0\n");
            }
            s
        };
        // An exact repeat of the row before is dropped (a logger resending it), one with
        // other values at the same time is an error naming both lines.
        let r = parse_csv(p, &body(&[0.0, 0.01, 0.02, 0.02, 0.03]), false).unwrap();
        assert_eq!(r.samples.len(), 4);
        check_time(p, &r).unwrap();
        let other = body(&[0.0, 0.01, 0.02]) + "0.02,0,0,-9.7,0,0,0\n";
        let e = parse_csv(p, &other, false).unwrap_err().to_string();
        assert!(e.starts_with("t.csv:5: t_s") && e.contains("line 4"), "{e}");
        let r = parse_csv(p, &body(&[0.0, 0.01, 0.02, 0.015, 0.03]), false).unwrap();
        let e = check_time(p, &r).unwrap_err().to_string();
        assert!(e.starts_with("t.csv:5: t_s"), "{e}");
        let r = parse_csv(p, &body(&[0.0, 0.01, 0.02, 0.05, 0.06]), false).unwrap();
        let e = check_time(p, &r).unwrap_err().to_string();
        assert!(e.starts_with("t.csv:5: t_s") && e.contains("gap"), "{e}");
        let r = parse_csv(p, &body(&[0.0, 0.01, 0.02, 0.03]), false).unwrap();
        check_time(p, &r).unwrap();
    }

    #[test]
    fn openshoe_rows_checked() {
        let p = Path::new("d.txt");
        let row = |nr: u32| format!("0xcb 0 0 1 0 0 0 1 0x1 {nr} 1 1 1 250 0 0 +nan\n");
        let ok = format!("x\nHeader: a\n{}{}", row(1), row(2));
        let r = parse_openshoe(p, &ok).unwrap();
        assert_eq!(r.samples.len(), 2);
        assert!((r.samples[0].acc_m_s2.z - STANDARD_GRAVITY).abs() < 1e-12);
        let gap = format!("x\n{}{}", row(1), row(3));
        assert!(parse_openshoe(p, &gap)
            .unwrap_err()
            .to_string()
            .starts_with("d.txt:3: Nr"));
        // A short line in the middle is an error; as the last line it is dropped with a warning.
        let short = format!("x\n{}0xcb 1 2\n{}", row(1), row(2));
        assert!(parse_openshoe(p, &short)
            .unwrap_err()
            .to_string()
            .starts_with("d.txt:3:"));
        let cut = format!("x\n{}{}0xcb 1 2\n", row(1), row(2));
        let r = parse_openshoe(p, &cut).unwrap();
        assert_eq!(r.samples.len(), 2);
        assert!(r.warnings[0].contains("d.txt:4: the last line has 3 of 17"));
    }
}
