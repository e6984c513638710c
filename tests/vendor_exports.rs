//! Raw vendor exports as their tools and loggers write them: Xsens MT Manager (preamble, `//`
//! comments, a wrapping PacketCounter or SampleTimeFine, lost packets), a logger that repeats
//! rows (NGIMU), the original x-IMU (no clock), and preambles in any CSV (`--skip-rows`,
//! `--comment`). The layouts not shared in `../shared/data` are written here from the vendors'
//! documented columns, with the OpenShoe walk's samples.

mod common;
use common::{temp_dir, xio_fields, zupt};
use std::path::{Path, PathBuf};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(rel)
}

/// `zupt run --summary-json` on `path` with `args`: (summary, stderr); fails the test unless
/// it succeeds.
fn run(path: &Path, args: &[&str]) -> (serde_json::Value, String) {
    let out = zupt()
        .args(["run", "--summary-json", "--input"])
        .arg(path)
        .args(args)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{}: {err}", path.display());
    (serde_json::from_slice(&out.stdout).unwrap(), err)
}

/// `zupt run` on `path` with `args`, which must fail: its stderr.
fn refused(path: &Path, args: &[&str]) -> String {
    let out = zupt()
        .args(["run", "--input"])
        .arg(path)
        .args(args)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "{err}");
    err
}

fn end(j: &serde_json::Value) -> [f64; 3] {
    let e = &j["end_position_ned_m"];
    [0, 1, 2].map(|i| e[i].as_f64().unwrap())
}

fn close(a: [f64; 3], b: [f64; 3], tol: f64) {
    for i in 0..3 {
        assert!((a[i] - b[i]).abs() <= tol, "axis {i}: {a:?} vs {b:?}");
    }
}

/// The OpenShoe walk's first `n` samples (SI, body frame, 250 Hz).
fn samples(n: usize) -> Vec<zupt_core::ImuSample> {
    let p = data("openshoe-100521-44/data_inert.txt");
    let rec = zupt_core::io::read(&p, zupt_core::io::Format::Openshoe).unwrap();
    rec.samples[..n].to_vec()
}

fn si_csv(s: &[zupt_core::ImuSample]) -> String {
    let mut t = String::from("t_s,ax,ay,az,gx,gy,gz\n");
    for x in s {
        let (f, w) = (x.acc_m_s2, x.gyro_rad_s);
        t += &format!(
            "{},{},{},{},{},{},{}\n",
            x.t_s, f.x, f.y, f.z, w.x, w.y, w.z
        );
    }
    t
}

/// The shared Xsens files read with no flags: the preamble skipped, the PacketCounter read at
/// the stated 100 Hz, and the same track as the file declared by hand (`--format csv
/// --skip-rows 1 --columns … --rate 100`).
#[test]
fn xsens_shared_files_read_without_flags() {
    let p = data("xsens-mtw/1-4_rf.txt");
    let (j, err) = run(&p, &[]);
    assert!(err.contains("xsens: header on line 2"), "{err}");
    assert!(err.contains("PacketCounter / 100 Hz"), "{err}");
    assert_eq!(j["samples"], 2849);
    assert!((j["checks"]["rate_hz"].as_f64().unwrap() - 100.0).abs() < 1e-9);
    // Each stride runs between two consecutive stance phases, the walk's last one (it ends
    // standing) counted too.
    let strides = &j["strides"];
    assert_eq!(
        strides["stance_phases"].as_u64().unwrap(),
        strides["count"].as_u64().unwrap() + 1,
        "{strides}"
    );
    let (k, _) = run(
        &p,
        &[
            "--format",
            "csv",
            "--skip-rows",
            "1",
            "--columns",
            "t=PacketCounter,ax=Acc_X,ay=Acc_Y,az=Acc_Z,gx=Gyr_X,gy=Gyr_Y,gz=Gyr_Z",
            "--rate",
            "100",
        ],
    );
    close(end(&j), end(&k), 1e-9);
    // Trial 10-3 lost packets: filled by default up to 0.15 s, said in a warning.
    let (j, _) = run(&data("xsens-mtw/10-3_rf.txt"), &[]);
    assert!(j["checks"]["filled_samples"].as_u64().unwrap() > 0, "{j}");
    assert!(j["warnings"]
        .as_array()
        .unwrap()
        .iter()
        .any(|w| w.as_str().unwrap().contains("interpolated at 100 Hz")));
}

/// MT Manager's own layouts: a `//` block with `// Update Rate:`, `;` between fields, a
/// PacketCounter that wraps at 65,536 and jumps over two lost packets; and SampleTimeFine
/// alone (10 kHz ticks, wrapping at 2³²). Both give the plain CSV's track.
#[test]
fn xsens_mt_manager_layouts_unwrap_their_counters() {
    let dir = temp_dir("xsens-mt");
    let s = samples(3000);
    std::fs::write(dir.join("si.csv"), si_csv(&s)).unwrap();
    let (want, _) = run(&dir.join("si.csv"), &[]);
    let mut counter = String::from("// General information:\n//  MT Manager version: 4.6\n// Device information:\n//  DeviceId: 00B4AB12\n// Device settings:\n// Update Rate: 250.0Hz\n// Filter Profile: general\nPacketCounter;Acc_X;Acc_Y;Acc_Z;Gyr_X;Gyr_Y;Gyr_Z\n");
    let mut fine = String::from(
        "// Update Rate not written\nSampleTimeFine\tAcc_X\tAcc_Y\tAcc_Z\tGyr_X\tGyr_Y\tGyr_Z\n",
    );
    for (k, x) in s.iter().enumerate() {
        let (f, w) = (x.acc_m_s2, x.gyro_rad_s);
        let v = format!("{};{};{};{};{};{}", f.x, f.y, f.z, w.x, w.y, w.z);
        // Samples 1000 and 1001 lost: the counter jumps by 3.
        if k != 1000 && k != 1001 {
            counter += &format!("{};{v}\n", (65_000 + k) % 65_536);
        }
        let tick = (4_294_967_296u64 - 20_000 + 40 * k as u64) % 4_294_967_296;
        fine += &format!("{tick}\t{}\n", v.replace(';', "\t"));
    }
    std::fs::write(dir.join("counter.txt"), &counter).unwrap();
    std::fs::write(dir.join("fine.txt"), &fine).unwrap();
    let (j, err) = run(&dir.join("counter.txt"), &[]);
    assert!(
        err.contains("PacketCounter / 250 Hz (from `// Update Rate: 250.0Hz`"),
        "{err}"
    );
    assert_eq!(j["samples"], 3000, "the two lost samples filled");
    assert_eq!(j["checks"]["filled_samples"], 2);
    // Two interpolated samples of a 12 s walk move its end by less than a centimetre.
    close(end(&j), end(&want), 0.01);
    let (j, err) = run(&dir.join("fine.txt"), &[]);
    assert!(err.contains("SampleTimeFine"), "{err}");
    assert_eq!(j["samples"], 3000);
    close(end(&j), end(&want), 1e-6);
}

/// A logger that resends a row after lost packets (NGIMU): exact repeats are dropped with a
/// note and `checks.duplicate_rows`, and the track is the clean file's; two different rows at
/// one time are an error naming both lines.
#[test]
fn repeated_rows_are_dropped_and_conflicts_named() {
    let dir = temp_dir("ngimu-dups");
    let s = samples(4000);
    let head = "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g),Barometer (hPa)\n";
    let (mut clean, mut dup, mut bad) = (head.to_string(), head.to_string(), head.to_string());
    let mut repeats = 0;
    for (k, x) in s.iter().enumerate() {
        let row = format!("{},{},1013.2\n", x.t_s, xio_fields(x));
        clean += &row;
        dup += &row;
        bad += &row;
        if k % 397 == 5 {
            dup += &row;
            repeats += 1;
        }
        if k == 2000 {
            bad += &row.replace(",1013.2", ",1013.3");
        }
    }
    for (n, t) in [("clean.csv", &clean), ("dup.csv", &dup), ("bad.csv", &bad)] {
        std::fs::write(dir.join(n), t).unwrap();
    }
    let (a, _) = run(&dir.join("clean.csv"), &[]);
    let (b, err) = run(&dir.join("dup.csv"), &[]);
    assert_eq!(b["checks"]["duplicate_rows"], repeats);
    assert!(
        err.contains(&format!(
            "{repeats} rows repeat the row before exactly (the first at line 8)"
        )),
        "{err}"
    );
    assert_eq!(a["samples"], b["samples"]);
    close(end(&a), end(&b), 0.0);
    let err = refused(&dir.join("bad.csv"), &[]);
    assert!(
        err.contains("bad.csv:2003") && err.contains("repeats line 2002"),
        "{err}"
    );
}

/// A logger that loses packets and resends the row after each loss (x-io's NGIMU): with no
/// flag, the repeats are dropped and the gaps filled on the time stamps' own period, as
/// `--rate HZ --fill-gaps` does on the de-duplicated file, with a warning and
/// `checks.filled_*`; the duration is the clock's. `--rate` alone (re-timing every row, the old
/// advice) squeezes the lost time out and lands farther from the full record's track. Stamps
/// too irregular to give a period keep the gap error, which names `--rate`.
#[test]
fn a_logger_that_loses_packets_reads_without_flags() {
    let dir = temp_dir("ngimu-lost");
    let s = samples(6000);
    let head = "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g),Barometer (hPa)\n";
    let row = |x: &zupt_core::ImuSample, t: f64| format!("{t:.6},{},1013.2\n", xio_fields(x));
    let (mut full, mut raw, mut dedup) = (head.to_string(), head.to_string(), head.to_string());
    let (mut lost, mut gaps, mut k) = (0usize, 0usize, 0usize);
    while k < s.len() {
        let r = row(&s[k], k as f64 * 0.004);
        raw += &r;
        dedup += &r;
        // From 2 s on, every 0.7 s: 1 to 4 packets lost, the next row sent twice.
        if k > 500 && k % 173 == 100 && k + 5 < s.len() {
            let n = 1 + (k / 173) % 4;
            let next = row(&s[k + n + 1], (k + n + 1) as f64 * 0.004);
            raw += &next;
            raw += &next;
            dedup += &next;
            (lost, gaps, k) = (lost + n, gaps + 1, k + n + 2);
        } else {
            k += 1;
        }
    }
    for x in s.iter().enumerate() {
        full += &row(x.1, x.0 as f64 * 0.004);
    }
    for (n, t) in [
        ("full.csv", &full),
        ("raw.csv", &raw),
        ("dedup.csv", &dedup),
    ] {
        std::fs::write(dir.join(n), t).unwrap();
    }
    let (want, _) = run(&dir.join("full.csv"), &[]);
    let (j, err) = run(&dir.join("raw.csv"), &[]);
    assert_eq!(j["checks"]["duplicate_rows"], gaps);
    assert_eq!(j["checks"]["filled_gaps"], gaps);
    assert_eq!(j["checks"]["filled_samples"], lost);
    assert_eq!(j["samples"], 6000);
    assert!(
        err.contains(&format!(
            "raw.csv: {lost} samples lost in {gaps} gaps were interpolated at 250.000 Hz, the time stamps' period"
        )) && err.contains("--fill-gaps SECONDS"),
        "{err}"
    );
    let (declared, _) = run(
        &dir.join("dedup.csv"),
        &["--rate", "250", "--fill-gaps", "0.15"],
    );
    close(end(&j), end(&declared), 1e-9);
    let (filled, _) = run(&dir.join("dedup.csv"), &["--fill-gaps", "0.15"]);
    close(end(&j), end(&filled), 0.0);
    let (squeezed, _) = run(&dir.join("dedup.csv"), &["--rate", "250"]);
    let off = |a: [f64; 3]| {
        let w = end(&want);
        ((a[0] - w[0]).powi(2) + (a[1] - w[1]).powi(2)).sqrt()
    };
    assert!(
        off(end(&j)) < off(end(&squeezed)),
        "filled {} m, re-timed {} m from the full record's end",
        off(end(&j)),
        off(end(&squeezed))
    );
    // A gap longer than the default 0.15 s is refused, naming the line and the flag.
    let mut long = head.to_string();
    for (k, x) in s[..2000].iter().enumerate() {
        if !(1000..1050).contains(&k) {
            long += &row(x, k as f64 * 0.004);
        }
    }
    std::fs::write(dir.join("long.csv"), long).unwrap();
    let err = refused(&dir.join("long.csv"), &[]);
    assert!(
        err.contains("long.csv:1002: t_s: gap of 0.204000 s") && err.contains("--fill-gaps"),
        "{err}"
    );
    // Bursty stamps (three rows per 12 ms packet) give no period: the gap error names --rate.
    let mut bursty = head.to_string();
    for (k, x) in s[..2000].iter().enumerate() {
        if k != 1000 {
            bursty += &row(x, (k / 3) as f64 * 0.012 + (k % 3) as f64 * 1e-5);
        }
    }
    std::fs::write(dir.join("bursty.csv"), bursty).unwrap();
    let err = refused(&dir.join("bursty.csv"), &[]);
    assert!(err.contains("--rate HZ"), "{err}");
    let err = refused(&dir.join("bursty.csv"), &["--fill-gaps", "0.1"]);
    assert!(
        err.contains("too irregular") && err.contains("--rate HZ"),
        "{err}"
    );
}

/// The original x-IMU: no clock, so `--rate` is required and its absence names the 256 Hz
/// default; with it, the plain CSV's track.
#[test]
fn ximu_needs_its_rate() {
    let dir = temp_dir("ximu");
    let s = samples(3000);
    std::fs::write(dir.join("si.csv"), si_csv(&s)).unwrap();
    let (want, _) = run(&dir.join("si.csv"), &[]);
    let mut t = String::from("Packet number,Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g),Magnetometer X (G),Magnetometer Y (G),Magnetometer Z (G)\n");
    let mut packet = 3u64;
    for x in &s {
        t += &format!("{packet},{},0.026,0.025,-0.32\n", xio_fields(x));
        packet += 1 + packet % 3; // other packet types share the counter
    }
    let p = dir.join("CalInertialAndMag.csv");
    std::fs::write(&p, t).unwrap();
    let err = refused(&p, &[]);
    assert!(err.contains("--rate") && err.contains("256 Hz"), "{err}");
    let (j, err) = run(&p, &["--rate", "250"]);
    assert!(!err.contains("re-timed"), "{err}");
    close(end(&j), end(&want), 1e-6);
}

/// A preamble before the header: the error shows where a header is and names `--skip-rows`,
/// which then reads it; `--comment` skips comment lines anywhere.
#[test]
fn preambles_and_comments() {
    let dir = temp_dir("preamble");
    let s = samples(2000);
    let si = si_csv(&s);
    std::fs::write(dir.join("si.csv"), &si).unwrap();
    let (want, _) = run(&dir.join("si.csv"), &[]);
    let p = dir.join("pre.csv");
    std::fs::write(&p, format!("Logger v2\nsubject: 7\nrate 250 Hz\n{si}")).unwrap();
    let err = refused(&p, &[]);
    assert!(
        err.contains("line 4 holds a header with `t_s`") && err.contains("--skip-rows 3"),
        "{err}"
    );
    let (j, _) = run(&p, &["--skip-rows", "3"]);
    close(end(&j), end(&want), 0.0);
    let mut commented = String::from("# exported 2026-01-01\n");
    for (k, l) in si.lines().enumerate() {
        commented += l;
        commented.push('\n');
        if k % 500 == 7 {
            commented += "# marker\n";
        }
    }
    let c = dir.join("comments.csv");
    std::fs::write(&c, commented).unwrap();
    let (j, _) = run(&c, &["--comment", "#"]);
    close(end(&j), end(&want), 0.0);
    let out = zupt().arg("formats").output().unwrap();
    let t = String::from_utf8(out.stdout).unwrap();
    assert!(t.contains("xsens") && t.contains("ximu") && t.contains("PacketCounter"));
}

/// `--gyro-bias stand` on an Xsens walk whose sensor reads the same rate at rest at both ends
/// (left foot, about 1.3 °/s): the rate of its 4.8 s initial stand is the bias, and the 10 m
/// out-and-back walk ends 0.34 m from its start instead of 1.62 m (docs/RESULTS.md, "Other
/// rates, gyro biases, and the gyro at rest"); the note names the bias. A record whose first
/// stand is too short gets a warning and the zero bias.
#[test]
fn gyro_bias_from_the_initial_stand() {
    let p = data("xsens-mtw/1-4_lf.txt");
    let (off, _) = run(&p, &[]);
    let (on, err) = run(&p, &["--gyro-bias", "stand"]);
    assert!(
        err.contains("gyro bias from the initial stand (4.80 s)"),
        "{err}"
    );
    let (a, b) = (
        off["end_error_horizontal_m"].as_f64().unwrap(),
        on["end_error_horizontal_m"].as_f64().unwrap(),
    );
    assert!(
        b < 0.5 * a,
        "end error {b} m with the stand's bias against {a} m"
    );
    let (short, _) = run(&data("xsens-mtw/10-3_lf.txt"), &["--gyro-bias", "stand"]);
    assert!(
        short["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("initial stand lasts")),
        "{short}"
    );
}
