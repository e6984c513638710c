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
    let src = root().join("tests/fmi_c_host/host.c");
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
    let fmu = root().join("target/fmu").join(fmu);
    let so = extract(&fmu, &format!("binaries/linux64/{id}.so"), dir);
    let dll = extract(&fmu, &format!("binaries/win64/{id}.dll"), dir);
    let arm = extract(&fmu, &format!("binaries/aarch64-linux/{id}.so"), dir);
    let linux = {
        let mut c = Command::new(dir.join("host_linux"));
        c.arg(&so).args(args);
        run(c, "linux64")
    };
    let windows = {
        let mut c = Command::new(&t.wine);
        c.arg(dir.join("host.exe"))
            .arg(&dll)
            .args(args)
            .env("WINEDEBUG", "-all")
            .env("WINEPREFIX", dir.join("wine"));
        run(c, "win64 under wine")
    };
    let aarch64 = {
        let mut c = Command::new(&t.qemu);
        c.args(["-L", "/usr/aarch64-linux-gnu"])
            .arg(dir.join("host_arm"))
            .arg(&arm)
            .args(args);
        run(c, "aarch64-linux under qemu")
    };
    [linux, windows, aarch64]
}

fn hosts(t: &Tools, dir: &Path) {
    build_host(Path::new("gcc"), &dir.join("host_linux"), &["-ldl"]);
    build_host(&t.arm_gcc, &dir.join("host_arm"), &["-ldl"]);
    build_host(&t.mingw, &dir.join("host.exe"), &[]);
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
/// x86-64 Windows (wine) and ARM64 Linux (qemu): its transcendental functions come from the
/// pure-Rust `libm` (`zupt_core::portable`), not from each platform's C library.
#[test]
fn the_estimator_gives_the_same_bits_on_every_platform() {
    let Some(t) = tools() else { return };
    let dir = common::temp_dir("cross_estimator");
    hosts(&t, &dir);
    let walk = walk_csv(&dir);
    let vr = |names: &[&str]| -> String {
        names
            .iter()
            .map(|n| {
                let v = zupt_fmu::variables::table()
                    .iter()
                    .find(|v| v.name == *n)
                    .unwrap()
                    .vr;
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
}

/// GaitSim under wine and qemu: 2,000 samples of the default walk (8 s). The ARM64 binary
/// gives the Linux bits; the Windows one runs every step but its physics (rapier's rotations
/// through the platform's `sin` and `cos`) drifts from the Linux bits after a few hundred
/// samples (docs/RESULTS.md, "The FMUs on every platform"): measured here, not hidden.
#[test]
fn gaitsim_runs_on_every_platform() {
    let Some(t) = tools() else { return };
    let dir = common::temp_dir("cross_gaitsim");
    hosts(&t, &dir);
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
        "2000".into(),
        "-".into(),
        outs.join(","),
    ];
    let [linux, windows, aarch64] = three_runs(&t, &dir, "GaitSim.fmu", "GaitSim", &args);
    assert_eq!(linux.lines().count(), 2000);
    assert_eq!(windows.lines().count(), 2000);
    assert_eq!(linux, aarch64, "aarch64-linux under qemu");
    let (worst, first) = compare(&linux, &windows);
    eprintln!(
        "GaitSim win64 against linux64: first difference at sample {first:?}, largest {worst:.3e}"
    );
    // A 16 g sensor's samples and a foot's positions: a difference of physics, not garbage.
    assert!(worst < 1.0, "{worst}");
}

/// Every binary exports the FMI 2.0 and 3.0 functions under their plain names (no stdcall
/// decoration on Windows; on x86-64 and ARM64 there is one C calling convention) and nothing
/// else, the same set on every platform.
#[test]
fn every_binary_exports_exactly_the_fmi_functions() {
    let Some(t) = tools() else { return };
    let dir = common::temp_dir("cross_exports");
    let fmu = root().join("target/fmu/ZuptEstimator.fmu");
    let nm = |tool: &Path, lib: &Path| -> Vec<String> {
        let out = Command::new(tool)
            .args(["-D", "--defined-only", "--format=posix"])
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
    };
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
