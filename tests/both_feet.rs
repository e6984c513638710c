//! `zupt run --input LEFT --input RIGHT`: both feet of one walk in one command (the shared
//! Xsens MTw walk 1-4, one sensor on each foot). Each foot's outputs are those of its run
//! alone, byte for byte; the pictures hold both tracks; a swapped or doubled pair is refused
//! before anything is read or written.

mod common;
use common::{success, success_json, temp_dir, zupt};
use std::path::{Path, PathBuf};

fn walk(foot: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../shared/data/xsens-mtw/1-4_{foot}.txt"))
}

/// Each foot's trajectory, strides and summary are its single run's; `--plot` draws both.
#[test]
fn both_feet_are_each_foots_own_run() {
    let dir = temp_dir("both-feet");
    let out = zupt()
        .args(["run", "--summary-json", "--input"])
        .arg(walk("lf"))
        .arg("--input")
        .arg(walk("rf"))
        .arg("--output")
        .arg(dir.join("track.csv"))
        .arg("--strides")
        .arg(dir.join("strides.csv"))
        .arg("--plot")
        .arg(dir.join("plot"))
        .output()
        .unwrap();
    let both = success_json(&out);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("zupt: note: left: ") && err.contains("zupt: note: right: "),
        "{err}"
    );
    for (foot, file) in [("left", "lf"), ("right", "rf")] {
        let alone = dir.join(foot);
        std::fs::create_dir_all(&alone).unwrap();
        let o = zupt()
            .args(["run", "--summary-json", "--input"])
            .arg(walk(file))
            .arg("--output")
            .arg(alone.join("track.csv"))
            .arg("--strides")
            .arg(alone.join("strides.csv"))
            .output()
            .unwrap();
        let j = success_json(&o);
        assert_eq!(both[foot], j, "{foot}");
        for name in ["track", "strides"] {
            let a = std::fs::read(dir.join(format!("{name}_{foot}.csv"))).unwrap();
            let b = std::fs::read(alone.join(format!("{name}.csv"))).unwrap();
            assert!(a == b, "{name}_{foot}.csv differs from the foot's own run");
        }
    }
    assert_eq!(both.as_object().unwrap().len(), 2);
    for pic in [
        "ground_track",
        "height",
        "stance",
        "stride_length",
        "stride_speed",
    ] {
        let svg = std::fs::read_to_string(dir.join("plot").join(format!("{pic}.svg"))).unwrap();
        let legend = |foot: &str| svg.lines().any(|l| l.trim() == foot);
        assert!(
            legend("left") && legend("right"),
            "{pic}.svg lacks a foot's legend"
        );
        assert!(dir.join("plot").join(format!("{pic}.png")).is_file());
    }
}

/// A swapped pair (the right foot's file first), one file twice or three inputs are refused
/// naming the fix, before any output is written; the print-config of both names each foot.
#[test]
fn a_swapped_or_doubled_pair_is_refused() {
    let dir = temp_dir("feet-refused");
    let refused = |args: &[&Path]| {
        let mut c = zupt();
        c.arg("run").arg("--output").arg(dir.join("t.csv"));
        for a in args {
            c.arg("--input").arg(a);
        }
        let o = c.output().unwrap();
        assert_eq!(o.status.code(), Some(1));
        String::from_utf8_lossy(&o.stderr).into_owned()
    };
    let (l, r) = (walk("lf"), walk("rf"));
    let e = refused(&[&r, &l]);
    assert!(e.contains("swap them"), "{e}");
    let e = refused(&[&l, &l]);
    assert!(e.contains("is given twice"), "{e}");
    let e = refused(&[&l, &r, &l]);
    assert!(e.contains("--input given 3 times"), "{e}");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "nothing written"
    );
    // An existing output of either foot is refused before the other foot runs.
    std::fs::write(dir.join("t_right.csv"), "mine\n").unwrap();
    let e = refused(&[&l, &r]);
    assert!(e.contains("t_right.csv") && e.contains("--force"), "{e}");
    assert!(!dir.join("t_left.csv").exists());
    assert_eq!(
        std::fs::read_to_string(dir.join("t_right.csv")).unwrap(),
        "mine\n"
    );
    let o = zupt()
        .args(["run", "--print-config", "--input"])
        .arg(&l)
        .arg("--input")
        .arg(&r)
        .output()
        .unwrap();
    success(&o);
    let t = String::from_utf8_lossy(&o.stdout);
    assert!(
        t.starts_with("# left foot: ") && t.contains("\n# right foot: "),
        "{t}"
    );
}

/// The one cross-foot check: on the shared walk 10-3 the right foot's detector finds 16 stance
/// phases and the left's 18 (the annotation: 17 swings each, so 18 stances), and the feet
/// alternate, so the right foot's summary gains a warning naming both counts; otherwise both
/// summaries are each foot's own run's.
#[test]
fn feet_whose_stance_counts_disagree_are_warned() {
    let file = |foot: &str| {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join(format!("../shared/data/xsens-mtw/10-3_{foot}.txt"))
    };
    let both = success_json(
        &zupt()
            .args(["run", "--summary-json", "--input"])
            .arg(file("lf"))
            .arg("--input")
            .arg(file("rf"))
            .output()
            .unwrap(),
    );
    for (foot, f) in [("left", "lf"), ("right", "rf")] {
        let mut alone = success_json(
            &zupt()
                .args(["run", "--summary-json", "--input"])
                .arg(file(f))
                .output()
                .unwrap(),
        );
        if foot == "right" {
            let w = both[foot]["warnings"].as_array().unwrap().last().unwrap();
            let w = w.as_str().unwrap();
            assert!(
                w.starts_with("the right foot has 16 stance phases and the left foot 18"),
                "{w}"
            );
            alone["warnings"]
                .as_array_mut()
                .unwrap()
                .push(serde_json::Value::from(w));
        }
        assert_eq!(both[foot], alone, "{foot}");
    }
}

/// A directory holding one walk's two files (`1-4_lf.txt`, `1-4_rf.txt`) runs as
/// `--input LEFT --input RIGHT`, byte for byte; a directory of several walks is refused,
/// listing its files and naming the fix.
#[test]
fn a_directory_of_one_pair_is_both_feet() {
    let dir = temp_dir("feet-dir");
    let pair = dir.join("walk");
    std::fs::create_dir_all(&pair).unwrap();
    for f in ["lf", "rf"] {
        std::fs::copy(walk(f), pair.join(format!("1-4_{f}.txt"))).unwrap();
    }
    std::fs::write(pair.join("notes.md"), "not a foot's file").unwrap();
    let from_dir = zupt()
        .args(["run", "--summary-json", "--input"])
        .arg(&pair)
        .arg("--output")
        .arg(dir.join("d.csv"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&from_dir.stderr).into_owned();
    assert!(
        err.contains("both feet: ") && err.contains("1-4_lf.txt (left)"),
        "{err}"
    );
    let explicit = zupt()
        .args(["run", "--summary-json", "--input"])
        .arg(walk("lf"))
        .arg("--input")
        .arg(walk("rf"))
        .arg("--output")
        .arg(dir.join("e.csv"))
        .output()
        .unwrap();
    assert_eq!(success_json(&from_dir), success_json(&explicit));
    for foot in ["left", "right"] {
        let a = std::fs::read(dir.join(format!("d_{foot}.csv"))).unwrap();
        let b = std::fs::read(dir.join(format!("e_{foot}.csv"))).unwrap();
        assert!(a == b, "{foot}");
    }
    let all = walk("lf").parent().unwrap().to_path_buf();
    let out = zupt().args(["run", "--input"]).arg(&all).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    assert!(
        err.contains("holds one walk, one file per foot")
            && err.contains("10-3_lf.txt")
            && err.contains("give --input LEFT --input RIGHT"),
        "{err}"
    );
}
