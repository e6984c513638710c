//! Vendor presets: the column names, units and clocks of the exports `zupt run` reads
//! without declarations (SensorConnect, x-io, Xsens, the original x-IMU).

use std::path::Path;

use crate::error::Result;
use crate::input::{self, ColumnMap, InputSpec};
use crate::io::{perr, Format};

/// Lines searched for an Xsens header (after its `//` comments or a preamble).
pub const XSENS_HEADER_SEARCH: usize = 100;

/// Xsens's `SampleTimeFine` clock: ticks of 100 µs, a 32-bit counter.
pub const XSENS_FINE_TICK_S: f64 = 1e-4;
/// Xsens's `PacketCounter`: a 16-bit counter of samples.
pub const XSENS_PACKET_WRAP: f64 = 65_536.0;

/// The original x-IMU's default output rate (Hz), named in the error that asks for `--rate`.
pub const XIMU_DEFAULT_RATE_HZ: f64 = 256.0;

/// The rate (Hz) an Xsens export's preamble states: `// Update Rate: 100.0Hz` (MT Manager) or
/// `Acquisition frequency: 100 Hz`; with the line it came from.
fn xsens_stated_rate(lines: &[&str]) -> Option<(f64, String)> {
    lines.iter().find_map(|l| {
        let low = l.to_ascii_lowercase();
        let at = low.find("update rate").or_else(|| low.find("frequency"))?;
        let rest = &l[at..];
        let num: String = rest
            .chars()
            .skip_while(|c| !c.is_ascii_digit())
            .take_while(|c| c.is_ascii_digit() || *c == '.')
            .collect();
        let hz: f64 = num.parse().ok()?;
        (hz.is_finite() && hz > 0.0).then(|| (hz, l.trim().to_string()))
    })
}

/// The columns and units of a vendor preset, where the user declared none of their own, and
/// notes naming what the preset decided (the header's line, the clock and its rate).
///
/// # Errors
/// An x-IMU file without `--rate`; an Xsens file without a clock (no `SampleTimeFine`, no
/// stated rate and no `--rate`).
pub fn preset_spec(
    path: &Path,
    format: Format,
    text: &str,
    user: &InputSpec,
) -> Result<(InputSpec, Vec<String>)> {
    use input::{AccUnit, GyroUnit, TimeUnit};
    let cols = |v: [&str; 7]| ColumnMap {
        names: v.map(str::to_string),
    };
    // x-io's exports (x-IMU, x-IMU3, NGIMU) name their inertial columns alike; only the
    // time column differs.
    let xio = |t: &str| {
        cols([
            t,
            "Accelerometer X (g)",
            "Accelerometer Y (g)",
            "Accelerometer Z (g)",
            "Gyroscope X (deg/s)",
            "Gyroscope Y (deg/s)",
            "Gyroscope Z (deg/s)",
        ])
    };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut notes = Vec::new();
    let mut spec = user.clone();
    let header = match format {
        Format::Xsens if user.skip_rows == 0 => {
            let lines: Vec<&str> = text.lines().take(XSENS_HEADER_SEARCH).collect();
            let at = lines
                .iter()
                .position(|l| l.contains("Acc_X") && l.contains("Gyr_X"))
                .unwrap_or(0);
            if at > 0 {
                notes.push(format!(
                    "xsens: header on line {} (the {at} line{} before it skipped: comments and preamble)",
                    at + 1,
                    if at == 1 { "" } else { "s" }
                ));
            }
            spec.skip_rows = at;
            lines.get(at).copied().unwrap_or("")
        }
        _ => text
            .lines()
            .skip(user.skip_rows)
            .find(|l| !l.trim().is_empty())
            .unwrap_or(""),
    };
    let (columns, acc, gyro, time) = match format {
        Format::Sensorconnect if header.contains(":estCompensatedAccelX") => (
            cols([
                "Time",
                "*:estCompensatedAccelX",
                "*:estCompensatedAccelY",
                "*:estCompensatedAccelZ",
                "*:estAngularRateX",
                "*:estAngularRateY",
                "*:estAngularRateZ",
            ]),
            AccUnit::MPerS2,
            GyroUnit::RadPerS,
            TimeUnit::S,
        ),
        Format::Sensorconnect => (
            cols([
                "Time",
                "*:scaledAccelX",
                "*:scaledAccelY",
                "*:scaledAccelZ",
                "*:scaledGyroX",
                "*:scaledGyroY",
                "*:scaledGyroZ",
            ]),
            AccUnit::G,
            GyroUnit::RadPerS,
            TimeUnit::S,
        ),
        Format::Xsens => {
            if user.comment.is_none() {
                spec.comment = Some("//".into());
            }
            let lines: Vec<&str> = text.lines().take(spec.skip_rows.max(1)).collect();
            let stated = xsens_stated_rate(&lines);
            let fine = header.contains("SampleTimeFine");
            let (t, tick, wrap, note) = match (stated, fine, user.rate_hz) {
                (_, _, Some(r)) if header.contains("PacketCounter") => (
                    "PacketCounter",
                    1.0 / r,
                    XSENS_PACKET_WRAP,
                    format!("xsens: time = PacketCounter / {r} Hz (--rate)"),
                ),
                (Some((r, line)), _, None) if header.contains("PacketCounter") => (
                    "PacketCounter",
                    1.0 / r,
                    XSENS_PACKET_WRAP,
                    format!("xsens: time = PacketCounter / {r} Hz (from `{line}`; --rate to override)"),
                ),
                (_, true, _) => (
                    "SampleTimeFine",
                    XSENS_FINE_TICK_S,
                    4_294_967_296.0,
                    "xsens: time = SampleTimeFine (the sensor's 10 kHz clock)".to_string(),
                ),
                _ => {
                    return Err(perr(
                        path,
                        spec.skip_rows + 1,
                        "PacketCounter",
                        "an Xsens export needs a clock: a `// Update Rate:` line, a SampleTimeFine column, or --rate HZ (the rate set in MT Manager)",
                    ))
                }
            };
            // The counter is the clock: a --rate gives its tick, it does not re-time the rows,
            // so lost packets are gaps, filled where short.
            spec.rate_hz = None;
            if t == "PacketCounter" {
                spec.counter_rate_hz = Some(1.0 / tick);
                spec.fill_gaps_s = user.fill_gaps_s.or(Some(crate::gaps::DEFAULT_FILL_S));
            }
            spec.time_tick_s = Some(tick);
            spec.time_wrap = Some(wrap);
            notes.push(note);
            (
                cols([t, "Acc_X", "Acc_Y", "Acc_Z", "Gyr_X", "Gyr_Y", "Gyr_Z"]),
                AccUnit::MPerS2,
                GyroUnit::RadPerS,
                TimeUnit::S,
            )
        }
        Format::Ximu => {
            if user.rate_hz.is_none() {
                return Err(perr(
                    path,
                    spec.skip_rows + 1,
                    "Packet number",
                    format!("an original x-IMU CSV has no clock (its packet number counts every packet type, so it steps by 1 to 3): give --rate HZ, the sensor's output rate ({XIMU_DEFAULT_RATE_HZ} Hz by default)"),
                ));
            }
            spec.time_is_counter = true;
            (
                xio("Packet number"),
                AccUnit::G,
                GyroUnit::DegPerS,
                TimeUnit::S,
            )
        }
        _ => {
            // x-IMU3 stamps in µs; NGIMU's logged CSV in s.
            let (t, unit) = if !header.contains("Timestamp (us)") && header.contains("Time (s)") {
                ("Time (s)", TimeUnit::S)
            } else {
                ("Timestamp (us)", TimeUnit::Us)
            };
            (xio(t), AccUnit::G, GyroUnit::DegPerS, unit)
        }
    };
    spec.columns = user.columns.clone().or(Some(columns));
    if user.acc_unit == AccUnit::Auto {
        spec.acc_unit = acc;
    }
    if user.gyro_unit == GyroUnit::Auto {
        spec.gyro_unit = gyro;
    }
    if user.time_unit == TimeUnit::Auto {
        spec.time_unit = time;
    }
    spec.skip_empty_rows = format == Format::Sensorconnect || user.skip_empty_rows;
    Ok((spec, notes))
}
