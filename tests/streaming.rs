//! `zupt run` streams its input and its trajectory: what the released binary writes is the
//! library navigator's output bit for bit, from a file or from standard input, and a run that
//! fails leaves no file behind and replaces none.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use zupt::engine::Estimator;
use zupt_core::io::{self, Format};

mod common;
use common::{temp_dir, zupt};

/// OpenShoe's walk (12,239 samples: more than one batch of the pipeline) as a plain CSV in SI
/// units, every value written in a form that reads back to the same bits.
fn walk_csv(dir: &Path) -> PathBuf {
    let walk = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/openshoe-100521-44/data_inert.txt");
    let rec = io::read(&walk, Format::Openshoe).unwrap();
    let mut text = String::from("t_s,ax,ay,az,gx,gy,gz\n");
    for s in &rec.samples {
        let (f, w) = (s.acc_m_s2, s.gyro_rad_s);
        text += &format!(
            "{},{},{},{},{},{},{}\n",
            s.t_s, f.x, f.y, f.z, w.x, w.y, w.z
        );
    }
    let p = dir.join("walk.csv");
    std::fs::write(&p, text).unwrap();
    p
}

fn run_ok(cmd: &mut Command) -> Vec<u8> {
    let out = cmd.output().unwrap();
    common::success(&out);
    out.stdout
}

/// The trajectory file of the streaming, threaded run is the library's `navigator::run` over
/// the same record, every column of every row to the bit (the formatter is shortest
/// round-trip), and standard input gives the same bytes and the same summary as the file.
#[test]
fn streamed_trajectory_is_the_navigator_bit_for_bit() {
    let dir = temp_dir("stream");
    let csv = walk_csv(&dir);
    for variant in [1u8, 4] {
        let from_file = dir.join(format!("file{variant}.csv"));
        let j1 = run_ok(
            zupt()
                .args(["run", "--summary-json", "--variant", &variant.to_string()])
                .arg("--input")
                .arg(&csv)
                .arg("--output")
                .arg(&from_file),
        );
        let rec = io::read(&csv, Format::Csv).unwrap();
        let cfg = Estimator::variant(Some(variant))
            .config(&csv, Format::Csv, rec.mean_dt_s(), None)
            .unwrap();
        let want = zupt_core::navigator::run(&cfg, &rec.samples, None).unwrap();
        let text = std::fs::read_to_string(&from_file).unwrap();
        let rows: Vec<Vec<f64>> = text
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
            .collect();
        assert_eq!(rows.len(), want.len());
        for (r, o) in rows.iter().zip(&want) {
            let s = &o.state;
            let mut expect = vec![o.t_s];
            for v in [
                s.pos_m,
                s.vel_m_s,
                o.euler_rad,
                s.bias_acc_m_s2,
                s.bias_gyro_rad_s,
            ] {
                expect.extend([v.x, v.y, v.z]);
            }
            expect.push(f64::from(u8::from(o.stance)));
            expect.extend([o.pos_std_m.x, o.pos_std_m.y, o.pos_std_m.z, o.yaw_std_rad]);
            assert_eq!(r.len(), expect.len());
            for (x, y) in r.iter().zip(&expect) {
                assert_eq!(x.to_bits(), y.to_bits(), "t = {}", o.t_s);
            }
        }
        let from_stdin = dir.join(format!("stdin{variant}.csv"));
        let j2 = run_ok(
            zupt()
                .args(["run", "--summary-json", "--variant", &variant.to_string()])
                .args(["--input", "-", "--output"])
                .arg(&from_stdin)
                .stdin(Stdio::from(std::fs::File::open(&csv).unwrap())),
        );
        assert_eq!(std::fs::read(&from_stdin).unwrap(), text.as_bytes());
        assert_eq!(j1, j2);
    }
}

/// An input that fails late (a spike in its last row, after many rows were written) is an
/// error naming the line; the output path stays absent, an existing file under `--force` keeps
/// its bytes, and no temporary file is left in the directory.
#[test]
fn a_failed_run_leaves_no_file_and_replaces_none() {
    let dir = temp_dir("stream-fail");
    let csv = walk_csv(&dir);
    let mut text = std::fs::read_to_string(&csv).unwrap();
    let lines = text.lines().count();
    let t_last: f64 = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    text += &format!("{},0,0,2000,0,0,0\n", t_last + 0.004);
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, text).unwrap();
    let out_path = dir.join("traj.csv");
    let out = zupt()
        .args(["run", "--input"])
        .arg(&bad)
        .arg("--output")
        .arg(&out_path)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains(&format!(
            "bad.csv:{}: ax..az: implausible sample",
            lines + 1
        )),
        "{err}"
    );
    assert!(!out_path.exists());
    std::fs::write(&out_path, "keep me\n").unwrap();
    let out = zupt()
        .args(["run", "--force", "--input"])
        .arg(&bad)
        .arg("--output")
        .arg(&out_path)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert_eq!(std::fs::read_to_string(&out_path).unwrap(), "keep me\n");
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.contains("partial")), "{names:?}");
}

/// A FIFO (and so process substitution) is read once and gives the file's trajectory: the
/// format is recognised from what was read, never by opening the input a second time.
#[test]
fn a_fifo_is_read_once() {
    let dir = temp_dir("stream-fifo");
    let csv = walk_csv(&dir);
    let fifo = dir.join("walk.fifo");
    let st = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(st.success());
    let (src, dst) = (csv.clone(), fifo.clone());
    let writer = std::thread::spawn(move || {
        let bytes = std::fs::read(src).unwrap();
        std::fs::write(dst, bytes).unwrap();
    });
    let from_fifo = dir.join("fifo.csv");
    run_ok(
        zupt()
            .args(["run", "--input"])
            .arg(&fifo)
            .arg("--output")
            .arg(&from_fifo),
    );
    writer.join().unwrap();
    let from_file = dir.join("file.csv");
    run_ok(
        zupt()
            .args(["run", "--input"])
            .arg(&csv)
            .arg("--output")
            .arg(&from_file),
    );
    assert_eq!(
        std::fs::read(&from_fifo).unwrap(),
        std::fs::read(&from_file).unwrap()
    );
}

/// Pass 1 of a large file reads its two halves on two threads: on clean files and on each kind
/// of bad line, anywhere and at the cut, the decisions and notes, or the first error in file
/// order with its line, are those of the one-thread scan.
#[test]
fn pass_one_in_two_halves_is_the_one_thread_scan() {
    use zupt::pipeline::{Prepared, Source};
    let dir = temp_dir("halves");
    let spec = zupt_core::input::InputSpec::default();
    // Fixed-width rows, so that a row can be changed in place and the cut found from the size.
    let row = |k: usize, t: f64| {
        format!(
            "{t:010.4},{:+.5},{:+.5},{:+.5},{:+.5},{:+.5},{:+.5}\n",
            0.01 * (k as f64 * 0.1).sin(),
            0.02,
            -0.99,
            0.3 * (k as f64 * 0.07).sin(),
            -0.001,
            0.002
        )
    };
    let header = "t_s,ax,ay,az,gx,gy,gz\n";
    // Each half longer than the at-rest start that the first half reads in full.
    let n = 2 * zupt_core::input::REST_CAP + 4000;
    let clean: Vec<String> = (0..n).map(|k| row(k, k as f64 * 0.004)).collect();
    // The row that starts at the cut (the first line starting after the middle byte).
    let body: String = clean.concat();
    let size = header.len() + body.len();
    let row_len = clean[0].len();
    let at_cut = (size / 2 - header.len()) / row_len + 1;
    let mut cases: Vec<(&str, Vec<String>, &str)> = Vec::new();
    let with = |edits: &[(usize, &str)]| {
        let mut rows = clean.clone();
        for (k, r) in edits {
            rows[*k] = r.to_string();
        }
        rows
    };
    cases.push(("clean", clean.clone(), ""));
    let back = row(at_cut, (at_cut as f64 - 2.0) * 0.004);
    cases.push(("backwards at the cut", with(&[(at_cut, &back)]), ""));
    let late = n - 1000;
    let back_late = row(late, (late - 10) as f64 * 0.004);
    cases.push((
        "backwards at the cut, a bad value later",
        with(&[(at_cut, &back), (n - 500, "0015.0000,x,0,0,0,0,0\n")]),
        "",
    ));
    cases.push((
        "backwards in the second half",
        with(&[(3000, &back_late)]),
        "",
    ));
    cases.push((
        "bad value in both halves",
        with(&[
            (700, "0002.8000,1,2,zz,0,0,0\n"),
            (3100, "0012.4000,1,2,3,y,0,0\n"),
        ]),
        "",
    ));
    cases.push((
        "short line just before the cut",
        with(&[(at_cut - 1, "0001.0000,1,2\n")]),
        "",
    ));
    cases.push((
        "short line in the second half",
        with(&[(3333, "1,2\n")]),
        "",
    ));
    cases.push((
        "blank lines, then a bad line in the second half",
        with(&[
            (2500, "\n"),
            (2501, "   \n"),
            (3700, "0014.8000,1,2,3,4,5,nan\n"),
        ]),
        "",
    ));
    let mut truncated = clean.clone();
    truncated.push("9999.0000,0.1,0.2".into());
    cases.push(("truncated last line", truncated, ""));
    let crlf: Vec<String> = clean.iter().map(|r| r.replace('\n', "\r\n")).collect();
    cases.push(("CRLF line ends", crlf, "\r\n"));
    for (name, rows, eol) in cases {
        let p = dir.join("f.csv");
        let head = if eol.is_empty() {
            header.to_string()
        } else {
            header.replace('\n', eol)
        };
        std::fs::write(&p, head + &rows.concat()).unwrap();
        let scan = |min: u64| {
            Prepared::csv_with(Source::new(&p).unwrap(), Format::Csv, &spec, min)
                .map(|x| (x.n, x.mean_dt_s.map(f64::to_bits), x.notes, x.warnings))
                .map_err(|e| e.to_string())
        };
        let (one, two) = (scan(u64::MAX), scan(0));
        assert_eq!(one, two, "{name}");
        if name == "clean" {
            assert_eq!(one.as_ref().unwrap().0, n);
        }
        if name.starts_with("backwards at the cut") {
            let e = one.as_ref().unwrap_err();
            assert!(e.contains(&format!(":{}:", at_cut + 2)), "{name}: {e}");
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
