//! The FMUs' binaries for other platforms, run where this machine can run them: the Windows
//! DLL under wine, driven by a host built with mingw-w64, and the ARM64 Linux library under
//! qemu-aarch64, driven by a host built with aarch64-linux-gnu-gcc. The host is one small C
//! program (`tests/fmi_c_host/host.c`) built for each platform, so the comparison is of the
//! FMU's binaries alone. Also: each binary exports the FMI functions and nothing else.
//!
//! Needs `cargo xtask fmu` to have packed every platform (`scripts/test.sh` does), and wine64,
//! qemu-user, mingw-w64 and gcc-aarch64-linux-gnu. Without them the tests say what is missing
//! and pass, except under `ZUPT_REQUIRE_ALL_HOSTS=1` (CI), where they fail.

mod common;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;
use zupt_fmu::variables::VarType;

const ESTIMATOR_GUID: &str = zupt_fmu::GUID;
const GAITSIM_GUID: &str = zupt_fmu::gaitsim::GUID;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The first of `names` on PATH or as an absolute path.
fn tool(names: &[&str]) -> Option<PathBuf> {
    names.iter().find_map(|n| {
        let p = Path::new(n);
        if p.is_absolute() {
            return p.is_file().then(|| p.to_path_buf());
        }
        std::env::var_os("PATH").and_then(|path| {
            std::env::split_paths(&path)
                .map(|d| d.join(n))
                .find(|c| c.is_file())
        })
    })
}

/// The tools, or `None` after saying what is missing (a panic under CI).
struct Tools {
    wine: PathBuf,
    mingw: PathBuf,
    qemu: PathBuf,
    arm_gcc: PathBuf,
    objdump: PathBuf,
    arm_nm: PathBuf,
}

fn tools() -> Option<Tools> {
    let need = [
        (vec!["wine64", "/usr/lib/wine/wine64"], "wine64"),
        (vec!["x86_64-w64-mingw32-gcc"], "mingw-w64"),
        (vec!["qemu-aarch64"], "qemu-user"),
        (vec!["aarch64-linux-gnu-gcc"], "gcc-aarch64-linux-gnu"),
        (vec!["x86_64-w64-mingw32-objdump"], "mingw-w64"),
        (vec!["aarch64-linux-gnu-nm"], "binutils-aarch64-linux-gnu"),
    ];
    let found: Vec<Option<PathBuf>> = need.iter().map(|(n, _)| tool(n)).collect();
    let missing: Vec<&str> = need
        .iter()
        .zip(&found)
        .filter(|(_, f)| f.is_none())
        .map(|((_, pkg), _)| *pkg)
        .collect();
    if !missing.is_empty() {
        let msg = format!(
            "cross-platform FMU tests not run: install Debian's {}",
            missing.join(", ")
        );
        if std::env::var_os("ZUPT_REQUIRE_ALL_HOSTS").is_some() {
            panic!("{msg}");
        }
        eprintln!("{msg}");
        return None;
    }
    let mut f = found.into_iter().map(Option::unwrap);
    Some(Tools {
        wine: f.next()?,
        mingw: f.next()?,
        qemu: f.next()?,
        arm_gcc: f.next()?,
        objdump: f.next()?,
        arm_nm: f.next()?,
    })
}

/// The binary at `entry` of the packed FMU `fmu`, written into `dir`.
fn extract(fmu: &Path, entry: &str, dir: &Path) -> PathBuf {
    let f = std::fs::File::open(fmu).unwrap_or_else(|e| {
        panic!(
            "{}: {e}: run `cargo xtask fmu` (scripts/test.sh does)",
            fmu.display()
        )
    });
    let mut z = zip::ZipArchive::new(f).unwrap();
    let mut e = z.by_name(entry).unwrap_or_else(|_| {
        panic!(
            "{} has no {entry}: `cargo xtask fmu` packs it where the platform's toolchain is installed",
            fmu.display()
        )
    });
    let out = dir.join(entry.replace('/', "_"));
    let mut w = std::fs::File::create(&out).unwrap();
    std::io::copy(&mut e, &mut w).unwrap();
    out
}

/// Compile the C host with `cc` into `out`; `extra` are the link flags.
fn build_host(cc: &Path, out: &Path, extra: &[&str]) {
    build_c("host.c", cc, out, extra);
}

/// Compile `tests/fmi_c_host/{file}` with `cc` into `out`.
fn build_c(file: &str, cc: &Path, out: &Path, extra: &[&str]) {
    let src = root().join("tests/fmi_c_host").join(file);
    let st = Command::new(cc)
        .args(["-O2", "-o"])
        .arg(out)
        .arg(&src)
        .args(extra)
        .status()
        .unwrap();
    assert!(st.success(), "{} of {}", cc.display(), src.display());
}

/// The shared OpenShoe walk as the host's input: rows `t,ax,ay,az,gx,gy,gz` (s, m/s², rad/s),
/// each value as the hex of its bits (mingw's `strtod` rounds some decimals differently from
/// glibc's, which made the inputs, not the FMU, differ).
fn walk_csv(dir: &Path) -> PathBuf {
    let p = root().join("../shared/data/openshoe-100521-44/data_inert.txt");
    let rec = zupt_core::io::read(&p, zupt_core::io::Format::Openshoe).unwrap();
    let mut t = String::new();
    for s in &rec.samples {
        let (f, w) = (s.acc_m_s2, s.gyro_rad_s);
        let row: Vec<String> = [s.t_s, f.x, f.y, f.z, w.x, w.y, w.z]
            .iter()
            .map(|v| format!("{:016x}", v.to_bits()))
            .collect();
        t += &(row.join(",") + "\n");
    }
    let out = dir.join("walk.csv");
    std::fs::write(&out, t).unwrap();
    out
}

/// Run a host command; its stdout (the outputs' bits, a line per step).
fn run(mut c: Command, what: &str) -> String {
    let out = c.output().unwrap();
    assert!(
        out.status.success(),
        "{what}: {:?}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The largest difference between two runs' outputs, and the first differing step.
fn compare(a: &str, b: &str) -> (f64, Option<usize>) {
    let val = |h: &str| f64::from_bits(u64::from_str_radix(h, 16).unwrap());
    let mut worst = 0.0f64;
    let mut first = None;
    for (k, (x, y)) in a.lines().zip(b.lines()).enumerate() {
        if x != y {
            first.get_or_insert(k);
            for (p, q) in x.split(' ').zip(y.split(' ')) {
                worst = worst.max((val(p) - val(q)).abs());
            }
        }
    }
    (worst, first)
}

/// The three platforms' runs of one model: (linux64, win64 under wine, aarch64 under qemu).
fn three_runs(t: &Tools, dir: &Path, fmu: &str, id: &str, args: &[String]) -> [String; 3] {
    three_runs_of("host", t, dir, fmu, id, args)
}

/// [`three_runs`] with the C program `prog` (`host` or `fuzz`) built for each platform.
fn three_runs_of(
    prog: &str,
    t: &Tools,
    dir: &Path,
    fmu: &str,
    id: &str,
    args: &[String],
) -> [String; 3] {
    // The FMI 3.0 FMUs (`fmi3/…`) name the same platforms their own way.
    let (l, w, a) = if fmu.starts_with("fmi3/") {
        ("x86_64-linux", "x86_64-windows", "aarch64-linux")
    } else {
        ("linux64", "win64", "aarch64-linux")
    };
    let hd = hosts(t);
    let fmu = root().join("target/fmu").join(fmu);
    let so = extract(&fmu, &format!("binaries/{l}/{id}.so"), dir);
    let dll = extract(&fmu, &format!("binaries/{w}/{id}.dll"), dir);
    let arm = extract(&fmu, &format!("binaries/{a}/{id}.so"), dir);
    let linux = {
        let mut c = Command::new(hd.join(format!("{prog}_linux")));
        c.arg(&so).args(args);
        run(c, "linux64")
    };
    let windows = {
        let mut c = Command::new(&t.wine);
        c.arg(hd.join(format!("{prog}.exe")))
            .arg(&dll)
            .args(args)
            .env("WINEDEBUG", "-all")
            .env("WINEPREFIX", hd.join("wine"));
        run(c, "win64 under wine")
    };
    let aarch64 = {
        let mut c = Command::new(&t.qemu);
        c.args(["-L", "/usr/aarch64-linux-gnu"])
            .arg(hd.join(format!("{prog}_arm")))
            .arg(&arm)
            .args(args);
        run(c, "aarch64-linux under qemu")
    };
    [linux, windows, aarch64]
}

/// The C hosts built for the three platforms and one wine prefix, made once and shared by
/// every test of this file (each built its own, and started a wine prefix of its own, before).
/// They live in [`common::cargo_scratch`].
fn hosts(t: &Tools) -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = common::cargo_scratch("cross_hosts");
        build_hosts(t, &dir);
        // The prefix is made here, by one wine process (a host without arguments prints its
        // usage), before the tests start theirs.
        let _ = Command::new(&t.wine)
            .arg(dir.join("host.exe"))
            .env("WINEDEBUG", "-all")
            .env("WINEPREFIX", dir.join("wine"))
            .output();
        dir
    })
}

fn build_hosts(t: &Tools, dir: &Path) {
    build_host(Path::new("gcc"), &dir.join("host_linux"), &["-ldl"]);
    build_host(&t.arm_gcc, &dir.join("host_arm"), &["-ldl"]);
    build_host(&t.mingw, &dir.join("host.exe"), &[]);
    build_c(
        "fuzz.c",
        Path::new("gcc"),
        &dir.join("fuzz_linux"),
        &["-ldl"],
    );
    build_c("fuzz.c", &t.arm_gcc, &dir.join("fuzz_arm"), &["-ldl"]);
    build_c("fuzz.c", &t.mingw, &dir.join("fuzz.exe"), &[]);
    build_c(
        "fuzz3.c",
        Path::new("gcc"),
        &dir.join("fuzz3_linux"),
        &["-ldl"],
    );
    build_c("fuzz3.c", &t.arm_gcc, &dir.join("fuzz3_arm"), &["-ldl"]);
    build_c("fuzz3.c", &t.mingw, &dir.join("fuzz3.exe"), &[]);
    // Wine 8.0 lacks bcryptprimitives.dll, which Rust's std imports (ProcessPrng): a
    // stand-in beside the host, for the test harness only (the FMU ships none).
    let st = Command::new(&t.mingw)
        .args(["-O2", "-shared", "-o"])
        .arg(dir.join("bcryptprimitives.dll"))
        .arg(root().join("tests/fmi_c_host/prng.c"))
        .arg("-ladvapi32")
        .status()
        .unwrap();
    assert!(st.success());
}

/// The estimator FMU steps the shared OpenShoe walk to the same bits on x86-64 Linux,
/// x86-64 Windows (wine) and ARM64 Linux (qemu), through FMI 2.0 and through FMI 3.0 (the
/// FMI 3.0 FMU's binaries): its transcendental functions come from the
/// pure-Rust `libm` (`zupt_core::portable`), not from each platform's C library.
#[test]
fn the_estimator_gives_the_same_bits_on_every_platform() {
    let Some(t) = tools() else { return };
    let dir = common::temp_dir("cross_estimator");
    let walk = walk_csv(&dir);
    let vr = |names: &[&str]| -> String {
        names
            .iter()
            .map(|n| {
                let v = zupt_fmu::table().iter().find(|v| v.name == *n).unwrap().vr;
                v.to_string()
            })
            .collect::<Vec<_>>()
            .join(",")
    };
    let args = [
        ESTIMATOR_GUID.to_string(),
        "estimator".into(),
        walk.display().to_string(),
        vr(&["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"]),
        vr(&[
            "pos_n", "pos_e", "pos_d", "vel_n", "vel_e", "vel_d", "roll", "pitch", "yaw",
        ]),
    ];
    let [linux, windows, aarch64] =
        three_runs(&t, &dir, "ZuptEstimator.fmu", "ZuptEstimator", &args);
    let n = std::fs::read_to_string(&walk).unwrap().lines().count();
    assert_eq!(linux.lines().count(), n, "a line per sample");
    assert_eq!(compare(&linux, &windows), (0.0, None), "win64 under wine");
    assert_eq!(linux, windows);
    assert_eq!(linux, aarch64, "aarch64-linux under qemu");
    // The FMI 3.0 FMU's binaries, driven through fmi3InstantiateCoSimulation, fmi3SetFloat64,
    // fmi3DoStep and fmi3GetFloat64: the FMI 2.0 run's bits on every platform.
    let mut args3 = args.clone();
    args3[1] = "estimator3".into();
    let [linux3, windows3, aarch64_3] =
        three_runs(&t, &dir, "fmi3/ZuptEstimator.fmu", "ZuptEstimator", &args3);
    assert_eq!(
        linux3, linux,
        "FMI 3.0 x86_64-linux against FMI 2.0 linux64"
    );
    assert_eq!(windows3, linux, "FMI 3.0 x86_64-windows under wine");
    assert_eq!(aarch64_3, linux, "FMI 3.0 aarch64-linux under qemu");
}

/// GaitSim under wine and qemu: 3,500 samples of the default walk (14 s at 250 Hz) give the
/// Linux bits on every platform, through FMI 2.0 and 3.0. The simulator's own transcendental
/// functions and rotations go through `zupt_core::portable`, rapier's through its
/// `enhanced-determinism` feature, and the IMU noise through `zupt_gait_sim::normal`, so no
/// platform's C library is called (docs/RESULTS.md, "The FMUs on every platform").
#[test]
fn gaitsim_runs_on_every_platform() {
    let Some(t) = tools() else { return };
    let dir = common::temp_dir("cross_gaitsim");
    let table = zupt_fmu::gaitsim::variables();
    let outs: Vec<String> = [
        "acc_x",
        "acc_y",
        "acc_z",
        "gyro_x",
        "gyro_y",
        "gyro_z",
        "true_pos_n",
        "true_pos_e",
        "true_pos_d",
    ]
    .iter()
    .map(|n| table.iter().find(|v| v.name == *n).unwrap().vr.to_string())
    .collect();
    let args = [
        GAITSIM_GUID.to_string(),
        "gaitsim".into(),
        "3500".into(),
        "-".into(),
        outs.join(","),
    ];
    let [linux, windows, aarch64] = three_runs(&t, &dir, "GaitSim.fmu", "GaitSim", &args);
    assert_eq!(linux.lines().count(), 3500);
    assert_eq!(aarch64, linux, "aarch64-linux under qemu");
    let (worst, first) = compare(&linux, &windows);
    assert_eq!(
        first, None,
        "win64 under wine against linux64: first difference at sample {first:?}, largest {worst:.3e}"
    );
    // Through FMI 3.0: the FMI 2.0 run's samples on every platform.
    let mut args3 = args.clone();
    args3[1] = "gaitsim3".into();
    let [linux3, windows3, aarch64_3] = three_runs(&t, &dir, "fmi3/GaitSim.fmu", "GaitSim", &args3);
    assert_eq!(
        linux3, linux,
        "FMI 3.0 x86_64-linux against FMI 2.0 linux64"
    );
    assert_eq!(aarch64_3, linux, "FMI 3.0 aarch64-linux under qemu");
    assert_eq!(windows3, linux, "FMI 3.0 x86_64-windows under wine");
}

/// `name`'s value reference in `table`.
fn vr_of(table: &[zupt_fmu::variables::Variable], name: &str) -> String {
    table
        .iter()
        .find(|v| v.name == name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .vr
        .to_string()
}

/// A host's hostile-call transcript with the addresses of states (which differ from run to
/// run) written as `0x…`.
fn without_addresses(t: &str) -> String {
    let mut out = String::with_capacity(t.len());
    let mut rest = t;
    while let Some(k) = rest.find("0x") {
        out.push_str(&rest[..k]);
        out.push_str("0x…");
        rest = rest[k + 2..].trim_start_matches(|c: char| c.is_ascii_hexdigit());
    }
    out.push_str(rest);
    out
}

/// Bad input is answered the same on every platform: a wrong GUID, Integer parameters of
/// 2³¹ − 1 and −2³¹, a Real call on an Integer, NaN and inf parameters and inputs, a refused
/// step retried 1,000 times, a wrong step size, an unknown value reference, a truncated and a
/// corrupted serialized state, and pointers that are no live state. The host
/// (`host.c hostile`) prints every status and log line; the three platforms' transcripts are
/// equal byte for byte (after the states' addresses), and each call got the status FMI 2.0
/// asks for.
#[test]
fn bad_calls_get_the_same_answers_on_every_platform() {
    let Some(t) = tools() else { return };
    let dir = common::temp_dir("cross_hostile");
    let est = zupt_fmu::table();
    let gait = zupt_fmu::gaitsim::variables();
    let inputs = ["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"]
        .map(|n| vr_of(est, n))
        .join(",");
    for (fmu, id, guid, vr_int, vr_real, vin) in [
        (
            "ZuptEstimator.fmu",
            "ZuptEstimator",
            ESTIMATOR_GUID,
            vr_of(est, "detector_window"),
            vr_of(est, "gravity"),
            inputs.clone(),
        ),
        (
            "GaitSim.fmu",
            "GaitSim",
            GAITSIM_GUID,
            vr_of(&gait, "strides"),
            vr_of(&gait, "harshness"),
            "-".to_string(),
        ),
    ] {
        let args = [guid.to_string(), "hostile".into(), vr_int, vr_real, vin];
        let [linux, windows, aarch64] = three_runs(&t, &dir, fmu, id, &args);
        let linux = without_addresses(&linux);
        assert_eq!(linux, without_addresses(&windows), "{id}: win64 under wine");
        assert_eq!(
            linux,
            without_addresses(&aarch64),
            "{id}: aarch64 under qemu"
        );
        for want in [
            "instantiate with a wrong GUID: NULL",
            "set Integer parameter to 2^31-1: 3",
            "set Integer parameter to -2^31: 3",
            "set Real on the Integer parameter: 3",
            "set Real parameter to NaN: 3",
            "set Real parameter to inf: 3",
            "get an unknown value reference: 3",
            "set Integer parameter after initialization: 3",
            "step with a wrong size: 3",
            "deserialize truncated: 3",
            "deserialize corrupted: 3",
            "set a state that is no state: 3",
            "set the state: 0",
            "free it again: 3",
            "set the freed state: 3",
            "step after terminate: 3",
        ] {
            assert!(linux.contains(want), "{id}: no `{want}` in\n{linux}");
        }
        if id == "ZuptEstimator" {
            // A non-finite input is Discard, answered the same however often it is retried,
            // and a finite one after it steps again.
            assert!(linux.contains("set non-finite inputs: 0\n"), "{linux}");
            assert!(
                linux.contains("the same step retried 1000 times, each answered 2: yes"),
                "{linux}"
            );
            assert!(linux.contains(
                "set finite inputs again: 0\n[host 0 logCalls] fmi2DoStep -> Ok\nstep: 0"
            ));
        }
    }
}

/// The value references of `table` in four groups of types, each comma-separated or `-`, as
/// the fuzzers take them.
fn vrs_by_type(table: &[zupt_fmu::variables::Variable], groups: [&[VarType]; 4]) -> [String; 4] {
    groups.map(|want| {
        let v: Vec<String> = table
            .iter()
            .filter(|v| want.contains(&v.ty))
            .map(|v| v.vr.to_string())
            .collect();
        if v.is_empty() {
            "-".to_string()
        } else {
            v.join(",")
        }
    })
}

/// Fuzzer `prog` (`fuzz` or `fuzz3`) on both models of the FMUs named `fmus` (their paths
/// under target/fmu), two seeds each, on the three platforms: every call answered, and the
/// same status for every call everywhere. `groups` are the value references' types in the
/// order the fuzzer takes them. Prints the counts for docs/RESULTS.md.
fn fuzz_on_every_platform(prog: &str, dir: &str, fmus: [&str; 2], groups: [&[VarType]; 4]) {
    let Some(t) = tools() else { return };
    let dir = common::temp_dir(dir);
    let gait = zupt_fmu::gaitsim::variables();
    for (fmu, id, guid, table, runs) in [
        (
            fmus[0],
            "ZuptEstimator",
            ESTIMATOR_GUID,
            zupt_fmu::table(),
            2000,
        ),
        (fmus[1], "GaitSim", GAITSIM_GUID, &gait[..], 400),
    ] {
        let vrs = vrs_by_type(table, groups);
        for seed in [1u64, 2] {
            let mut args = vec![guid.to_string(), seed.to_string(), runs.to_string()];
            args.extend(vrs.iter().cloned());
            let [linux, windows, aarch64] = three_runs_of(prog, &t, &dir, fmu, id, &args);
            let counts = linux.lines().last().unwrap_or_default().to_string();
            assert!(
                counts.starts_with("instances "),
                "{id} seed {seed}: {counts}"
            );
            assert_eq!(
                linux, windows,
                "{id} seed {seed}: x86-64 Windows under wine"
            );
            assert_eq!(linux, aarch64, "{id} seed {seed}: aarch64 under qemu");
            eprintln!("{prog} {fmu} seed {seed}, {runs} instances asked, each platform: {counts}");
        }
    }
}

/// The FMI 2.0 fuzzer (`tests/fmi_c_host/fuzz.c`, the families of `scripts/fuzz_fmi2.py`:
/// random call orders, value references, NaN, infinite, huge and denormal values, step sizes,
/// a wrong GUID, mutated, truncated and random serialized states) on both models: no crash,
/// no hang, and the same status for every call on linux64, win64 under wine and aarch64 under
/// qemu (one seed makes the same calls everywhere). The counts are printed for
/// docs/RESULTS.md.
#[test]
fn the_fmi_fuzzer_gets_the_same_statuses_on_every_platform() {
    // Real, Integer with enumerations, Boolean; no String variables (the fuzzer's String
    // calls get value references of its own).
    fuzz_on_every_platform(
        "fuzz",
        "cross_fuzz",
        ["ZuptEstimator.fmu", "GaitSim.fmu"],
        [
            &[VarType::Real],
            &[VarType::Integer, VarType::Enumeration],
            &[VarType::Boolean],
            &[],
        ],
    );
}

/// The FMI 3.0 fuzzer (`tests/fmi_c_host/fuzz3.c`, the families of `scripts/fuzz_fmi3.py`:
/// random call orders, value references and array lengths, NaN, infinite, huge and denormal
/// values, step sizes, NULL output pointers, a wrong instantiation token, Model Exchange and
/// the other absent interfaces and types, mutated, truncated and random serialized states) on
/// both FMI 3.0 FMUs: no crash, no hang, no OK state that is NULL, and the same status for
/// every call on x86_64-linux, x86_64-windows under wine and aarch64-linux under qemu. The
/// counts are printed for docs/RESULTS.md.
#[test]
fn the_fmi3_fuzzer_gets_the_same_statuses_on_every_platform() {
    // FMI 3.0's types: Real is Float64, Integer Int32, an enumeration Int64.
    fuzz_on_every_platform(
        "fuzz3",
        "cross_fuzz3",
        ["fmi3/ZuptEstimator.fmu", "fmi3/GaitSim.fmu"],
        [
            &[VarType::Real],
            &[VarType::Integer],
            &[VarType::Enumeration],
            &[VarType::Boolean],
        ],
    );
}

/// `fmi2Instantiate` + `fmi2FreeInstance` on each platform, timed by the host (`host.c
/// time`): printed for docs/RESULTS.md ("The FMUs on every platform"), not asserted; wine's
/// and qemu's own start-up are outside the timed calls.
#[test]
fn instantiate_time_per_platform() {
    let Some(t) = tools() else { return };
    let dir = common::temp_dir("cross_instantiate");
    for (fmu, id, guid) in [
        ("ZuptEstimator.fmu", "ZuptEstimator", ESTIMATOR_GUID),
        ("GaitSim.fmu", "GaitSim", GAITSIM_GUID),
    ] {
        let args = [
            guid.to_string(),
            "time".into(),
            "200".into(),
            "-".into(),
            "-".into(),
        ];
        let [linux, windows, aarch64] = three_runs(&t, &dir, fmu, id, &args);
        for (platform, out) in [
            ("linux64", linux),
            ("win64 (wine)", windows),
            ("aarch64-linux (qemu)", aarch64),
        ] {
            assert!(out.starts_with("first "), "{out}");
            eprintln!(
                "{id} fmi2Instantiate + fmi2FreeInstance, {platform}: {}",
                out.trim()
            );
        }
    }
}

/// The defined code symbols (`T`) that `nm` (`which` symbols: `-D`, `--dynamic`,
/// `--extern-only`) lists in `lib`, sorted.
fn code_symbols(nm: &Path, which: &str, lib: &Path) -> Vec<String> {
    let out = Command::new(nm)
        .args([which, "--defined-only", "--format=posix"])
        .arg(lib)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut v: Vec<String> = String::from_utf8_lossy(&out.stdout)
        .lines()
        .filter(|l| l.split(' ').nth(1).is_some_and(|k| k == "T"))
        .map(|l| l.split(' ').next().unwrap().to_string())
        .collect();
    v.sort();
    v
}

/// Every binary exports the FMI 2.0 and 3.0 functions under their plain names (no stdcall
/// decoration on Windows; on x86-64 and ARM64 there is one C calling convention) and nothing
/// else, the same set on every platform.
#[test]
fn every_binary_exports_exactly_the_fmi_functions() {
    let Some(t) = tools() else { return };
    let dir = common::temp_dir("cross_exports");
    let fmu = root().join("target/fmu/ZuptEstimator.fmu");
    let nm = |tool: &Path, lib: &Path| code_symbols(tool, "-D", lib);
    let linux = nm(
        Path::new("nm"),
        &extract(&fmu, "binaries/linux64/ZuptEstimator.so", &dir),
    );
    let arm = nm(
        &t.arm_nm,
        &extract(&fmu, "binaries/aarch64-linux/ZuptEstimator.so", &dir),
    );
    let dll = extract(&fmu, "binaries/win64/ZuptEstimator.dll", &dir);
    let out = Command::new(&t.objdump)
        .arg("-p")
        .arg(&dll)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    // The export name table: lines "\t[   n] name" after "[Ordinal/Name Pointer] Table".
    let mut win: Vec<String> = text
        .split("[Ordinal/Name Pointer] Table")
        .nth(1)
        .expect("an export table")
        .lines()
        .filter_map(|l| l.trim().strip_prefix('[').and_then(|r| r.split(']').nth(1)))
        .map(|n| n.trim().to_string())
        .filter(|n| !n.is_empty())
        .collect();
    win.sort();
    for (name, syms) in [
        ("linux64", &linux),
        ("aarch64-linux", &arm),
        ("win64", &win),
    ] {
        let foreign: Vec<&String> = syms
            .iter()
            .filter(|s| !(s.starts_with("fmi2") || s.starts_with("fmi3")))
            .collect();
        assert!(foreign.is_empty(), "{name} exports {foreign:?}");
        for f in [
            "fmi2Instantiate",
            "fmi2DoStep",
            "fmi2GetTypesPlatform",
            "fmi3InstantiateCoSimulation",
            "fmi3DoStep",
            "fmi3GetVersion",
        ] {
            assert!(syms.iter().any(|s| s == f), "{name} lacks {f}");
        }
    }
    assert_eq!(linux, arm);
    assert_eq!(linux, win);
}

/// A Mach-O file's facts: CPU type, file type, minimum macOS, libraries loaded, and where its
/// code signature lies.
#[derive(Debug)]
struct MachO {
    cpu: u32,
    filetype: u32,
    /// `LC_BUILD_VERSION`: platform (1: macOS) and minimum OS (`0x00MMmmpp`).
    platform: u32,
    minos: u32,
    dylibs: Vec<String>,
    /// `LC_CODE_SIGNATURE`: offset and size.
    signature: Option<(usize, usize)>,
}

fn u32le(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().unwrap())
}

fn u32be(b: &[u8], at: usize) -> u32 {
    u32::from_be_bytes(b[at..at + 4].try_into().unwrap())
}

/// The header and load commands of a thin 64-bit Mach-O file.
fn mach_o(b: &[u8]) -> MachO {
    assert_eq!(u32le(b, 0), 0xfeed_facf, "a 64-bit Mach-O file");
    let (cpu, filetype, ncmds) = (u32le(b, 4), u32le(b, 12), u32le(b, 16));
    let mut m = MachO {
        cpu,
        filetype,
        platform: 0,
        minos: 0,
        dylibs: vec![],
        signature: None,
    };
    let mut at = 32;
    for _ in 0..ncmds {
        let (cmd, size) = (u32le(b, at), u32le(b, at + 4) as usize);
        match cmd {
            // LC_BUILD_VERSION
            0x32 => (m.platform, m.minos) = (u32le(b, at + 8), u32le(b, at + 12)),
            // LC_LOAD_DYLIB: the name at its offset, NUL-terminated
            0xc => {
                let name = &b[at + u32le(b, at + 8) as usize..at + size];
                let end = name.iter().position(|&c| c == 0).unwrap_or(name.len());
                m.dylibs
                    .push(String::from_utf8_lossy(&name[..end]).into_owned());
            }
            // LC_CODE_SIGNATURE
            0x1d => m.signature = Some((u32le(b, at + 8) as usize, u32le(b, at + 12) as usize)),
            _ => {}
        }
        at += size;
    }
    m
}

/// Pages of `b` whose SHA-256 differs from the ad-hoc signature's code directory (macOS on
/// Apple silicon refuses to load code whose pages do not match).
fn bad_signed_pages(b: &[u8], (off, size): (usize, usize)) -> usize {
    use sha2::Digest;
    let sb = &b[off..off + size];
    assert_eq!(u32be(sb, 0), 0xfade_0cc0, "an embedded signature");
    let cd_off = (0..u32be(sb, 8) as usize)
        .find(|i| u32be(sb, 12 + 8 * i) == 0)
        .map(|i| u32be(sb, 16 + 8 * i) as usize)
        .expect("a code directory");
    let cd = &sb[cd_off..];
    assert_eq!(u32be(cd, 0), 0xfade_0c02, "a code directory");
    let (hash_off, n_code, code_limit) = (
        u32be(cd, 16) as usize,
        u32be(cd, 28) as usize,
        u32be(cd, 32) as usize,
    );
    let (hash_size, hash_type, page) = (cd[36] as usize, cd[37], 1usize << cd[39]);
    assert_eq!((hash_size, hash_type), (32, 2), "SHA-256 page hashes");
    (0..n_code)
        .filter(|k| {
            let page_bytes = &b[k * page..((k + 1) * page).min(code_limit)];
            let want = &cd[hash_off + k * 32..hash_off + (k + 1) * 32];
            sha2::Sha256::digest(page_bytes).as_slice() != want
        })
        .count()
}

/// The macOS binaries cannot run here, so each is checked as a file: the FMI 3.0 FMUs carry a
/// thin x86-64 and a thin ARM64 dylib, the FMI 2.0 ones a universal `darwin64` dylib holding
/// those two; each is for macOS 11 or later, loads only libSystem and libiconv (on every
/// macOS), exports exactly the Linux binary's FMI functions (with Mach-O's leading `_`), and
/// the ARM64 code carries an ad-hoc signature whose page hashes match, without which Apple
/// silicon will not load it.
#[test]
fn macos_binaries_are_both_architectures_signed_and_export_the_fmi_functions() {
    let nm = tool(&["llvm-nm", "llvm-nm-14"]);
    let Some(nm) = nm else {
        let msg = "macOS FMU binary test not run: install Debian's llvm-14 (llvm-nm)";
        if std::env::var_os("ZUPT_REQUIRE_ALL_HOSTS").is_some() {
            panic!("{msg}");
        }
        eprintln!("{msg}");
        return;
    };
    // Packed only where ld64.lld and zig's stubs are at hand (`cargo xtask fmu` says so).
    let packed = std::fs::File::open(root().join("target/fmu/fmi3/ZuptEstimator.fmu"))
        .ok()
        .and_then(|f| zip::ZipArchive::new(f).ok())
        .is_some_and(|mut z| {
            z.by_name("binaries/aarch64-darwin/ZuptEstimator.dylib")
                .is_ok()
        });
    if !packed {
        let msg = "macOS FMU binary test not run: the FMUs carry no macOS binary (install Debian's lld-14, then cargo xtask fmu)";
        if std::env::var_os("ZUPT_REQUIRE_ALL_HOSTS").is_some() {
            panic!("{msg}");
        }
        eprintln!("{msg}");
        return;
    }
    let dir = common::temp_dir("cross_macos");
    // ELF's exports are its dynamic symbols; Mach-O's its external ones.
    let exports = |lib: &Path| {
        let elf = lib.extension().is_some_and(|e| e == "so");
        code_symbols(&nm, if elf { "--dynamic" } else { "--extern-only" }, lib)
    };
    for id in ["ZuptEstimator", "GaitSim"] {
        let fmu2 = root().join(format!("target/fmu/{id}.fmu"));
        let fmu3 = root().join(format!("target/fmu/fmi3/{id}.fmu"));
        let linux: Vec<String> =
            exports(&extract(&fmu2, &format!("binaries/linux64/{id}.so"), &dir))
                .into_iter()
                .map(|s| format!("_{s}"))
                .collect();
        assert!(linux.len() > 100, "{linux:?}");
        let mut thin = Vec::new();
        for (arch, cpu) in [("x86_64", 0x0100_0007), ("aarch64", 0x0100_000c)] {
            let p = extract(&fmu3, &format!("binaries/{arch}-darwin/{id}.dylib"), &dir);
            let b = std::fs::read(&p).unwrap();
            let m = mach_o(&b);
            assert_eq!(
                (m.cpu, m.filetype, m.platform),
                (cpu, 6, 1),
                "{arch}: {m:?}"
            );
            assert_eq!(m.minos, 0x000b_0000, "{arch}: macOS 11.0");
            assert_eq!(
                m.dylibs,
                ["/usr/lib/libSystem.B.dylib", "/usr/lib/libiconv.2.dylib"],
                "{arch}"
            );
            assert_eq!(exports(&p), linux, "{id} {arch}-darwin exports");
            if arch == "aarch64" {
                let sig = m.signature.expect("the ARM64 binary is signed");
                assert_eq!(bad_signed_pages(&b, sig), 0, "{id} {arch}: signature");
            }
            thin.push(b);
        }
        // The universal binary: a fat header of two slices, each a thin binary above.
        let fat = std::fs::read(extract(
            &fmu2,
            &format!("binaries/darwin64/{id}.dylib"),
            &dir,
        ))
        .unwrap();
        assert_eq!(u32be(&fat, 0), 0xcafe_babe, "a universal binary");
        assert_eq!(u32be(&fat, 4), 2, "two architectures");
        for k in 0..2 {
            let at = 8 + 20 * k;
            let (cpu, off, size) = (
                u32be(&fat, at),
                u32be(&fat, at + 8) as usize,
                u32be(&fat, at + 12) as usize,
            );
            let slice = &fat[off..off + size];
            let want = if cpu == 0x0100_0007 {
                &thin[0]
            } else {
                &thin[1]
            };
            assert!(
                slice == want.as_slice(),
                "{id} darwin64 slice of cpu {cpu:#x}"
            );
        }
    }
}
