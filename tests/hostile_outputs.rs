//! Outputs under hostile conditions: a signal in the middle of a run leaves no partial file,
//! and two commands writing into one directory at once: the second is refused.

mod common;
use common::{temp_dir, zupt};
use std::time::{Duration, Instant};

/// A plain CSV of the OpenShoe walk repeated `times` times (250 Hz, SI).
fn long_walk(dir: &std::path::Path, times: usize) -> std::path::PathBuf {
    let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/openshoe-100521-44/data_inert.txt");
    let rec = zupt_core::io::read(&p, zupt_core::io::Format::Openshoe).unwrap();
    let mut t = String::from("t_s,ax,ay,az,gx,gy,gz\n");
    let n = rec.samples.len();
    for r in 0..times {
        for (k, x) in rec.samples.iter().enumerate() {
            let (f, w) = (x.acc_m_s2, x.gyro_rad_s);
            let ts = (r * n + k) as f64 * 0.004;
            t += &format!("{ts},{},{},{},{},{},{}\n", f.x, f.y, f.z, w.x, w.y, w.z);
        }
    }
    let out = dir.join("long.csv");
    std::fs::write(&out, t).unwrap();
    out
}

fn partials(dir: &std::path::Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial-"))
        .collect()
}

/// SIGTERM, SIGINT or SIGHUP while `zupt run --output` writes: the hidden partial file is
/// removed, an existing output is left as it was, and the exit status says interrupted.
#[test]
fn a_signal_removes_the_partial_output() {
    let dir = temp_dir("signals");
    let input = long_walk(&dir, 30);
    for sig in ["TERM", "INT", "HUP"] {
        let out = dir.join(format!("track-{sig}.csv"));
        std::fs::write(&out, "mine\n").unwrap();
        let mut child = zupt()
            .args(["run", "--smooth", "--force", "--input"])
            .arg(&input)
            .arg("--output")
            .arg(&out)
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let t0 = Instant::now();
        while partials(&dir).is_empty() && t0.elapsed() < Duration::from_secs(30) {
            std::thread::sleep(Duration::from_millis(5));
        }
        assert!(!partials(&dir).is_empty(), "no partial file appeared");
        let st = std::process::Command::new("kill")
            .arg(format!("-{sig}"))
            .arg(child.id().to_string())
            .status()
            .unwrap();
        assert!(st.success());
        let status = child.wait().unwrap();
        // Killed before the handler ran (a very fast machine) or by it: never a success.
        assert!(!status.success(), "SIG{sig}: {status:?}");
        assert_eq!(status.code(), Some(130), "SIG{sig}: {status:?}");
        assert!(partials(&dir).is_empty(), "SIG{sig}: {:?}", partials(&dir));
        assert_eq!(std::fs::read_to_string(&out).unwrap(), "mine\n");
    }
}

/// A directory another zupt command is writing into (its lock held) is refused, whatever
/// `--force` says; once the lock is released the command runs, and the lock file left
/// behind does not make the directory "not empty".
#[test]
fn a_directory_being_written_is_refused() {
    let scratch = temp_dir("locked");
    let dir = scratch.join("sim");
    std::fs::create_dir_all(&dir).unwrap();
    let lock = std::fs::File::create(dir.join(".zupt.lock")).unwrap();
    lock.lock().unwrap();
    for cmd in [
        &[
            "simulate",
            "--scenario",
            "straight",
            "--strides",
            "2",
            "--force",
        ][..],
        &[
            "montecarlo",
            "--trials",
            "1",
            "--variants",
            "1",
            "--scenario",
            "straight",
            "--force",
        ][..],
    ] {
        let out = zupt().args(cmd).arg("--out").arg(&dir).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            !out.status.success() && err.contains("another zupt command is writing"),
            "{cmd:?}: {err}"
        );
    }
    lock.unlock().unwrap();
    drop(lock);
    // Only the lock file there: not "not empty" without --force.
    let out = zupt()
        .args([
            "simulate",
            "--scenario",
            "straight",
            "--strides",
            "2",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    common::success(&out);
    assert!(dir.join("imu.csv").exists());
}

/// `--output` into a directory that does not exist names the directory, not the hidden
/// partial file.
#[test]
fn a_missing_output_directory_is_named() {
    let dir = temp_dir("missing-out");
    let input = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/pyshoe-vicon/2017-11-22-11-23-25.csv");
    let out = zupt()
        .args(["run", "--input"])
        .arg(&input)
        .arg("--output")
        .arg(dir.join("no/such/t.csv"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success()
            && err.contains("does not exist: create it first")
            && !err.contains(".partial"),
        "{err}"
    );
}

/// `--force` replaces only an earlier output of the same command (its marker file, or for an
/// older output its files): a directory of the user's own files is refused even with
/// `--force`, for `simulate`, `montecarlo` and `--plot`, and every file in it is kept.
#[test]
fn force_replaces_only_the_same_commands_output() {
    let dir = temp_dir("force_kind");
    let mine = dir.join("mine");
    std::fs::create_dir_all(&mine).unwrap();
    std::fs::write(mine.join("notes.txt"), "precious").unwrap();
    let sim = |out: &std::path::Path| {
        zupt()
            .args(["simulate", "--scenario", "straight", "--strides", "1"])
            .args(["--imu", "ideal", "--force", "--out"])
            .arg(out)
            .output()
            .unwrap()
    };
    let o = sim(&mine);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("holds files that zupt simulate did not write (such as notes.txt; no .zupt-simulate marker)"),
        "{err}"
    );
    let o = zupt()
        .args(["montecarlo", "--trials", "1", "--force", "--out"])
        .arg(&mine)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("zupt montecarlo did not write"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // A simulated walk is its own output: --force replaces it, and --plot refuses it.
    let walk = dir.join("walk");
    let _ = std::fs::remove_dir_all(&walk);
    common::success(&sim(&walk));
    assert!(walk.join(".zupt-simulate").is_file());
    common::success(&sim(&walk));
    let o = zupt()
        .args(["run", "--input"])
        .arg(walk.join("imu.csv"))
        .args(["--force", "--plot"])
        .arg(&mine)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("--plot did not write"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(mine.join("notes.txt")).unwrap(),
        "precious"
    );
    assert_eq!(
        std::fs::read_dir(&mine).unwrap().count(),
        1,
        "nothing added"
    );
    assert!(partials(&walk).is_empty());
}
