//! `zupt montecarlo` and `zupt merge`: determinism whatever the thread count, shards merging
//! byte for byte into the unsharded result, resume after an interruption.

use std::path::{Path, PathBuf};

mod common;
use common::zupt;

/// This file's scratch directory ([`common::cargo_scratch`]), emptied once when the first
/// test asks.
fn scratch() -> &'static Path {
    static DIR: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    DIR.get_or_init(|| common::cargo_scratch("montecarlo"))
}

/// A path that does not exist yet, for one output directory.
fn tmp(name: &str) -> PathBuf {
    let d = scratch().join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// The tests' experiment, written once: a test's run never reads it while another test
/// rewrites it.
fn config() -> PathBuf {
    static PATH: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    PATH.get_or_init(|| {
        let p = scratch().join("config.toml");
        std::fs::write(&p, "trials = 3\nvariants = [1, 2, 4]\nscenario = \"straight\"\nseed = 7\n[scenario_params]\nstrides = 3\n").unwrap();
        p
    })
    .clone()
}

fn mc(out: &Path, threads: &str, extra: &[&str]) -> String {
    let st = zupt()
        .env("RAYON_NUM_THREADS", threads)
        .arg("montecarlo")
        .arg("--config")
        .arg(config())
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr).into_owned();
    assert!(st.status.success(), "{err}");
    err
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `zupt merge DIRS --out OUT`, which must succeed.
fn merge(dirs: &[&Path], out: &Path) {
    let st = zupt()
        .arg("merge")
        .args(dirs)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    common::success(&st);
}

const FILES: [&str; 4] = ["trials.csv", "summary.csv", "summary.json", "summary.md"];

#[test]
fn same_bytes_for_one_and_two_threads_and_for_merged_shards() {
    let (a, b) = (tmp("one"), tmp("two"));
    let err = mc(&a, "1", &[]);
    mc(&b, "2", &[]);
    // The default sensor, the bmi085 (±8 g, ±500 °/s), clips the default walk: said per cell.
    assert!(
        err.contains("zupt: warning: bmi085, harshness 0.8, 2000 Hz: 3 of 3 trials clipped: the walk drives the sensor past its range"),
        "{err}"
    );
    for f in FILES {
        assert_eq!(
            read(&a.join(f)),
            read(&b.join(f)),
            "{f} differs between 1 and 2 threads"
        );
    }
    assert!(read(&a.join("trials.csv")).lines().count() == 1 + 3 * 3);
    assert!(
        a.join("errorbars_pos_rms_m.png").exists()
            && a.join("ground_track.svg").exists()
            && a.join("height.png").exists()
    );
    let run: serde_json::Value = serde_json::from_str(&read(&a.join("run.json"))).unwrap();
    assert!(run["wall_s"].as_f64().unwrap() > 0.0);
    assert!(!read(&a.join("summary.json")).contains("wall"));
    let (s0, s1, m) = (tmp("s0"), tmp("s1"), tmp("merged"));
    mc(&s0, "2", &["--shard", "0/2"]);
    mc(&s1, "2", &["--shard", "1/2"]);
    merge(&[&s0, &s1], &m);
    for f in FILES {
        assert_eq!(
            read(&a.join(f)),
            read(&m.join(f)),
            "{f} differs between merged shards and one run"
        );
    }
    // merging one shard alone is refused: it is incomplete
    let st = zupt()
        .arg("merge")
        .arg(&s0)
        .arg("--out")
        .arg(tmp("bad"))
        .output()
        .unwrap();
    assert!(!st.status.success());
    shards_of_another_run_are_refused(&s0, &s1);
}

/// `zupt merge` on shards `s0` and `s1` of one run, edited: the same shard twice merges, a row
/// of a trial the experiment does not have and two different results for one trial are
/// refused with the shard files named.
fn shards_of_another_run_are_refused(s0: &Path, s1: &Path) {
    merge(&[s0, s0, s1], &tmp("twice"));
    let edit = |name: &str, f: &dyn Fn(&mut serde_json::Value)| -> PathBuf {
        let d = tmp(name);
        std::fs::create_dir_all(&d).unwrap();
        let text = read(&s1.join("trials.jsonl"));
        let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
        let mut rows: serde_json::Value = serde_json::from_str(&lines[1]).unwrap();
        f(&mut rows[0]);
        lines[1] = rows.to_string();
        std::fs::write(d.join("trials.jsonl"), lines.join("\n") + "\n").unwrap();
        d
    };
    let refused = |dirs: &[&Path], want: &[&str]| {
        let st = zupt()
            .arg("merge")
            .args(dirs)
            .arg("--out")
            .arg(tmp("refused"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&st.stderr);
        assert!(!st.status.success(), "{err}");
        for w in want {
            assert!(err.contains(w), "{w}: {err}");
        }
        assert!(!tmp("refused").exists());
    };
    let alien = edit("alien", &|r| r["trial"] = 99.into());
    refused(
        &[s0, &alien],
        &["trial 99 is not in the experiment", "alien/trials.jsonl"],
    );
    let other = edit("conflict", &|r| r["pos_rms_m"] = 123.0.into());
    refused(
        &[s0, s1, &other],
        &[
            "two different results",
            "conflict/trials.jsonl",
            "s1/trials.jsonl",
        ],
    );
    let variant = edit("variant9", &|r| r["variant"] = 6.into());
    refused(&[s0, &variant], &["variant 6 is not in the experiment"]);
    // A shard of another build (its header's fingerprint changed): refused, both named.
    let d = tmp("otherbuild");
    std::fs::create_dir_all(&d).unwrap();
    let text = read(&s1.join("trials.jsonl"));
    let (head, rest) = text.split_once('\n').unwrap();
    let mut h: serde_json::Value = serde_json::from_str(head).unwrap();
    assert!(h["build"].as_str().is_some_and(|b| b.len() == 16), "{h}");
    h["build"] = "0123456789abcdef".into();
    std::fs::write(d.join("trials.jsonl"), format!("{h}\n{rest}")).unwrap();
    refused(
        &[s0, &d],
        &[
            "build 0123456789abcdef",
            "otherbuild/trials.jsonl",
            "one build",
        ],
    );
    // --trials against --walks × --noise-seeds, and --noise-seeds alone.
    for args in [
        &["--walks", "1", "--noise-seeds", "2", "--trials", "5"][..],
        &["--noise-seeds", "2"][..],
    ] {
        let st = zupt()
            .arg("montecarlo")
            .args(args)
            .arg("--out")
            .arg(tmp("seeds"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&st.stderr);
        assert!(
            !st.status.success() && err.contains("--noise-seeds"),
            "{err}"
        );
    }
}

/// The walk library (`--walk-cache`): a second run reads every walk instead of simulating it
/// and gives the bytes of a run without the library; a damaged entry is found, simulated
/// again and replaced, with the same bytes; a directory of other files is refused untouched.
#[test]
fn walk_library_gives_the_bytes_of_a_run_without_it() {
    let plain = tmp("lib_plain");
    mc(&plain, "2", &[]);
    let lib = tmp("lib_dir");
    let lib_s = lib.to_str().unwrap();
    let run_json = |d: &Path| -> serde_json::Value {
        serde_json::from_str(&read(&d.join("run.json"))).unwrap()
    };
    let first = tmp("lib_first");
    mc(&first, "2", &["--walk-cache", lib_s]);
    assert_eq!(run_json(&first)["walk_cache"]["added"], 3);
    let second = tmp("lib_second");
    let err = mc(&second, "1", &["--walk-cache", lib_s]);
    assert!(err.contains("3 walks read, 0 simulated"), "{err}");
    assert_eq!(run_json(&second)["walk_cache"]["read"], 3);
    // one entry damaged in its middle
    let entry = std::fs::read_dir(&lib)
        .unwrap()
        .map(|e| e.unwrap().path())
        .find(|p| p.extension().is_some_and(|x| x == "walk"))
        .unwrap();
    let mut bytes = std::fs::read(&entry).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 1;
    std::fs::write(&entry, &bytes).unwrap();
    let third = tmp("lib_third");
    let err = mc(&third, "2", &["--walk-cache", lib_s]);
    assert!(
        err.contains("damaged walk entry was simulated again"),
        "{err}"
    );
    assert_eq!(run_json(&third)["walk_cache"]["corrupt"], 1);
    assert_eq!(run_json(&third)["walk_cache"]["read"], 2);
    for d in [&first, &second, &third] {
        for f in FILES {
            assert_eq!(
                read(&plain.join(f)),
                read(&d.join(f)),
                "{f} of {}",
                d.display()
            );
        }
    }
    // not a walk library: refused before anything is written
    let foreign = tmp("lib_foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("mine.txt"), "keep").unwrap();
    let out = tmp("lib_foreign_out");
    let st = zupt()
        .args(["montecarlo", "--config"])
        .arg(config())
        .arg("--out")
        .arg(&out)
        .arg("--walk-cache")
        .arg(&foreign)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(
        !st.status.success() && err.contains("not a walk library"),
        "{err}"
    );
    assert_eq!(std::fs::read_dir(&foreign).unwrap().count(), 1);
    assert!(!out.exists());
}

/// Trials that share a walk (`--walks 2 --noise-seeds 2`) take it from one simulation: the
/// same bytes as four shards of one trial each, where every trial simulates its own walk.
#[test]
fn shared_walks_give_the_bytes_of_walks_simulated_apart() {
    let shared = tmp("shared");
    let args = ["--walks", "2", "--noise-seeds", "2"];
    mc(&shared, "2", &args);
    let mut shards = Vec::new();
    for i in 0..4 {
        let d = tmp(&format!("apart{i}"));
        let shard = format!("{i}/4");
        mc(&d, "1", &[&args[..], &["--shard", &shard]].concat());
        shards.push(d);
    }
    let m = tmp("apart_merged");
    merge(&shards.iter().map(PathBuf::as_path).collect::<Vec<_>>(), &m);
    for f in FILES {
        assert_eq!(read(&shared.join(f)), read(&m.join(f)), "{f}");
    }
    // two walks, each under two noise seeds
    let walks: Vec<String> = read(&shared.join("trials.csv"))
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(4).unwrap().to_string())
        .collect();
    assert!(
        walks.contains(&"0".into()) && walks.contains(&"1".into()),
        "{walks:?}"
    );
}

#[test]
fn resume_continues_an_interrupted_run_and_refuses_overwrite() {
    let (full, part) = (tmp("full"), tmp("part"));
    mc(&full, "2", &[]);
    // an interrupted run: the header and only the first trial's line survive
    std::fs::create_dir_all(&part).unwrap();
    let jl = read(&full.join("trials.jsonl"));
    let mut lines = jl.lines();
    let head = lines.next().unwrap();
    let first = lines.next().unwrap();
    std::fs::write(
        part.join("trials.jsonl"),
        format!("{head}\n{first}\n{{\"cut"),
    )
    .unwrap();
    mc(&part, "2", &["--resume"]);
    for f in FILES {
        assert_eq!(
            read(&full.join(f)),
            read(&part.join(f)),
            "{f} differs after resume"
        );
    }
    let run: serde_json::Value = serde_json::from_str(&read(&part.join("run.json"))).unwrap();
    assert_eq!(run["trials_run"], 2);
    let st = zupt()
        .arg("montecarlo")
        .arg("--config")
        .arg(config())
        .arg("--out")
        .arg(&full)
        .output()
        .unwrap();
    assert!(
        !st.status.success(),
        "a non-empty directory is not overwritten without --force"
    );
    assert!(String::from_utf8_lossy(&st.stderr).contains("--force"));
    // `zupt montecarlo --resume` into `dir`: (succeeded, stderr).
    let resume_into = |dir: &Path| {
        let st = zupt()
            .arg("montecarlo")
            .arg("--config")
            .arg(config())
            .arg("--out")
            .arg(dir)
            .arg("--resume")
            .output()
            .unwrap();
        (
            st.status.success(),
            String::from_utf8_lossy(&st.stderr).into_owned(),
        )
    };
    // --resume of a run another build started: refused, its file untouched.
    let other = tmp("other_build");
    std::fs::create_dir_all(&other).unwrap();
    let mut h: serde_json::Value = serde_json::from_str(head).unwrap();
    h["build"] = "0123456789abcdef".into();
    let started = format!("{h}\n{first}\n");
    std::fs::write(other.join("trials.jsonl"), &started).unwrap();
    let (ok, err) = resume_into(&other);
    assert!(
        !ok && err.contains("started by build 0123456789abcdef"),
        "{err}"
    );
    assert_eq!(read(&other.join("trials.jsonl")), started);
    // --resume into a directory that is no Monte Carlo run: refused, its files untouched.
    let foreign = tmp("foreign");
    std::fs::create_dir_all(&foreign).unwrap();
    std::fs::write(foreign.join("summary.md"), "mine").unwrap();
    let (ok, err) = resume_into(&foreign);
    assert!(!ok && err.contains("no Monte Carlo run"), "{err}");
    assert_eq!(read(&foreign.join("summary.md")), "mine");
    assert_eq!(std::fs::read_dir(&foreign).unwrap().count(), 1);
}

/// `--tune-threshold` picks γ on training walks and evaluates with it: the chosen γ is one of the
/// grid values and is recorded in the summary's experiment.
/// `--filter-noise matched` is recorded in the experiment, deterministic across thread
/// counts, draws the NEES-over-time pictures, and widens variant 2's σ: OpenShoe's values rule
/// out bmi085's 1 °/s turn-on bias, so their NEES is far above the matched filter's.
#[test]
fn matched_filter_noise_lowers_the_nees() {
    let (a, b, o) = (tmp("matched1"), tmp("matched2"), tmp("openshoe"));
    mc(&a, "1", &["--filter-noise", "matched"]);
    mc(&b, "2", &["--filter-noise", "matched"]);
    mc(&o, "2", &[]);
    for f in FILES {
        assert_eq!(read(&a.join(f)), read(&b.join(f)), "{f}");
    }
    for f in ["nees_over_time.png", "nees_yaw_over_time.svg"] {
        assert!(a.join(f).exists(), "{f}");
    }
    let s: serde_json::Value = serde_json::from_str(&read(&a.join("summary.json"))).unwrap();
    assert_eq!(s["experiment"]["filter_noise"], "matched");
    let nees = |d: &Path, v: u8| -> f64 {
        let rows: Vec<f64> = read(&d.join("trials.csv"))
            .lines()
            .skip(1)
            .filter(|l| l.split(',').nth(5) == Some(&v.to_string()))
            .map(|l| l.split(',').nth(12).unwrap().parse().unwrap())
            .collect();
        rows.iter().sum::<f64>() / rows.len() as f64
    };
    let (m, op) = (nees(&a, 2), nees(&o, 2));
    assert!(m * 5.0 < op, "matched NEES {m}, OpenShoe's {op}");
    // With the clipping model the bmi085's clipped heel strikes are noise of their own, and
    // saturation leaves the white equivalent: a different filter, recorded as such.
    let c = tmp("matched_clipping");
    mc(&c, "2", &["--filter-noise", "matched-clipping"]);
    let s: serde_json::Value = serde_json::from_str(&read(&c.join("summary.json"))).unwrap();
    assert_eq!(s["experiment"]["filter_noise"], "matched_clipping");
    assert_ne!(nees(&c, 2), m);
}

#[test]
fn tune_threshold_records_the_chosen_gamma() {
    let out = tmp("tune");
    mc(&out, "2", &["--tune-threshold", "--tune-trials", "1"]);
    let j: serde_json::Value = serde_json::from_str(&read(&out.join("summary.json"))).unwrap();
    let g = j["experiment"]["detector_threshold"].as_f64().unwrap();
    let k = 2.0 * g.log10();
    assert!(
        (k - k.round()).abs() < 1e-9 && (4.0..=12.0).contains(&k.round()),
        "γ = {g}"
    );
}

/// `--smooth` evaluates the smoothed tracks: recorded in the experiment, with other errors than
/// the forward filter's, and a predicted σ at the checkpoints no larger than the forward one
/// (the smoother uses every measurement) for every trial and variant.
#[test]
fn smooth_evaluates_smoothed_tracks() {
    let (f, s) = (tmp("fwd"), tmp("smooth"));
    mc(&f, "2", &[]);
    mc(&s, "2", &["--smooth"]);
    let j: serde_json::Value = serde_json::from_str(&read(&s.join("summary.json"))).unwrap();
    assert_eq!(j["experiment"]["smooth"], true);
    // The yaw NEES (1 dof) stands beside the position NEES for every variant.
    for v in j["cells"][0]["variants"].as_object().unwrap().values() {
        let m = v["nees_yaw"]["mean"].as_f64().unwrap();
        assert!(m.is_finite() && m > 0.0, "{v}");
    }
    let rows = |d: &Path| -> Vec<Vec<String>> {
        read(&d.join("trials.csv"))
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect()
    };
    let (rf, rs) = (rows(&f), rows(&s));
    assert_eq!(rf.len(), rs.len());
    let mut differ = 0;
    for (a, b) in rf.iter().zip(&rs) {
        let num = |r: &Vec<String>, i: usize| r[i].parse::<f64>().unwrap();
        // columns: 6 pos_rms_m, 11 predicted_sigma_m
        if num(a, 6) != num(b, 6) {
            differ += 1;
        }
        assert!(num(b, 11) <= num(a, 11) * (1.0 + 1e-9), "{a:?} {b:?}");
    }
    assert!(differ > 0);
}

/// A trial line written twice into `trials.jsonl` counts once on `--resume` (the summary is the
/// uninterrupted run's, byte for byte); an out-of-range harshness is refused before any file is
/// written, and a walk too long to hold is refused, not aborted on.
#[test]
fn resume_counts_a_duplicated_trial_once_and_bad_experiments_write_nothing() {
    let a = tmp("dup-a");
    mc(&a, "2", &[]);
    let jsonl = a.join("trials.jsonl");
    let text = read(&jsonl);
    let second = text.lines().nth(1).unwrap().to_string();
    std::fs::write(&jsonl, format!("{text}{second}\n")).unwrap();
    let want = read(&a.join("summary.json"));
    mc(&a, "2", &["--resume"]);
    assert_eq!(read(&a.join("summary.json")), want);
    let out_dir = tmp("bad");
    let st = zupt()
        .arg("montecarlo")
        .arg("--config")
        .arg(config())
        .arg("--out")
        .arg(&out_dir)
        .args(["--harshness", "2"])
        .output()
        .unwrap();
    assert!(!st.status.success());
    let err = String::from_utf8(st.stderr).unwrap();
    assert!(err.contains("--harshness 2"), "{err}");
    assert!(!out_dir.join("trials.jsonl").exists());
    // A walk of 100,000 strides (about 30 h) is refused at once, not an abort on allocation.
    let st = zupt()
        .args([
            "simulate",
            "--scenario",
            "straight",
            "--strides",
            "100000",
            "--out",
        ])
        .arg(&out_dir)
        .output()
        .unwrap();
    assert!(!st.status.success());
    let err = String::from_utf8(st.stderr).unwrap();
    assert!(err.contains("--strides 100000: need 1 to 10000"), "{err}");
}

/// Sizes that cannot run are refused before anything is allocated or written: a trial count
/// whose list alone would take gigabytes (100 million trials had taken 6.4 GB after 15 s, still listing them), a
/// product of `--noise-seeds` and `--walks` that overflows, no training walks for
/// `--tune-threshold`, a bad `--shard` (refused before the tuning runs), and a walk of the
/// experiment's TOML too long to simulate (it used to fail in the first trial, after
/// `trials.jsonl` was written).
#[test]
fn impossible_sizes_are_refused_before_the_output_is_touched() {
    let dir = tmp("sizes");
    let zero = dir.with_extension("zero.toml");
    std::fs::write(
        &zero,
        "trials = 1\nvariants = [1]\nscenario_params = { strides = 0 }\n",
    )
    .unwrap();
    let long = dir.with_extension("toml");
    std::fs::write(
        &long,
        "trials = 1\nvariants = [1]\nscenario_params = { strides = 100000 }\n",
    )
    .unwrap();
    let out = dir.join("mc");
    let cases: [(&[&str], &str); 5] = [
        (&["--trials", "100000000"], "more than 1000000 trials"),
        (
            &[
                "--trials",
                "1",
                "--noise-seeds",
                "4294967297",
                "--walks",
                "4294967296",
            ],
            "too many trials",
        ),
        (
            &["--trials", "1", "--tune-threshold", "--tune-trials", "0"],
            "--tune-trials 0: need 1 to",
        ),
        (
            &["--config", long.to_str().unwrap()],
            ":3: scenario_params (bmi085, harshness 0.8, 2000 Hz): invalid configuration: strides: 100000 strides: from 1 to 10000 in one walk",
        ),
        // 0 strides in a TOML was a walk of one stride, in silence.
        (
            &["--config", zero.to_str().unwrap()],
            ":3: scenario_params (bmi085, harshness 0.8, 2000 Hz): invalid configuration: strides: 0 strides: from 1 to 10000 in one walk",
        ),
    ];
    for (args, want) in cases {
        let mut cmd = zupt();
        cmd.arg("montecarlo").args(args).arg("--out").arg(&out);
        let st = output_within(cmd, 60);
        let err = String::from_utf8(st.stderr).unwrap();
        assert_eq!(st.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} touched {}", out.display());
    }
    // A flag's value that does not parse is a usage error (exit 2), named by the flag.
    let mut cmd = zupt();
    cmd.args([
        "montecarlo",
        "--trials",
        "1",
        "--tune-threshold",
        "--shard",
        "3/2",
        "--out",
    ])
    .arg(&out);
    let st = output_within(cmd, 60);
    let err = String::from_utf8(st.stderr).unwrap();
    assert_eq!(st.status.code(), Some(2), "{err}");
    assert!(
        err.contains("invalid value '3/2' for '--shard <I/N>': need 0 <= I < N"),
        "{err}"
    );
    assert!(!out.exists());
}

/// Run `cmd` and collect its output, killing it (and failing) if it runs longer than
/// `secs`: a refused size must fail at once, and a regression must not hang the suite.
fn output_within(mut cmd: std::process::Command, secs: u64) -> std::process::Output {
    use std::process::Stdio;
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(secs);
    while child.try_wait().unwrap().is_none() {
        if std::time::Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{cmd:?} still running after {secs} s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

/// A bad value of the experiment TOML is named by its file and line, one given as a flag by
/// the flag (both refused before `--out` is touched).
#[test]
fn experiment_values_are_named_where_they_were_given() {
    let dir = tmp("origin");
    let file = dir.with_extension("toml");
    std::fs::write(&file, "trials = 1\nvariants = [1]\nharshness = [nan]\n").unwrap();
    let out = dir.join("mc");
    let cases: [(&[&str], String); 2] = [
        (&[], format!("{}:3: harshness NaN", file.display())),
        (&["--harshness", "5"], "--harshness 5".to_string()),
    ];
    for (args, want) in cases {
        let mut cmd = zupt();
        cmd.arg("montecarlo")
            .arg("--config")
            .arg(&file)
            .args(args)
            .arg("--out")
            .arg(&out);
        let st = output_within(cmd, 60);
        let err = String::from_utf8(st.stderr).unwrap();
        assert_eq!(st.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(&want), "{args:?}: {err}");
        assert!(!out.exists());
    }
}
