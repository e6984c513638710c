//! The estimator on the real recordings in `../shared/data`, against OpenShoe's and PyShoe's own results.
//!
//! Reference figures: OpenShoe's own MATLAB code under GNU Octave 7.3 with its defaults ends
//! 0.0449 m horizontally and 0.678 m vertically from the start with 9 states, and 0.309 m and
//! 0.854 m with biases and its bias-zeroing quirk; 26.1 % of samples are stance. PyShoe's
//! published SHOE ARMSE on its walk 2017-11-22-11-23-25 is 0.027 m.

mod common;

use std::path::{Path, PathBuf};

use zupt::engine::{self, Estimator, Input, Plan};
use zupt_core::io::{self, Format};

fn data(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data")
        .join(rel)
}

fn args(input: PathBuf, variant: u8, stance: Option<&str>, quirk: bool) -> Plan {
    Plan {
        estimator: Estimator {
            variant: Some(variant),
            detector: stance.map(|s| s.parse().unwrap()),
            openshoe_bias_zeroing: quirk,
            ..Estimator::default()
        },
        ..Plan::new(Input::classify(&input, None))
    }
}

/// The summary of the engine behind `zupt run --summary-json`.
fn summarize(p: &Plan) -> serde_json::Value {
    engine::execute(p).unwrap().summary.to_json()
}

fn openshoe() -> PathBuf {
    data("openshoe-100521-44/data_inert.txt")
}

#[test]
fn openshoe_variant1_reproduces_openshoe_9_states() {
    let s = summarize(&args(openshoe(), 1, Some("shoe"), false));
    let (h, v) = (
        s["end_error_horizontal_m"].as_f64().unwrap(),
        s["end_error_vertical_m"].as_f64().unwrap(),
    );
    assert!((h - 0.0449).abs() <= 0.005, "horizontal {h}");
    assert!((v - 0.678).abs() <= 0.02, "vertical {v}");
    assert_eq!(s["samples"], 12239);
    let sf = s["stance_fraction"].as_f64().unwrap();
    assert!((sf - 0.261).abs() < 0.001, "stance fraction {sf}");
}

#[test]
fn openshoe_variant2_with_quirk_reproduces_openshoe_15_states() {
    let s = summarize(&args(openshoe(), 2, Some("shoe"), true));
    let (h, v) = (
        s["end_error_horizontal_m"].as_f64().unwrap(),
        s["end_error_vertical_m"].as_f64().unwrap(),
    );
    assert!((h - 0.309).abs() <= 0.005, "horizontal {h}");
    assert!((v - 0.854).abs() <= 0.02, "vertical {v}");
}

/// Without the quirk, variant 2 is a finding, not a target; this pins what we measured
/// (0.433 m, 0.738 m) so that a change to it is seen.
#[test]
fn openshoe_variant2_without_quirk_is_worse_than_variant1() {
    let s1 = summarize(&args(openshoe(), 1, Some("shoe"), false));
    let s2 = summarize(&args(openshoe(), 2, Some("shoe"), false));
    let h2 = s2["end_error_horizontal_m"].as_f64().unwrap();
    assert!(h2 > s1["end_error_horizontal_m"].as_f64().unwrap());
    assert!((h2 - 0.433).abs() < 0.005, "{h2}");
}

#[test]
fn pyshoe_variant1_armse_within_10_percent() {
    let s = summarize(&args(
        data("pyshoe-vicon/2017-11-22-11-23-25.csv"),
        1,
        Some("file"),
        false,
    ));
    let a = s["armse_2d_m"].as_f64().unwrap();
    assert!((a - 0.027).abs() <= 0.0027, "ARMSE {a}");
    assert_eq!(
        io::sniff(&data("pyshoe-vicon/2017-11-22-11-23-25.csv")).unwrap(),
        Format::Pyshoe
    );
}

/// Whether the filter's σ can be trusted on the PyShoe walk with its labels: variant 1's
/// horizontal NEES against the Vicon truth is 1.70 (2 for an honest σ) with 93 % of the
/// samples inside the 95 % ellipse. Pinned as measured, so that a change to the filter's
/// covariance on real data is seen; the training trials are overconfident
/// (docs/RESULTS.md).
#[test]
fn pyshoe_variant1_sigma_against_the_truth() {
    let s = summarize(&args(
        data("pyshoe-vicon/2017-11-22-11-23-25.csv"),
        1,
        Some("file"),
        false,
    ));
    let c = &s["truth_consistency"];
    let nees = c["horizontal_nees_mean"].as_f64().unwrap();
    let inside = c["inside_95_percent"].as_f64().unwrap();
    assert!((nees - 1.696).abs() < 0.01, "{c}");
    assert!((inside - 0.930).abs() < 0.005, "{c}");
    assert!(c["median_error_over_sigma"].as_f64().unwrap() > 0.0);
}

/// The guards of the summary on a real walk: OpenShoe's walk has a stance phase every stride
/// (about 1 s apart), so with the default detector no gap comes near the 5 s limit.
#[test]
fn openshoe_default_detector_counts_stances_without_warnings() {
    let s = summarize(&args(openshoe(), 4, None, false));
    assert_eq!(s["detector"], "adaptive");
    let n = s["stance_count"].as_u64().unwrap();
    let gap = s["longest_stance_gap_s"].as_f64().unwrap();
    assert!((40..=80).contains(&n), "stance phases {n}");
    assert!(gap > 0.3 && gap < 3.0, "longest gap {gap} s");
    assert_eq!(s["warnings"], serde_json::json!([]));
}

/// With the fixed threshold far too strict, stance vanishes and the summary says so: a gap
/// warning with its time span.
#[test]
fn a_detector_that_finds_no_stance_is_reported() {
    let mut a = args(openshoe(), 1, Some("shoe"), false);
    a.estimator.threshold = Some(1e-3);
    let s = summarize(&a);
    assert_eq!(s["stance_count"], 0);
    let w = s["warnings"].as_array().unwrap();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(w[0]
        .as_str()
        .unwrap()
        .contains("stance on 0 % of the samples"));
    assert!(w[1]
        .as_str()
        .unwrap()
        .contains("no stance detected from t ="));
    assert_eq!(s["checks"]["stance_count"], 0);
}

/// The smoother on the PyShoe walk with its labels, variant 1: a smaller ARMSE than the forward
/// filter's (0.024 against 0.025 m). (Variant 4's smoothed ARMSE on this walk is larger than its
/// forward one, 0.044 against 0.036 m: a finding reported in docs/RESULTS.md, not asserted.)
#[test]
fn pyshoe_smoothed_armse_beats_forward() {
    let p = data("pyshoe-vicon/2017-11-22-11-23-25.csv");
    let fwd = summarize(&args(p.clone(), 1, Some("file"), false))["armse_2d_m"]
        .as_f64()
        .unwrap();
    let mut a = args(p, 1, Some("file"), false);
    a.estimator.smooth = true;
    let sm = summarize(&a)["armse_2d_m"].as_f64().unwrap();
    assert!(sm < fwd, "smoothed {sm} forward {fwd}");
}

/// The PyShoe walk cut at the first swing after 5 s (|ω| > 4 rad/s), as a record that starts
/// mid-walk: `zupt run` finds its stances (the whole walk has 41 %; the adaptive detector's
/// history, capped as for a stand, used to hold it at 100 %), aligns on its first quiet window
/// after the cut and holds the samples before it, and tracks the rest about as well as the
/// whole walk (ARMSE 0.051 m with the default estimate, against the whole walk's 0.028 m; 1.215 m
/// before, aligned on the swing). The streaming binary and the whole-record library path agree.
#[test]
fn a_walk_cut_mid_swing_is_aligned_on_its_first_quiet_window() {
    let whole = std::fs::read_to_string(data("pyshoe-vicon/2017-11-22-11-23-25.csv")).unwrap();
    let lines: Vec<&str> = whole.lines().collect();
    let t = |l: &str| l.split(',').next().unwrap().parse::<f64>().unwrap();
    let t0 = t(lines[1]);
    let cut = (1..lines.len())
        .find(|&k| {
            let v: Vec<f64> = lines[k].split(',').map(|x| x.parse().unwrap()).collect();
            t(lines[k]) - t0 >= 5.0 && (v[4] * v[4] + v[5] * v[5] + v[6] * v[6]).sqrt() > 4.0
        })
        .unwrap();
    let dir = common::temp_dir("cut-mid-swing");
    let path = dir.join("cut.csv");
    let mut text = lines[0].to_string() + "\n";
    for l in &lines[cut..] {
        text += l;
        text.push('\n');
    }
    std::fs::write(&path, text).unwrap();
    let out = common::zupt()
        .args(["run", "--input"])
        .arg(&path)
        .arg("--summary-json")
        .output()
        .unwrap();
    let s = common::success_json(&out);
    let held = s["checks"]["held_samples"].as_u64().unwrap();
    let at = s["checks"]["aligned_at_s"].as_f64().unwrap();
    assert!(held > 0 && at > t(lines[cut]), "{}", s["checks"]);
    let stance = s["stance_fraction"].as_f64().unwrap();
    assert!((0.2..=0.6).contains(&stance), "stance fraction {stance}");
    let armse = s["armse_2d_m"].as_f64().unwrap();
    assert!(armse < 0.1, "ARMSE {armse} m");
    assert!(
        s["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().starts_with("the record starts moving")),
        "{}",
        s["warnings"]
    );
    // The default estimate (no --variant) on both paths.
    let lib = summarize(&Plan::new(Input::Path(path)));
    assert_eq!(lib["checks"]["held_samples"], s["checks"]["held_samples"]);
    assert_eq!(lib["armse_2d_m"], s["armse_2d_m"]);
}

/// A file in PyShoe's layout at another rate than PyShoe's 200 Hz keeps its own time base:
/// the PyShoe walk averaged over pairs of samples (100 Hz, as a sensor's decimation does) has
/// the 200 Hz walk's ARMSE within 25 % (1.14 against 1.17 times the published SHOE's), where
/// PyShoe's 5 ms period would halve every distance.
#[test]
fn a_pyshoe_layout_at_another_rate_keeps_its_time_base() {
    let src = data("pyshoe-vicon/2017-11-22-11-23-25.csv");
    let text = std::fs::read_to_string(&src).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    // The label column is 0/1 per sample and has no mean; the detector's own stance is used.
    let keep = head.len() - 1;
    assert_eq!(head[keep], "zv_shoe_opt");
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            l.split(',')
                .take(keep)
                .map(|v| v.parse().unwrap())
                .collect()
        })
        .collect();
    let mut out = head[..keep].join(",") + "\n";
    for pair in rows.chunks_exact(2) {
        let mean: Vec<String> = (0..keep)
            .map(|c| format!("{}", (pair[0][c] + pair[1][c]) / 2.0))
            .collect();
        out += &(mean.join(",") + "\n");
    }
    let dir = common::temp_dir("pyshoe-100hz");
    let p = dir.join("walk-100hz.csv");
    std::fs::write(&p, out).unwrap();
    assert_eq!(io::sniff(&p).unwrap(), Format::Pyshoe);
    let full = summarize(&Plan::new(Input::classify(&src, None)));
    let half = summarize(&Plan::new(Input::classify(&p, None)));
    let rate = half["checks"]["rate_hz"].as_f64().unwrap();
    assert!((rate - 100.0).abs() < 0.1, "rate {rate}");
    let (a, b) = (
        full["armse_2d_m"].as_f64().unwrap(),
        half["armse_2d_m"].as_f64().unwrap(),
    );
    assert!(
        (b / a - 1.0).abs() < 0.25,
        "ARMSE {b} m at 100 Hz against {a} m at 200 Hz"
    );
    assert!(half["warnings"].as_array().unwrap().is_empty(), "{half}");
}
