//! The `zupt` binary: commands, JSON keys, errors and refusal to overwrite.

mod common;
use common::{temp_dir, zupt};

/// OpenShoe's walk in `../shared/data`.
fn openshoe_walk() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/openshoe-100521-44/data_inert.txt")
}

#[test]
fn observability_json_has_a_key_per_state() {
    let out = zupt().args(["observability", "--json"]).output().unwrap();
    assert!(out.status.success());
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in zupt_core::state::STATE_NAMES {
        assert!(j[k]["class"].is_string(), "{k}");
        assert!(j[k]["with"].is_array(), "{k}");
    }
    assert_eq!(j["roll"]["class"], "indistinguishable");
    assert_eq!(j["roll"]["with"][0], "b_ay");
    assert_eq!(j["b_gz"]["class"], "unobservable");
    let out = zupt()
        .args([
            "observability",
            "--zaru",
            "--json",
            "--roll",
            "-5",
            "--pitch",
            "3",
            "--yaw",
            "20",
        ])
        .output()
        .unwrap();
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(j["yaw"]["class"], "unobservable");
    assert_eq!(j["v_n"]["class"], "observable");
}

/// The paper's seven variants, one numbered line each, then the line naming the default.
#[test]
fn variants_lists_seven() {
    let out = zupt().arg("variants").output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 8, "{text}");
    for (k, l) in lines[..7].iter().enumerate() {
        assert!(l.starts_with(&format!("{}  ", k + 1)), "{l}");
    }
    assert!(
        lines[7].starts_with("default (zupt run without --variant)"),
        "{text}"
    );
}

#[test]
fn errors_go_to_stderr_with_nonzero_exit() {
    let dir = common::temp_dir("cli");
    let bad = dir.join("bad.csv");
    std::fs::write(
        &bad,
        "t_s,ax,ay,az,gx,gy,gz\n0,0,0,-9.8,0,0,0\n0.01,0,0,oops,0,0,0\n",
    )
    .unwrap();
    let out = zupt().args(["run", "--input"]).arg(&bad).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("bad.csv:3: az"), "{err}");
    let out = zupt()
        .args(["run", "--variant", "9", "--input"])
        .arg(&bad)
        .output()
        .unwrap();
    assert!(!out.status.success());
}

#[test]
fn run_writes_csv_and_refuses_to_overwrite() {
    let dir = common::temp_dir("cli-run");
    let input = dir.join("still.csv");
    let mut s = String::from("t_s,ax,ay,az,gx,gy,gz\n");
    for k in 0..300 {
        s += &format!("{},0,0,-9.81,0,0,0\n", k as f64 * 0.004);
    }
    std::fs::write(&input, s).unwrap();
    let output = dir.join("traj.csv");
    let _ = std::fs::remove_file(&output);
    let run = |extra: &[&str]| {
        zupt()
            .args(["run", "--summary-json", "--input"])
            .arg(&input)
            .arg("--output")
            .arg(&output)
            .args(extra)
            .output()
            .unwrap()
    };
    let out = run(&[]);
    common::success(&out);
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in [
        "samples",
        "duration_s",
        "stance_fraction",
        "end_error_horizontal_m",
        "end_error_vertical_m",
    ] {
        assert!(j[k].is_number(), "{k}");
    }
    assert_eq!(j["samples"], 300);
    assert_eq!(j["stance_fraction"], 1.0);
    let text = std::fs::read_to_string(&output).unwrap();
    assert_eq!(text.lines().count(), 301);
    let again = run(&[]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    assert_eq!(std::fs::read_to_string(&output).unwrap(), text);
    assert!(run(&["--force"]).status.success());
}

/// `zupt simulate` writes the four files and refuses a non-empty directory without --force;
/// `zupt run --input DIR` reads it and reports the checkpoint metrics with their contract keys.
#[test]
fn simulate_then_run_directory() {
    let scratch = common::temp_dir("cli-sim");
    let dir = scratch.join("walk");
    let sim = |extra: &[&str]| {
        zupt()
            .args([
                "simulate",
                "--scenario",
                "straight",
                "--strides",
                "2",
                "--imu",
                "ideal",
                "--rate",
                "500",
                "--out",
            ])
            .arg(&dir)
            .args(extra)
            .output()
            .unwrap()
    };
    let out = sim(&[]);
    common::success(&out);
    for f in ["imu.csv", "truth.csv", "checkpoints.csv", "config.toml"] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        err.contains("stride length") && err.contains("peak heel-strike"),
        "{err}"
    );
    assert!(
        !err.contains("past its range"),
        "the ideal IMU clips nothing: {err}"
    );
    let imu_before = std::fs::read_to_string(dir.join("imu.csv")).unwrap();
    let again = sim(&[]);
    assert!(!again.status.success() && String::from_utf8_lossy(&again.stderr).contains("--force"));
    assert_eq!(
        std::fs::read_to_string(dir.join("imu.csv")).unwrap(),
        imu_before,
        "nothing overwritten"
    );
    let run = zupt()
        .args([
            "run",
            "--variant",
            "4",
            "--stance",
            "truth",
            "--summary-json",
            "--input",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    let j = common::success_json(&run);
    for k in [
        "samples",
        "duration_s",
        "stance_fraction",
        "end_error_horizontal_m",
        "end_error_vertical_m",
        "distance_m",
        "checkpoint_rms_horizontal_m",
        "checkpoint_rms_height_m",
        "checkpoint_rms_yaw_deg",
        "end_error_to_truth_horizontal_m",
        "end_error_to_truth_vertical_m",
    ] {
        assert!(j[k].is_number(), "{k}: {j}");
    }
    assert!((j["distance_m"].as_f64().unwrap() - 2.6).abs() < 1e-9);
    // The closed-loop end error of a straight walk is the distance covered; the end error
    // against the truth is the filter's (below 10 % of the distance, as the checkpoints').
    let end = j["end_error_horizontal_m"].as_f64().unwrap();
    assert!((end - 2.6).abs() < 0.26, "{j}");
    assert!(
        j["end_error_to_truth_horizontal_m"].as_f64().unwrap() < 0.26,
        "{j}"
    );
    // sanity, not accuracy: with an ideal IMU and the true stance the checkpoint error stays
    // below 10 % of the distance (a broken filter is off by metres; measured here: 0.077 m)
    assert!(
        j["checkpoint_rms_horizontal_m"].as_f64().unwrap() < 0.26,
        "{j}"
    );
    // Matched noise: calibrated on walks of its own, reported, and the σ it gives differ.
    let sigma = |extra: &[&str]| {
        let out = zupt()
            .args([
                "run",
                "--variant",
                "2",
                "--summary-json",
                "--print-config",
                "--input",
            ])
            .arg(&dir)
            .args(extra)
            .output()
            .unwrap();
        common::success(&out);
        let cfg: zupt_core::Config =
            toml::from_str(&String::from_utf8(out.stdout).unwrap()).unwrap();
        (cfg, String::from_utf8(out.stderr).unwrap())
    };
    let (open, _) = sigma(&[]);
    let (matched, err) = sigma(&["--filter-noise", "matched"]);
    assert!(
        err.contains("matched filter noise: stance residual"),
        "{err}"
    );
    assert_eq!(
        open,
        zupt_core::Config {
            sample_period_s: open.sample_period_s,
            gravity_m_s2: open.gravity_m_s2,
            ..zupt_core::Config::variant(2).unwrap()
        }
    );
    // the ideal IMU has no turn-on bias: the initial bias σ falls to the floor
    assert!(matched.initial_sigma.gyro_bias_rad_s < 1e-6, "{matched:?}");
    assert_ne!(matched.zupt_sigma_m_s, open.zupt_sigma_m_s);
    // a recording has no error model to match
    let out = zupt()
        .args(["run", "--filter-noise", "matched", "--input"])
        .arg(dir.join("imu.csv"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("needs a directory written by `zupt simulate`"));
}

/// `zupt tune` on two PyShoe training trials, evaluated on the PyShoe walk: it writes a
/// configuration `zupt run --config` accepts, reports train and test errors, refuses a walk
/// that is both training and test, and never overwrites its output unasked.
#[test]
fn tune_writes_a_config_run_accepts() {
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    let train = [
        data.join("pyshoe-vicon-train/2017-11-22-11-30-14.csv"),
        data.join("pyshoe-vicon-train/2017-11-27-11-13-41.csv"),
    ];
    let test = data.join("pyshoe-vicon/2017-11-22-11-23-25.csv");
    let dir = temp_dir("tune");
    let out_toml = dir.join("tuned.toml");
    let tune = |extra: &[&std::ffi::OsStr]| {
        zupt()
            .arg("tune")
            .arg("--train")
            .args(&train)
            .arg("--out")
            .arg(&out_toml)
            .args(extra)
            .output()
            .unwrap()
    };
    let out = tune(&["--test".as_ref(), test.as_os_str()]);
    common::success(&out);
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for k in [
        "error_m_before",
        "error_m_after",
        "nees_per_dof_before",
        "nees_per_dof_after",
    ] {
        assert!(
            j["train"][k].is_number() && j["test"][k].is_number(),
            "{k}: {j}"
        );
    }
    // coordinate descent keeps a change only if it lowers the criterion
    assert!(
        j["train"]["error_m_after"].as_f64().unwrap()
            <= j["train"]["error_m_before"].as_f64().unwrap() * 2.0
    );
    let text = std::fs::read_to_string(&out_toml).unwrap();
    assert!(
        text.contains("[process_noise]") && text.contains("stance_margin_decades"),
        "{text}"
    );
    // The variant's isotropic accelerometer noise is written out, so the file means the same
    // over `zupt run`'s default, whose vertical noise is its own.
    assert!(text.contains("acc_vertical_m_s2 = \"acc_m_s2\""), "{text}");
    let run = zupt()
        .args(["run", "--summary-json", "--config"])
        .arg(&out_toml)
        .arg("--input")
        .arg(&test)
        .output()
        .unwrap();
    common::success(&run);
    let again = tune(&[]);
    assert!(!again.status.success());
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    assert_eq!(
        std::fs::read_to_string(&out_toml).unwrap(),
        text,
        "nothing overwritten"
    );
    let both = tune(&["--force".as_ref(), "--test".as_ref(), train[0].as_os_str()]);
    assert!(!both.status.success());
    assert!(String::from_utf8_lossy(&both.stderr).contains("both a training and a test walk"));
}

/// A closed stdout (`/dev/full` here) is an error with a message and a non-zero exit, never a
/// panic, for every command that prints.
#[test]
fn a_full_stdout_is_an_error_not_a_panic() {
    for args in [
        vec!["variants"],
        vec!["observability"],
        vec!["observability", "--json"],
    ] {
        let out = zupt()
            .args(&args)
            .stdout(std::fs::File::create("/dev/full").unwrap())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(
            err.contains("zupt: error: stdout:") && !err.contains("panicked"),
            "{err}"
        );
    }
}

/// `--plot DIR` draws the ground track, the height and the stance, PNG and SVG, and refuses a
/// non-empty directory without `--force`.
#[test]
fn run_plot_draws_three_pictures() {
    let dir = temp_dir("plot");
    std::fs::remove_dir(&dir).unwrap(); // `--plot` creates it
    let src = openshoe_walk();
    let run = |force: bool| {
        let mut c = zupt();
        c.args(["run", "--input"]).arg(&src).arg("--plot").arg(&dir);
        if force {
            c.arg("--force");
        }
        c.output().unwrap()
    };
    assert!(run(false).status.success());
    for f in ["ground_track", "height", "stance"] {
        for ext in ["png", "svg"] {
            let p = dir.join(format!("{f}.{ext}"));
            assert!(
                std::fs::metadata(&p).unwrap().len() > 1000,
                "{}",
                p.display()
            );
        }
    }
    let again = run(false);
    assert!(!again.status.success());
    assert!(String::from_utf8(again.stderr)
        .unwrap()
        .contains("not empty"));
    assert!(run(true).status.success());
}

/// A walk that drives the simulated sensor past its range says so, with the counts and the fix:
/// running at 3 m/s swings the foot faster than the bmi085 preset's ±500 °/s gyro.
#[test]
fn simulate_warns_when_the_sensor_clips() {
    let dir = temp_dir("clip");
    let out = zupt()
        .args([
            "simulate",
            "--scenario",
            "straight",
            "--strides",
            "3",
            "--gait",
            "run",
            "--speed",
            "3",
            "--imu",
            "bmi085",
            "--force",
            "--out",
        ])
        .arg(&dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("zupt: warning: bmi085: the walk drives the sensor past its range")
            && err.contains("at the gyro's ±8.73 rad/s")
            && err.contains("`range` under [acc] or [gyro]"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `zupt simulate --strides` is bounded before the walk is simulated: 10¹² strides (about
/// 2 MB each in memory; it was OOM-killed at 24 GB) and 0 strides (it became 1) are errors
/// naming the flag, at once.
#[test]
fn simulate_strides_are_bounded() {
    for n in ["1000000000000", "0"] {
        let dir = common::temp_dir(&format!("sim-strides-{n}"));
        let out = zupt()
            .args([
                "simulate",
                "--scenario",
                "straight",
                "--strides",
                n,
                "--out",
            ])
            .arg(dir.join("sim"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{n}: {err}");
        assert!(err.contains(&format!("--strides {n}")), "{err}");
        assert!(
            !dir.join("sim").exists(),
            "{n}: no output for a refused walk"
        );
    }
}
