//! The `zupt` binary on a user's own recordings: phone and vendor exports, declared columns,
//! units and axes, and implausible samples.

mod common;
use common::{temp_dir, xio_fields, zupt};
use std::path::Path;

/// OpenShoe's walk in `../shared/data`.
fn openshoe_walk() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/openshoe-100521-44/data_inert.txt")
}

/// A Sensor Logger phone export (Android's TotalAcceleration.csv, iOS's Accelerometer.csv +
/// Gravity.csv with the opposite sign, and the zip of the Android one) of the OpenShoe walk's
/// first 24 s gives the trajectory of the same samples as a plain SI CSV; gyroscope samples
/// outside the accelerometer's span are dropped with a note.
#[test]
fn sensorlogger_exports_read_without_conversion() {
    let dir = temp_dir("sensorlogger");
    let rec = zupt_core::io::read(&openshoe_walk(), zupt_core::io::Format::Openshoe).unwrap();
    let samples = &rec.samples[..6000];
    let mut si = String::from("t_s,ax,ay,az,gx,gy,gz\n");
    let csv = |rows: &mut dyn Iterator<Item = (f64, [f64; 3])>| {
        let mut t = String::from("time,seconds_elapsed,z,y,x\n");
        for (ts, v) in rows {
            t += &format!(
                "{},{ts},{},{},{}\n",
                1_700_000_000_000_000_000u64 + (ts * 1e9) as u64,
                v[2],
                v[1],
                v[0]
            );
        }
        t
    };
    for s in samples {
        let (f, w) = (s.acc_m_s2, s.gyro_rad_s);
        si += &format!(
            "{},{},{},{},{},{},{}\n",
            s.t_s, f.x, f.y, f.z, w.x, w.y, w.z
        );
    }
    let android = dir.join("android");
    let ios = dir.join("ios");
    std::fs::create_dir_all(&android).unwrap();
    std::fs::create_dir_all(&ios).unwrap();
    std::fs::write(dir.join("si.csv"), si).unwrap();
    let gyro = csv(&mut samples.iter().map(|s| (s.t_s, s.gyro_rad_s.into())));
    // One gyroscope sample after the accelerometer's last: dropped.
    let gyro_extra = gyro.clone() + "1700000024000000000,24.5,0,0,0\n";
    std::fs::write(android.join("Gyroscope.csv"), &gyro_extra).unwrap();
    std::fs::write(
        android.join("TotalAcceleration.csv"),
        csv(&mut samples.iter().map(|s| (s.t_s, s.acc_m_s2.into()))),
    )
    .unwrap();
    let g0 = samples[0].acc_m_s2;
    std::fs::write(ios.join("Gyroscope.csv"), &gyro).unwrap();
    std::fs::write(
        ios.join("Accelerometer.csv"),
        csv(&mut samples.iter().map(|s| (s.t_s, (-(s.acc_m_s2 - g0)).into()))),
    )
    .unwrap();
    std::fs::write(
        ios.join("Gravity.csv"),
        csv(&mut samples.iter().map(|s| (s.t_s, (-g0).into()))),
    )
    .unwrap();
    std::fs::write(
        ios.join("metadata.csv"),
        "version,device name,recording time,platform\n3,phone,2026-12-15,ios\n",
    )
    .unwrap();
    let zip_path = dir.join("android.zip");
    {
        use std::io::Write;
        let mut z = zip::ZipWriter::new(std::fs::File::create(&zip_path).unwrap());
        for f in ["Gyroscope.csv", "TotalAcceleration.csv"] {
            z.start_file(
                format!("export/{f}"),
                zip::write::SimpleFileOptions::default(),
            )
            .unwrap();
            z.write_all(&std::fs::read(android.join(f)).unwrap())
                .unwrap();
        }
        z.finish().unwrap();
    }
    let run = |p: &std::path::Path| {
        let out = zupt()
            .args(["run", "--summary-json", "--input"])
            .arg(p)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}: {}",
            p.display(),
            String::from_utf8_lossy(&out.stderr)
        );
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        (j, String::from_utf8(out.stderr).unwrap())
    };
    let (plain, _) = run(&dir.join("si.csv"));
    let (a, err) = run(&android);
    assert_eq!(a["end_position_ned_m"], plain["end_position_ned_m"]);
    assert!(
        err.contains("TotalAcceleration.csv") && err.contains("1 gyroscope samples outside"),
        "{err}"
    );
    let (z, _) = run(&zip_path);
    assert_eq!(z["end_position_ned_m"], plain["end_position_ned_m"]);
    let (i, err) = run(&ios);
    assert!(err.contains("negated: metadata.csv says iOS"), "{err}");
    let end = |j: &serde_json::Value| -> Vec<f64> {
        j["end_position_ned_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    for (x, y) in end(&i).iter().zip(end(&plain)) {
        assert!((x - y).abs() < 1e-6, "{:?} {:?}", end(&i), end(&plain));
    }
    std::fs::remove_file(ios.join("Gravity.csv")).unwrap();
    let out = zupt().args(["run", "--input"]).arg(&ios).output().unwrap();
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("needs Gravity.csv beside Accelerometer.csv")
    );
}

/// A user's own export: byte-order mark, `;` delimiter, vendor column names, g and °/s with
/// time in ms, and a last line cut mid-way. Declared with `--columns` (units left to `auto`), it
/// gives the trajectory of the same walk written in SI units, and the summary lists the dropped
/// line; the decisions are printed on stderr. OpenShoe's sensor is z up: `auto` turns it z
/// down, as `--axes x=x,y=-y,z=-z` does.
#[test]
fn own_data_columns_units_and_axes() {
    let dir = temp_dir("own");
    let src = openshoe_walk();
    let rec = zupt_core::io::read(&src, zupt_core::io::Format::Openshoe).unwrap();
    let g = zupt_core::io::STANDARD_GRAVITY;
    let (mut si, mut own) = (
        String::from("t_s,ax,ay,az,gx,gy,gz\n"),
        String::from("\u{feff}Time[ms];IMU.AccX;IMU.AccY;IMU.AccZ;IMU.GyrX;IMU.GyrY;IMU.GyrZ\n"),
    );
    for s in &rec.samples[..6000] {
        let (f, w) = (s.acc_m_s2, s.gyro_rad_s);
        si += &format!(
            "{},{},{},{},{},{},{}\n",
            s.t_s, f.x, f.y, f.z, w.x, w.y, w.z
        );
        own += &format!(
            "{};{};{};{};{};{};{}\n",
            s.t_s * 1e3,
            f.x / g,
            f.y / g,
            f.z / g,
            w.x.to_degrees(),
            w.y.to_degrees(),
            w.z.to_degrees()
        );
    }
    own += "24000;0.01;";
    let (a, b) = (dir.join("si.csv"), dir.join("own.csv"));
    std::fs::write(&a, si).unwrap();
    std::fs::write(&b, own).unwrap();
    let run = |args: &[&str], p: &std::path::Path| {
        let out = zupt()
            .args(["run", "--summary-json", "--input"])
            .arg(p)
            .args(args)
            .output()
            .unwrap();
        let j = common::success_json(&out);
        (j, String::from_utf8(out.stderr).unwrap())
    };
    let (ja, err_a) = run(&[], &a);
    assert!(err_a.contains("z up"), "{err_a}");
    let (jd, _) = run(&["--axes", "x=x,y=-y,z=-z"], &a);
    assert_eq!(ja["end_position_ned_m"], jd["end_position_ned_m"]);
    // Standard input (`--input -`) is read once and gives the file's result.
    let mut child = zupt()
        .args(["run", "--summary-json", "--input", "-"])
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    {
        use std::io::Write;
        let mut stdin = child.stdin.take().unwrap();
        stdin.write_all(&std::fs::read(&a).unwrap()).unwrap();
    }
    let out = child.wait_with_output().unwrap();
    common::success(&out);
    let js: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(ja["end_position_ned_m"], js["end_position_ned_m"]);
    let (jb, err) = run(
        &[
            "--columns",
            "t=Time[ms],ax=*AccX,ay=*AccY,az=*AccZ,gx=*GyrX,gy=*GyrY,gz=*GyrZ",
        ],
        &b,
    );
    for n in [
        "time unit auto: ms",
        "accelerometer unit auto: g",
        "gyro unit auto: °/s",
        "z up",
    ] {
        assert!(err.contains(n), "{n}: {err}");
    }
    assert_eq!(ja["samples"], jb["samples"]);
    assert_eq!(ja["stance_count"], jb["stance_count"]);
    for i in 0..3 {
        let (pa, pb) = (
            ja["end_position_ned_m"][i].as_f64().unwrap(),
            jb["end_position_ned_m"][i].as_f64().unwrap(),
        );
        assert!((pa - pb).abs() < 1e-6, "axis {i}: {pa} vs {pb}");
    }
    let w = jb["warnings"].as_array().unwrap();
    assert!(
        w.iter().any(|x| x
            .as_str()
            .unwrap()
            .contains("the last line has 3 of 7 fields")),
        "{w:?}"
    );
    assert_eq!(ja["warnings"], serde_json::json!([]));
    // Declaring a unit the data contradict is a warning that names the fix.
    let (jc, _) = run(
        &[
            "--columns",
            "t=Time[ms],ax=*AccX,ay=*AccY,az=*AccZ,gx=*GyrX,gy=*GyrY,gz=*GyrZ",
            "--acc-unit",
            "m/s2",
        ],
        &b,
    );
    let w = jc["warnings"].as_array().unwrap();
    assert!(
        w.iter()
            .any(|x| x.as_str().unwrap().contains("--acc-unit g")),
        "{w:?}"
    );
    // --strict makes those warnings an exit code, after the outputs.
    let out = zupt()
        .args(["run", "--strict", "--acc-unit", "m/s2", "--input"])
        .arg(&b)
        .args([
            "--columns",
            "t=Time[ms],ax=*AccX,ay=*AccY,az=*AccZ,gx=*GyrX,gy=*GyrY,gz=*GyrZ",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8(out.stderr)
        .unwrap()
        .contains("--strict: "));
    // --print-config prints the effective TOML and nothing else runs.
    let out = zupt()
        .args(["run", "--print-config", "--input"])
        .arg(&a)
        .output()
        .unwrap();
    assert!(out.status.success());
    let t: toml::Table = toml::from_str(&String::from_utf8(out.stdout).unwrap()).unwrap();
    assert_eq!(t["detector"]["kind"].as_str(), Some("adaptive"));
    assert!((t["sample_period_s"].as_float().unwrap() - 0.004).abs() < 1e-6);
}

/// A spike of 10⁶ m/s² is refused before the filter meets it, naming the file, line, field
/// and time (not a "numerical failure").
#[test]
fn implausible_samples_are_errors_with_line_and_time() {
    let dir = temp_dir("spike");
    let p = dir.join("spike.csv");
    let mut text = String::from("t_s,ax,ay,az,gx,gy,gz\n");
    for k in 0..100 {
        let az = if k == 60 { 1e6 } else { -9.8 };
        text += &format!("{},0,0,{az},0,0,0\n", k as f64 * 0.01);
    }
    std::fs::write(&p, text).unwrap();
    let out = zupt().args(["run", "--input"]).arg(&p).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("spike.csv:62: ax..az: implausible sample at t = 0.6 s"),
        "{err}"
    );
}

/// The vendor presets are recognised from their headers and give the trajectory of the same walk
/// in SI units: SensorConnect (`Time` in s, `<device>:scaledAccel*` in g, `scaledGyro*` in
/// rad/s, rows with an empty value skipped and counted) and x-io (µs, g, °/s). `zupt formats`
/// lists them.
#[test]
fn vendor_presets_read_without_conversion() {
    let dir = temp_dir("presets");
    let src = openshoe_walk();
    let rec = zupt_core::io::read(&src, zupt_core::io::Format::Openshoe).unwrap();
    let g = zupt_core::io::STANDARD_GRAVITY;
    let mut si = String::from("t_s,ax,ay,az,gx,gy,gz\n");
    let mut sc = String::from("Time,6251.1:scaledAccelX,6251.1:scaledAccelY,6251.1:scaledAccelZ,6251.1:scaledGyroX,6251.1:scaledGyroY,6251.1:scaledGyroZ,6251.1:valid\n");
    let mut xio = String::from("Timestamp (us),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g)\n");
    // NGIMU's logged sensors CSV: time in s, magnetometer and barometer columns besides.
    let mut ngimu = String::from("Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g),Magnetometer X (uT),Magnetometer Y (uT),Magnetometer Z (uT),Barometer (hPa)\n");
    for (k, s) in rec.samples[..4000].iter().enumerate() {
        let (f, w) = (s.acc_m_s2, s.gyro_rad_s);
        si += &format!(
            "{},{},{},{},{},{},{}\n",
            s.t_s, f.x, f.y, f.z, w.x, w.y, w.z
        );
        sc += &format!(
            "{},{},{},{},{},{},{},1\n",
            s.t_s,
            f.x / g,
            f.y / g,
            f.z / g,
            w.x,
            w.y,
            w.z
        );
        if k % 1000 == 500 {
            sc += &format!("{},,,,,,,0\n", s.t_s + 0.001);
        }
        // x-io's columns after the time: gyroscope (°/s), then accelerometer (g).
        let gyro_acc = xio_fields(s);
        ngimu += &format!("{},{gyro_acc},21.5,-3.25,40.0,1013.2\n", s.t_s);
        xio += &format!("{},{gyro_acc}\n", s.t_s * 1e6);
    }
    let files = [
        ("si.csv", si),
        ("sc.csv", sc),
        ("xio.csv", xio),
        ("ngimu.csv", ngimu),
    ];
    let mut res = Vec::new();
    for (name, text) in &files {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        let out = zupt()
            .args(["run", "--summary-json", "--input"])
            .arg(&p)
            .output()
            .unwrap();
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(out.status.success(), "{name}: {err}");
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        res.push((j, err));
    }
    assert!(
        res[1].1.contains("skipped 4 rows with empty values"),
        "{}",
        res[1].1
    );
    for (j, _) in &res[1..] {
        assert_eq!(j["samples"], res[0].0["samples"]);
        assert_eq!(j["stance_count"], res[0].0["stance_count"]);
        for i in 0..3 {
            let (a, b) = (
                res[0].0["end_position_ned_m"][i].as_f64().unwrap(),
                j["end_position_ned_m"][i].as_f64().unwrap(),
            );
            assert!((a - b).abs() < 1e-6, "axis {i}: {a} vs {b}");
        }
    }
    let out = zupt().arg("formats").output().unwrap();
    let t = String::from_utf8(out.stdout).unwrap();
    assert!(t.contains("sensorconnect") && t.contains("xio") && t.contains("scaledAccelX"));
}

/// A spreadsheet export in a European locale (`;` between fields, decimal commas, CRLF line
/// ends) gives the trajectory of the same samples written with points, and says how it read
/// them; a number with both a point and a comma is an error naming its line and column.
#[test]
fn decimal_commas_read_as_points() {
    let dir = temp_dir("decimal-comma");
    let rec = zupt_core::io::read(&openshoe_walk(), zupt_core::io::Format::Openshoe).unwrap();
    let (mut dots, mut commas) = (
        String::from("t_s,ax,ay,az,gx,gy,gz\n"),
        String::from("t_s;ax;ay;az;gx;gy;gz\r\n"),
    );
    for s in &rec.samples[..6000] {
        let (f, w) = (s.acc_m_s2, s.gyro_rad_s);
        let v = [s.t_s, f.x, f.y, f.z, w.x, w.y, w.z].map(|x| x.to_string());
        dots += &(v.join(",") + "\n");
        commas += &(v.map(|x| x.replace('.', ",")).join(";") + "\r\n");
    }
    std::fs::write(dir.join("dots.csv"), dots).unwrap();
    std::fs::write(dir.join("commas.csv"), &commas).unwrap();
    let run = |name: &str| {
        let out = zupt()
            .args(["run", "--summary-json", "--input"])
            .arg(dir.join(name))
            .output()
            .unwrap();
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(out.status.success(), "{name}: {err}");
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        (j, err)
    };
    let (d, _) = run("dots.csv");
    let (c, err) = run("commas.csv");
    assert_eq!(c["end_position_ned_m"], d["end_position_ned_m"]);
    // The note names the first field written with a comma (line 2: the time is `0`).
    let names = ["t_s", "ax", "ay", "az", "gx", "gy", "gz"];
    let row: Vec<&str> = commas.lines().nth(1).unwrap().split(';').collect();
    let k = row.iter().position(|f| f.contains(',')).unwrap();
    let value: f64 = row[k].replace(',', ".").parse().unwrap();
    assert!(
        err.contains(&format!(
            "commas.csv:2: {}: `{}` read as {value}: decimal commas are read as decimal points",
            names[k], row[k]
        )),
        "{err}"
    );
    std::fs::write(
        dir.join("mixed.csv"),
        "t_s;ax;ay;az;gx;gy;gz\n0;0;0;-9,81;0;0;0\n0,005;1.234,5;0;-9,81;0;0;0\n",
    )
    .unwrap();
    let out = zupt()
        .args(["run", "--input"])
        .arg(dir.join("mixed.csv"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("mixed.csv:3: ax: `1.234,5` is not a number (a decimal comma is read only as in `0,005`: one comma, no point)"),
        "{err}"
    );
}

/// Time stamps written as dates (a data frame's `2024-03-01 12:00:00.004000`) give the
/// trajectory of the same samples with times in seconds, whatever the zone they are written
/// in; a declared time unit other than seconds is refused for them, naming the fix.
#[test]
fn dates_as_time_stamps() {
    let dir = temp_dir("dates");
    let rec = zupt_core::io::read(&openshoe_walk(), zupt_core::io::Format::Openshoe).unwrap();
    let mut plain = String::from("t_s,ax,ay,az,gx,gy,gz\n");
    let (mut utc, mut cet) = (
        String::from("time,ax,ay,az,gx,gy,gz\n"),
        String::from("time,ax,ay,az,gx,gy,gz\n"),
    );
    for (k, s) in rec.samples[..6000].iter().enumerate() {
        let (f, w) = (s.acc_m_s2, s.gyro_rad_s);
        let rest = format!("{},{},{},{},{},{}\n", f.x, f.y, f.z, w.x, w.y, w.z);
        // 250 Hz: sample k at k × 4 ms, written in µs
        let us = k as u64 * 4000;
        let (sec, frac) = (us / 1_000_000, us % 1_000_000);
        plain += &format!("{},{rest}", us as f64 * 1e-6);
        utc += &format!(
            "2024-03-01 23:{:02}:{:02}.{frac:06},{rest}",
            sec / 60,
            sec % 60
        );
        // the same instants two hours ahead, written with their offset (the next day)
        cet += &format!(
            "2024-03-02T01:{:02}:{:02}.{frac:06}+02:00,{rest}",
            sec / 60,
            sec % 60
        );
    }
    for (name, text) in [("plain.csv", &plain), ("utc.csv", &utc), ("cet.csv", &cet)] {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let columns = "t=time,ax=ax,ay=ay,az=az,gx=gx,gy=gy,gz=gz";
    let run = |name: &str, extra: &[&str]| {
        let mut c = zupt();
        c.args(["run", "--summary-json", "--input"])
            .arg(dir.join(name))
            .args(extra);
        if name != "plain.csv" {
            c.args(["--columns", columns]);
        }
        c.output().unwrap()
    };
    let json = |o: std::process::Output| -> serde_json::Value {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let u = run("utc.csv", &[]);
    let err = String::from_utf8_lossy(&u.stderr).into_owned();
    assert!(
        err.contains("utc.csv:2: time: `2024-03-01 23:00:00.000000` read as 1709334000: time stamps written as dates are read as seconds since 1970-01-01 00:00:00 UTC"),
        "{err}"
    );
    let (u, c, p) = (
        json(u),
        json(run("cet.csv", &[])),
        json(run("plain.csv", &[])),
    );
    assert_eq!(u["end_position_ned_m"], c["end_position_ned_m"]);
    // The times since 1970 carry the f64's rounding at 1.7e9 s (2.4e-7 s) into the mean
    // period, so the tracks agree to far below a millimetre, not bit for bit.
    let end = |j: &serde_json::Value| -> Vec<f64> {
        j["end_position_ned_m"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    for (a, b) in end(&u).iter().zip(end(&p)) {
        assert!((a - b).abs() < 1e-6, "{:?} {:?}", end(&u), end(&p));
    }
    let o = run("utc.csv", &["--time-unit", "ms"]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("utc.csv:2: time: `2024-03-01 23:00:00.000000` is a date, read in seconds since 1970: the time unit ms does not apply to it (declare --time-unit s or auto)"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A logger that lost samples: without a flag the regular stamps' own period fills the gap
/// (up to 0.15 s), with a warning naming the flags; a gap past `--fill-gaps` is an error
/// naming the line; with `--rate 250 --fill-gaps 0.5` the lost samples are interpolated on the uniform
/// time base (the track has the intact walk's rows and times), counted in `checks` and warned
/// about (`--strict` fails); bursty stamps and a gap past the limit are errors naming the line.
#[test]
fn lost_samples_are_filled_on_request() {
    let dir = temp_dir("lost-samples");
    let rec = zupt_core::io::read(&openshoe_walk(), zupt_core::io::Format::Openshoe).unwrap();
    let (mut intact, mut lost) = (
        String::from("t_s,ax,ay,az,gx,gy,gz\n"),
        String::from("t_s,ax,ay,az,gx,gy,gz\n"),
    );
    for (k, s) in rec.samples[..6000].iter().enumerate() {
        let (f, w) = (s.acc_m_s2, s.gyro_rad_s);
        let row = format!(
            "{},{},{},{},{},{},{}\n",
            k as f64 * 0.004,
            f.x,
            f.y,
            f.z,
            w.x,
            w.y,
            w.z
        );
        intact += &row;
        // four samples lost after the 2,998th (lines 3,000–3,003 of the intact file)
        if !(2998..3002).contains(&k) {
            lost += &row;
        }
    }
    std::fs::write(dir.join("intact.csv"), intact).unwrap();
    std::fs::write(dir.join("lost.csv"), lost).unwrap();
    let run = |name: &str, extra: &[&str]| {
        zupt()
            .arg("run")
            .arg("--input")
            .arg(dir.join(name))
            .args(extra)
            .output()
            .unwrap()
    };
    let o = run("lost.csv", &["--summary-json"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["checks"]["filled_samples"], 4);
    assert_eq!(j["samples"], 6000);
    assert!(
        err.contains("lost.csv: 4 samples lost in 1 gaps were interpolated at 250.000 Hz, the time stamps' period (the longest 0.0200 s, before line 3000)")
            && err.contains("--fill-gaps SECONDS sets the limit; --rate HZ re-times every row instead"),
        "{err}"
    );
    let o = run("lost.csv", &["--fill-gaps", "0.01"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success()
            && err.contains("lost.csv:3000: t_s: gap of 0.020000 s before this sample (4 samples lost at 250.000 Hz, the time stamps' period), longer than the 0.01 s filled"),
        "{err}"
    );
    let (a, b) = (dir.join("intact_track.csv"), dir.join("lost_track.csv"));
    let o = zupt()
        .args([
            "run",
            "--rate",
            "250",
            "--fill-gaps",
            "0.5",
            "--summary-json",
            "--input",
        ])
        .arg(dir.join("lost.csv"))
        .arg("--output")
        .arg(&b)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let j: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(j["checks"]["filled_samples"], 4);
    assert_eq!(j["checks"]["filled_gaps"], 1);
    assert!(
        j["checks"]["warnings"][0]
            .as_str()
            .unwrap()
            .ends_with("lost.csv: 4 samples lost in 1 gaps were interpolated at 250 Hz (the longest 0.0200 s, before line 3000): the track is less accurate where they fall in a swing"),
        "{}",
        j["checks"]["warnings"]
    );
    let o = zupt()
        .args(["run", "--rate", "250", "--input"])
        .arg(dir.join("intact.csv"))
        .arg("--output")
        .arg(&a)
        .output()
        .unwrap();
    assert!(o.status.success());
    let times = |p: &std::path::Path| -> Vec<String> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .map(|l| l.split(',').next().unwrap().to_string())
            .collect()
    };
    assert_eq!(times(&a), times(&b));
    let o = run(
        "lost.csv",
        &["--rate", "250", "--fill-gaps", "0.5", "--strict"],
    );
    assert!(!o.status.success(), "a warning with --strict");
    let o = run("intact.csv", &["--rate", "100", "--fill-gaps", "0.5"]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("intact.csv:3: t_s: interval of 0.004000 s before this sample, under half the period of --rate 100 Hz: the time stamps are bursty or the rate is wrong"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let o = run("lost.csv", &["--rate", "250", "--fill-gaps", "0.01"]);
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("lost.csv:3000: t_s: gap of 0.020000 s before this sample (4 samples lost at 250 Hz), longer than --fill-gaps 0.01 s"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for bad in [
        &["--fill-gaps", "0"][..],
        &["--rate", "250", "--fill-gaps", "5"],
    ] {
        let o = run("lost.csv", bad);
        assert!(!o.status.success(), "{bad:?}");
    }
}

/// A declaration OpenShoe's reader cannot use (`--axes`, `--rate`, the unit flags,
/// `--columns`) is an error naming the flag; it was ignored in silence, with bit-identical
/// output.
#[test]
fn flags_openshoe_cannot_honour_are_errors() {
    let os = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/openshoe-100521-44/data_inert.txt");
    for (flag, value) in [
        ("--axes", "x=x,y=-y,z=-z"),
        ("--rate", "250"),
        ("--acc-unit", "g"),
        ("--gyro-unit", "rad/s"),
        ("--time-unit", "s"),
        ("--columns", "t=a,ax=b,ay=c,az=d,gx=e,gy=f,gz=g"),
    ] {
        let out = zupt()
            .args(["run", "--input"])
            .arg(&os)
            .args([flag, value])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{flag}: {err}");
        assert!(
            err.contains(&format!("{flag}: does not apply")),
            "{flag}: {err}"
        );
    }
}

/// A stream that is not text (`/dev/zero`) is refused at its first bytes instead of being
/// copied to a temporary file for ever (5 GB in 4 s before).
#[test]
fn a_binary_stream_is_refused_at_once() {
    let out = zupt()
        .args(["run", "--input", "/dev/zero"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("/dev/zero: byte 1 is a NUL"), "{err}");
}

/// A `sample_period_s` in `--config` that the time stamps contradict (1 s on a 200 Hz
/// walk: a track 27 km long) is a warning naming the key and the stamps' interval.
#[test]
fn a_sample_period_the_stamps_contradict_warns() {
    let dir = temp_dir("period-config");
    let cfg = dir.join("c.toml");
    std::fs::write(&cfg, "sample_period_s = 1\n").unwrap();
    let walk = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/pyshoe-vicon/2017-11-22-11-23-25.csv");
    let out = zupt()
        .args(["run", "--summary-json", "--input"])
        .arg(&walk)
        .arg("--config")
        .arg(&cfg)
        .output()
        .unwrap();
    let s = common::success_json(&out);
    assert!(
        s["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().starts_with(
                "sample_period_s = 1 s (--config), but the input's time base averages 0.00499"
            )),
        "{}",
        s["warnings"]
    );
}

/// A time column that does not advance is an error naming the file and the flags that help
/// (it was "invalid configuration: sample_period_s: 0", naming nothing); a directory that
/// is neither a simulated walk nor a Sensor Logger export says what a directory input is;
/// one training walk given twice to `zupt tune` is refused.
#[test]
fn unclear_inputs_get_messages_that_name_them() {
    let dir = temp_dir("unclear-inputs");
    let flat = dir.join("flat.csv");
    let mut text = String::from("t_s,ax,ay,az,gx,gy,gz\n");
    for _ in 0..300 {
        text += "1.0,0,0,-9.8,0,0,0\n";
    }
    std::fs::write(&flat, text).unwrap();
    let err = |args: &[&std::ffi::OsStr]| {
        let out = zupt().args(args).output().unwrap();
        assert!(!out.status.success());
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let e = err(&["run".as_ref(), "--input".as_ref(), flat.as_os_str()]);
    assert!(
        e.contains("flat.csv: ") && e.contains("the time column does not advance"),
        "{e}"
    );
    let empty = dir.join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let e = err(&["run".as_ref(), "--input".as_ref(), empty.as_os_str()]);
    assert!(e.contains("this one is neither: give a file"), "{e}");
    let e = err(&[
        "tune".as_ref(),
        "--train".as_ref(),
        flat.as_os_str(),
        flat.as_os_str(),
        "--out".as_ref(),
        dir.join("t.toml").as_os_str(),
    ]);
    assert!(e.contains("is given twice to --train"), "{e}");
}
