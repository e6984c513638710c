//! `zupt run --output`: it never replaces the run's own input, and an existing file is refused
//! before the input is read.

use std::path::Path;
use std::process::Output;

mod common;
use common::{temp_dir, zupt};

fn run(input: &Path, output: &Path, extra: &[&str]) -> Output {
    zupt()
        .args(["run", "--input"])
        .arg(input)
        .arg("--output")
        .arg(output)
        .args(extra)
        .output()
        .unwrap()
}

fn refused_with(out: &Output, message: &str) {
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains(message), "{err}");
}

/// The trajectory never replaces the recording it comes from, even with `--force`: a file
/// named as its own output (also by another spelling of its path), and a simulated
/// directory's `imu.csv` or `truth.csv`, are refused with the message and stay as they were.
/// A file of the directory that the run does not read may be replaced with `--force`.
#[test]
fn the_output_never_replaces_the_input() {
    let dir = temp_dir("out-in");
    let input = dir.join("walk.csv");
    let mut s = String::from("t_s,ax,ay,az,gx,gy,gz\n");
    for k in 0..300 {
        s += &format!("{},0,0,-9.81,0,0,0\n", k as f64 * 0.004);
    }
    std::fs::write(&input, &s).unwrap();
    let message = "--output names a file this run reads; write the trajectory to another file";
    refused_with(&run(&input, &input, &["--force"]), message);
    let other_spelling = dir.join(".").join("walk.csv");
    refused_with(&run(&input, &other_spelling, &["--force"]), message);
    assert_eq!(std::fs::read_to_string(&input).unwrap(), s);

    let sim = dir.join("sim");
    let made = zupt()
        .args(["simulate", "--scenario", "straight", "--strides", "2"])
        .args(["--imu", "ideal", "--rate", "100", "--out"])
        .arg(&sim)
        .output()
        .unwrap();
    common::success(&made);
    for f in ["imu.csv", "truth.csv"] {
        let before = std::fs::read(sim.join(f)).unwrap();
        refused_with(&run(&sim, &sim.join(f), &["--force"]), message);
        assert_eq!(std::fs::read(sim.join(f)).unwrap(), before, "{f}");
    }
    let own = sim.join("trajectory.csv");
    assert!(run(&sim, &own, &[]).status.success());
    let again = run(&sim, &own, &["--force"]);
    common::success(&again);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// An existing output without `--force` is refused before the input is read (a scan of a
/// long recording would come first otherwise): with an input that does not exist, the error
/// names the output.
#[test]
fn an_existing_output_is_refused_first() {
    let dir = temp_dir("out-first");
    let output = dir.join("traj.csv");
    std::fs::write(&output, "keep me\n").unwrap();
    let out = run(&dir.join("missing.csv"), &output, &[]);
    refused_with(
        &out,
        &format!("{}: exists; pass --force to overwrite it", output.display()),
    );
    assert_eq!(std::fs::read_to_string(&output).unwrap(), "keep me\n");
    std::fs::remove_dir_all(&dir).unwrap();
}
