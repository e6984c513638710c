//! Inputs a careless or hostile user gives, each generated here: every one is an error that
//! names the file, the line and the field or flag and the fix, or a run with a note; never a
//! message about something the user did not touch.

mod common;
use common::{temp_dir, zupt};
use std::path::{Path, PathBuf};

/// The shared PyShoe walk as a plain `t_s,ax,ay,az,gx,gy,gz` CSV (s, m/s², rad/s, 200 Hz).
fn walk(dir: &Path) -> (PathBuf, Vec<String>) {
    let src = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/pyshoe-vicon/2017-11-22-11-23-25.csv");
    let text = std::fs::read_to_string(src).unwrap();
    let mut lines = vec!["t_s,ax,ay,az,gx,gy,gz".to_string()];
    for l in text.lines().skip(1) {
        lines.push(l.split(',').take(7).collect::<Vec<_>>().join(","));
    }
    let p = dir.join("B.csv");
    std::fs::write(&p, lines.join("\n") + "\n").unwrap();
    (p, lines)
}

fn stderr_of(path: &Path, args: &[&str]) -> (bool, String) {
    let out = zupt()
        .args(["run", "--input"])
        .arg(path)
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A declared time unit or rate that makes no IMU's rate names the flags (they were messages
/// about the detector's window or a covariance); a one-hour jump in the time column is a gap
/// of an hour, not of 3.6 s (`auto` took ms from the mean interval the jump skewed).
#[test]
fn time_bases_that_are_no_imus_name_the_flag() {
    let dir = temp_dir("hostile-time");
    let (b, lines) = walk(&dir);
    let (ok, e) = stderr_of(&b, &["--time-unit", "ms"]);
    assert!(
        !ok && e.contains("not an IMU's rate") && e.contains("--time-unit"),
        "{e}"
    );
    let (ok, e) = stderr_of(&b, &["--rate", "1e-9"]);
    assert!(
        !ok && e.contains("--rate 0.000000001: an IMU's sample rate"),
        "{e}"
    );
    let mut jumped = vec![lines[0].clone()];
    for (k, l) in lines.iter().enumerate().skip(1) {
        let mut f: Vec<String> = l.split(',').map(str::to_string).collect();
        if k > 3000 {
            f[0] = (f[0].parse::<f64>().unwrap() + 3600.0).to_string();
        }
        jumped.push(f.join(","));
    }
    let j = dir.join("jump.csv");
    std::fs::write(&j, jumped.join("\n") + "\n").unwrap();
    let (ok, e) = stderr_of(&j, &[]);
    assert!(
        !ok && e.contains("jump.csv:3002: t_s: gap of 3600.0"),
        "{e}"
    );
    // Under --rate the jump is re-timed away: said, with the line.
    let (ok, e) = stderr_of(&j, &["--rate", "200"]);
    assert!(
        ok && e.contains("jump.csv:3002: the time stamps jump by 3600.0"),
        "{e}"
    );
    let (ok, e) = stderr_of(&b, &["--rate", "200"]);
    assert!(ok && !e.contains("jump by"), "{e}");
}

/// Text a spreadsheet or an old tool wrote: UTF-16 and bare-CR line ends are named with the
/// fix; quoted numbers and names are read as what they quote.
#[test]
fn encodings_line_ends_and_quotes() {
    let dir = temp_dir("hostile-text");
    let (b, lines) = walk(&dir);
    let text = lines.join("\n") + "\n";
    let mut u16 = vec![0xFF, 0xFE];
    for c in text.encode_utf16().take(20_000) {
        u16.extend_from_slice(&c.to_le_bytes());
    }
    let p = dir.join("u16.csv");
    std::fs::write(&p, u16).unwrap();
    let (ok, e) = stderr_of(&p, &[]);
    assert!(
        !ok && e.contains("UTF-16 text") && e.contains("save the file as UTF-8"),
        "{e}"
    );
    assert!(!e.contains('\0'), "raw NULs echoed");
    let p = dir.join("cr.csv");
    std::fs::write(&p, text.replace('\n', "\r")).unwrap();
    let (ok, e) = stderr_of(&p, &[]);
    assert!(!ok && e.contains("bare carriage return"), "{e}");
    let quoted: Vec<String> = lines
        .iter()
        .map(|l| {
            l.split(',')
                .map(|f| format!("\"{f}\""))
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect();
    // Decimal commas in a comma-separated file: the cause is named.
    let euro = dir.join("euro.csv");
    std::fs::write(&euro, "t_s,ax,ay,az,gx,gy,gz\n0,0,0,1,5,-9,8,0,0,0\n").unwrap();
    let (ok, e) = stderr_of(&euro, &[]);
    assert!(
        !ok && e.contains("euro.csv:2") && e.contains("decimal commas in a comma-separated file"),
        "{e}"
    );
    let q = dir.join("q.csv");
    std::fs::write(&q, quoted.join("\n") + "\n").unwrap();
    let summary = |p: &Path| {
        let out = zupt()
            .args(["run", "--summary-json", "--input"])
            .arg(p)
            .output()
            .unwrap();
        common::success_json(&out)
    };
    assert_eq!(summary(&q), summary(&b));
}

/// A Sensor Logger sensor file of `n` rows at 100 Hz, `f(k)` giving row k's (x, y, z).
fn sensor_csv(n: usize, f: impl Fn(usize) -> [f64; 3]) -> String {
    let mut t = String::from("time,seconds_elapsed,z,y,x\n");
    for k in 0..n {
        let v = f(k);
        t += &format!(
            "{},{},{},{},{}\n",
            1_700_000_000_000_000_000u64 + k as u64 * 10_000_000,
            k as f64 * 0.01,
            v[2],
            v[1],
            v[0]
        );
    }
    t
}

/// Sensor Logger exports gone wrong: a NaN is an error naming the file, line and column (it
/// was a debug dump of the sample); rows out of time order are named (they were interpolated
/// as if sorted); a zip with two recordings is refused (the first was read in silence); a
/// member larger than any walk is refused before it is read (a 2 GiB member took 2.1 GB).
#[test]
fn sensor_logger_exports_gone_wrong() {
    let dir = temp_dir("hostile-sensorlogger");
    let still = |_| [0.0, 0.0, 9.81];
    let gyro = sensor_csv(500, |_| [0.0; 3]);
    let export = |name: &str, acc: &str| {
        let d = dir.join(name);
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("Gyroscope.csv"), &gyro).unwrap();
        std::fs::write(d.join("TotalAcceleration.csv"), acc).unwrap();
        d
    };
    let mut rows: Vec<String> = sensor_csv(500, still).lines().map(str::to_string).collect();
    let cut = rows[2].rfind(',').unwrap();
    rows[2] = format!("{},NaN", &rows[2][..cut]); // line 3's x
    let d = export("nan", &(rows.join("\n") + "\n"));
    let (ok, e) = stderr_of(&d, &[]);
    assert!(
        !ok && e.contains("TotalAcceleration.csv:3: x: `NaN` is not finite"),
        "{e}"
    );
    let mut rows: Vec<String> = sensor_csv(500, still).lines().map(str::to_string).collect();
    rows.swap(100, 101);
    let d = export("order", &(rows.join("\n") + "\n"));
    let (ok, e) = stderr_of(&d, &[]);
    assert!(
        !ok && e.contains("TotalAcceleration.csv:102") && e.contains("out of time order"),
        "{e}"
    );
    // A zip of two recordings, and one with a member too large to be a walk.
    use std::io::Write;
    let zip_of = |name: &str, members: &[(&str, &[u8])]| {
        let p = dir.join(name);
        let mut z = zip::ZipWriter::new(std::fs::File::create(&p).unwrap());
        let o = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .large_file(true);
        for (n, bytes) in members {
            z.start_file(*n, o).unwrap();
            z.write_all(bytes).unwrap();
        }
        z.finish().unwrap();
        p
    };
    let acc = sensor_csv(500, still);
    let p = zip_of(
        "two.zip",
        &[
            ("a/Gyroscope.csv", gyro.as_bytes()),
            ("a/TotalAcceleration.csv", acc.as_bytes()),
            ("b/Gyroscope.csv", gyro.as_bytes()),
            ("b/TotalAcceleration.csv", acc.as_bytes()),
        ],
    );
    let (ok, e) = stderr_of(&p, &[]);
    assert!(
        !ok && e.contains("holds two recordings (a/Gyroscope.csv and b/Gyroscope.csv)"),
        "{e}"
    );
    let p = dir.join("bomb.zip");
    {
        let mut z = zip::ZipWriter::new(std::fs::File::create(&p).unwrap());
        let o = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .large_file(true);
        z.start_file("Gyroscope.csv", o).unwrap();
        let zeros = vec![b'0'; 1 << 20];
        for _ in 0..(zupt_core::io::sensorlogger::MAX_MEMBER_BYTES >> 20) + 1 {
            z.write_all(&zeros).unwrap();
        }
        z.finish().unwrap();
    }
    let (ok, e) = stderr_of(&p, &[]);
    assert!(
        !ok && e.contains("not a phone's recording of one walk"),
        "{e}"
    );
}

/// A file of 512 MiB of NUL bytes (sparse: no disk used) is refused at its first line, under
/// a 400 MB address-space limit: the parallel scan looked for the header's end and the middle
/// line's end without a bound, and read the whole "line" into memory first (1 GB resident for
/// a 1 GB file, 6.8 s).
#[test]
fn a_file_without_line_ends_is_refused_in_bounded_memory() {
    let dir = temp_dir("hostile_nul");
    let p = dir.join("zeros.csv");
    std::fs::File::create(&p)
        .unwrap()
        .set_len(512 << 20)
        .unwrap();
    let bin = env!("CARGO_BIN_EXE_zupt");
    let out = std::process::Command::new("bash")
        .arg("-c")
        .arg(format!(
            "ulimit -v 400000; exec '{bin}' run --input '{}'",
            p.display()
        ))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("zeros.csv:1: line: longer than 1048576 bytes"),
        "{err}"
    );
    std::fs::remove_file(&p).unwrap();
}

/// A TOML of a million keys (16 MB) is refused before it is parsed, by `run --config`,
/// `montecarlo --config` and `simulate --imu`, naming the file and the bound: the parser took
/// 640 MB for it and only then named its first unknown key. A nesting past the parser's depth
/// is an error naming the file and line.
#[test]
fn huge_or_deep_configurations_are_refused_before_parsing() {
    let dir = temp_dir("hostile-toml");
    let (b, _) = walk(&dir);
    let big = dir.join("big.toml");
    let mut text = String::with_capacity(17 << 20);
    for i in 0..1_000_000 {
        text += &format!("k{i} = {i}\n");
    }
    std::fs::write(&big, &text).unwrap();
    let want = format!("{}: more than 1048576 bytes", big.display());
    let (ok, e) = stderr_of(&b, &["--config", big.to_str().unwrap()]);
    assert!(!ok && e.contains(&want), "{e}");
    for args in [
        vec!["montecarlo", "--config", big.to_str().unwrap(), "--out"],
        vec!["simulate", "--imu", big.to_str().unwrap(), "--out"],
    ] {
        let out = zupt().args(&args).arg(dir.join("out")).output().unwrap();
        let e = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && e.contains(&want), "{args:?}: {e}");
        assert!(!dir.join("out").exists(), "{args:?} wrote its output");
    }
    let deep = dir.join("deep.toml");
    std::fs::write(
        &deep,
        format!("a = {}{}\n", "[".repeat(100_000), "]".repeat(100_000)),
    )
    .unwrap();
    let (ok, e) = stderr_of(&b, &["--config", deep.to_str().unwrap()]);
    assert!(!ok && e.contains(&format!("{}:1:", deep.display())), "{e}");
}
