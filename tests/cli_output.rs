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

/// A `--plot` that names a file is refused before anything is written: an existing
/// `--output` stays as it was even with `--force`, and no new one is left behind (the
/// trajectory was moved into place, then the plot failed).
#[test]
fn a_plot_path_that_is_a_file_is_refused_first() {
    let dir = temp_dir("plot-file");
    let input = dir.join("walk.csv");
    let mut text = String::from("t_s,ax,ay,az,gx,gy,gz\n");
    for k in 0..400 {
        text += &format!("{},0,0,-9.81,0,0,0\n", k as f64 * 0.005);
    }
    std::fs::write(&input, text).unwrap();
    let plot = dir.join("plotfile.txt");
    std::fs::write(&plot, "mine").unwrap();
    let old = dir.join("y.csv");
    std::fs::write(&old, "keep").unwrap();
    let out = run(&input, &old, &["--force", "--plot", plot.to_str().unwrap()]);
    refused_with(&out, "--plot: ");
    assert_eq!(std::fs::read_to_string(&old).unwrap(), "keep");
    let new = dir.join("new.csv");
    let out = run(&input, &new, &["--plot", plot.to_str().unwrap()]);
    refused_with(&out, "not a directory");
    assert!(!new.exists());
    assert_eq!(std::fs::read_to_string(&plot).unwrap(), "mine");
}

/// `zupt tune --out` never replaces one of its recordings, even with `--force` (the training
/// walk was overwritten with TOML).
#[test]
fn tune_never_writes_over_its_input() {
    let walk = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/pyshoe-vicon-train/2017-11-22-11-48-35.csv");
    let dir = temp_dir("tune-out");
    let copy = dir.join("train.csv");
    std::fs::copy(&walk, &copy).unwrap();
    let before = std::fs::read(&copy).unwrap();
    let out = zupt()
        .args(["tune", "--train"])
        .arg(&copy)
        .arg("--out")
        .arg(&copy)
        .arg("--force")
        .output()
        .unwrap();
    refused_with(&out, "that the tuner reads");
    assert_eq!(std::fs::read(&copy).unwrap(), before);
}
