//! Build tasks. `cargo xtask fmu` builds and packs `target/fmu/ZuptEstimator.fmu` and
//! `target/fmu/GaitSim.fmu` (FMI 2.0), `target/fmu/fmi3/{ZuptEstimator,GaitSim}.fmu` (FMI 3.0)
//! and `target/fmu/ZuptChain.ssp`. One library serves all four models; each FMU carries it for
//! every platform whose toolchain is at hand (x86-64 Linux, x86-64 Windows, ARM64 Linux, x86-64
//! and ARM64 macOS, and for FMI 2.0 a universal macOS binary of both; Linux ones linked against
//! glibc 2.28 when `cargo-zigbuild` is at hand), stripped.
//! `--platforms native` builds only the build machine's; `--platforms NAME,…` the named ones
//! (FMI 2.0 or 3.0 directory names, e.g. `linux64`, `win64`, `aarch64-darwin`).
//! `cargo xtask model-description` rewrites the model descriptions under `modelDescription/`
//! (FMI 3.0 ones in `modelDescription/fmi3/`) from the variable tables (a test fails while the checked-in file is not current).

mod features;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use zupt_fmu::table;
use zupt_fmu::variables::Causality;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("workspace root")
        .to_path_buf()
}

fn documentation() -> String {
    let h = String::from(
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>ZuptEstimator</title></head><body>\n\
<h1>ZuptEstimator</h1>\n<p>ZUPT-aided foot-mounted inertial navigation (Wagner, Kohl, Gy&ouml;rfi, IEEE Access 2022) as an FMI 2.0 co-simulation FMU. \
Frames: NED navigation frame, IMU body frame. Units SI.</p>\n\
<h2>Step semantics</h2>\n<p>Step at the IMU sample period <code>sample_period</code> (s); a different communication step is refused with fmi2Error and a log line \
(<code>canHandleVariableCommunicationStepSize=false</code>). Each <code>fmi2DoStep(t, h)</code> consumes the inputs set before it as the IMU sample at time <code>t</code>. \
The outputs after the step are the estimator's latest output, bit for bit the <code>zupt_core::Navigator</code> state: they lag the inputs by <code>detector_window - 1</code> samples \
(the stance detector decides a sample when every window containing it is complete, as OpenShoe) and, at the start, by <code>alignment_samples</code> (initial roll and pitch). \
<code>samples</code> counts the samples the filter has processed. Non-finite inputs make <code>fmi2DoStep</code> return fmi2Discard with a log line; the filter is unchanged.</p>\n\
<h2>Example (fmpy)</h2>\n<pre>from fmpy import simulate_fmu\nres = simulate_fmu('ZuptEstimator.fmu', fmi_type='CoSimulation', output_interval=0.004,\n                   input=imu, start_values={'variant': 4}, output=['pos_n', 'pos_e', 'pos_d', 'samples'])</pre>\n\
<p><code>imu</code> is a structured array with fields <code>time, acc_x, acc_y, acc_z, gyro_x, gyro_y, gyro_z</code>.</p>\n<h2>Variables</h2>\n<table border=\"1\"><tr><th>vr</th><th>name</th><th>causality</th><th>unit</th><th>start</th><th>description</th></tr>\n",
    );
    h + &rows(table())
}

/// Oldest glibc the packed binary links against: RHEL 8, Ubuntu 20.04 and Debian 11 and later
/// load it.
const GLIBC: &str = "2.28";
/// The Rust target of the packed Linux binary.
const TARGET: &str = "x86_64-unknown-linux-gnu";

/// `cargo-zigbuild` (which links with zig against an older glibc): in the venv that
/// `scripts/test.sh` makes (`tests/python/requirements.txt` pins it and `ziglang`), else on
/// PATH.
fn zigbuild(root: &Path) -> Option<PathBuf> {
    let venv = root.join(".venv/bin/cargo-zigbuild");
    if venv.is_file() {
        return Some(venv);
    }
    std::env::var_os("PATH").and_then(|p| {
        std::env::split_paths(&p)
            .map(|d| d.join("cargo-zigbuild"))
            .find(|c| c.is_file())
    })
}

/// A platform the FMUs carry a binary for.
#[derive(Debug, Clone, Copy)]
struct Platform {
    /// The Rust target.
    rust: &'static str,
    /// The binary's directory in an FMI 2.0 FMU (`None`: FMI 2.0 carries it only inside the
    /// universal `darwin64` binary), and in an FMI 3.0 one.
    fmi2: Option<&'static str>,
    fmi3: &'static str,
    /// File extension of the shared library, and its name as cargo writes it.
    ext: &'static str,
    built_as: &'static str,
    /// The C linker cargo uses when `cargo-zigbuild` is not at hand (`None`: zig only), and
    /// the Debian package that has it.
    linker: Option<(&'static str, &'static str)>,
    /// Link with `cargo zigbuild` against glibc [`GLIBC`] (Linux) when it is at hand.
    glibc: bool,
    /// macOS: linked by LLVM's `ld64.lld` against the system-library stubs zig ships
    /// ([`darwin_stubs`]), for macOS [`MACOS_MIN`] and later.
    darwin: bool,
}

/// Oldest macOS the macOS binaries are built for (the first with Apple silicon).
const MACOS_MIN: &str = "11.0";

/// The FMI 2.0 directory of the universal (x86-64 + ARM64) macOS binary.
const DARWIN64: &str = "darwin64";

/// Every platform `cargo xtask fmu` builds for, the build machine's first.
const PLATFORMS: [Platform; 5] = [
    Platform {
        rust: TARGET,
        fmi2: Some("linux64"),
        fmi3: "x86_64-linux",
        ext: "so",
        built_as: "libzupt_fmu.so",
        linker: None,
        glibc: true,
        darwin: false,
    },
    Platform {
        rust: "x86_64-pc-windows-gnu",
        fmi2: Some("win64"),
        fmi3: "x86_64-windows",
        ext: "dll",
        built_as: "zupt_fmu.dll",
        linker: Some(("x86_64-w64-mingw32-gcc", "mingw-w64")),
        glibc: false,
        darwin: false,
    },
    Platform {
        rust: "aarch64-unknown-linux-gnu",
        fmi2: Some("aarch64-linux"),
        fmi3: "aarch64-linux",
        ext: "so",
        built_as: "libzupt_fmu.so",
        linker: Some(("aarch64-linux-gnu-gcc", "gcc-aarch64-linux-gnu")),
        glibc: true,
        darwin: false,
    },
    Platform {
        rust: "x86_64-apple-darwin",
        fmi2: None,
        fmi3: "x86_64-darwin",
        ext: "dylib",
        built_as: "libzupt_fmu.dylib",
        linker: Some(("ld64.lld-14", "lld-14")),
        glibc: false,
        darwin: true,
    },
    Platform {
        rust: "aarch64-apple-darwin",
        fmi2: None,
        fmi3: "aarch64-darwin",
        ext: "dylib",
        built_as: "libzupt_fmu.dylib",
        linker: Some(("ld64.lld-14", "lld-14")),
        glibc: false,
        darwin: true,
    },
];

/// The tool that joins the two macOS binaries into the universal one, and its package.
const LIPO: (&str, &str) = ("llvm-lipo-14", "llvm-14");

/// zig's text stub of macOS's libSystem (`lib/libc/darwin/libSystem.tbd` of the `ziglang`
/// package, pinned in `tests/python/requirements.txt`), found beside `cargo-zigbuild`.
fn zig_libsystem(root: &Path) -> Option<PathBuf> {
    let venv = zigbuild(root)?.parent()?.parent()?.to_path_buf();
    let lib = venv.join("lib");
    std::fs::read_dir(&lib).ok()?.flatten().find_map(|e| {
        let p = e
            .path()
            .join("site-packages/ziglang/lib/libc/darwin/libSystem.tbd");
        p.is_file().then_some(p)
    })
}

/// A link-time sysroot for macOS under `target/darwin-stubs`: zig's libSystem stub split into
/// one `.tbd` per library (`ld64.lld` of LLVM 14 reads one library per file, and only the
/// architectures it knows: `x86_64` and `arm64`, the latter added beside zig's `arm64e`),
/// `libc` and `libm` as libSystem (as on macOS), and an empty `libiconv` (Rust's standard
/// library names it, but uses none of its symbols). Link stubs only: no code of Apple's.
fn darwin_stubs(root: &Path, target: &Path) -> Result<Option<PathBuf>, String> {
    let Some(tbd) = zig_libsystem(root) else {
        return Ok(None);
    };
    let text = std::fs::read_to_string(&tbd).map_err(|e| format!("{}: {e}", tbd.display()))?;
    let sdk = target.join("darwin-stubs");
    let lib = sdk.join("usr/lib");
    std::fs::create_dir_all(lib.join("system")).map_err(|e| e.to_string())?;
    let write =
        |p: &Path, t: &str| std::fs::write(p, t).map_err(|e| format!("{}: {e}", p.display()));
    for doc in text.split("--- !tapi-tbd").filter(|d| !d.trim().is_empty()) {
        let name = doc
            .split("install-name:")
            .nth(1)
            .and_then(|r| r.split('\'').nth(1))
            .ok_or_else(|| format!("{}: a document without install-name", tbd.display()))?;
        let mut d = String::from("--- !tapi-tbd");
        d += &targets_known_to_lld(doc);
        if !d.trim_end().ends_with("...") {
            d = d.trim_end().to_string() + "\n...\n";
        }
        let file = if name == "/usr/lib/libSystem.B.dylib" {
            lib.join("libSystem.tbd")
        } else {
            sdk.join(name.trim_start_matches('/')).with_extension("tbd")
        };
        write(&file, &d)?;
    }
    let system = std::fs::read_to_string(lib.join("libSystem.tbd")).map_err(|e| e.to_string())?;
    write(&lib.join("libc.tbd"), &system)?;
    write(&lib.join("libm.tbd"), &system)?;
    write(
        &lib.join("libiconv.tbd"),
        "--- !tapi-tbd\ntbd-version:     4\ntargets:         [ x86_64-macos, arm64-macos ]\ninstall-name:    '/usr/lib/libiconv.2.dylib'\ncurrent-version: 7\n...\n",
    )?;
    Ok(Some(sdk))
}

/// Every `[ … ]` target list of a stub document with only `x86_64-macos` and `arm64-macos`
/// (the latter for `arm64e-macos`); other platforms and architectures dropped.
fn targets_known_to_lld(doc: &str) -> String {
    let mut out = String::new();
    let mut rest = doc;
    while let Some(i) = rest.find('[') {
        let Some(j) = rest[i..].find(']') else { break };
        let inner = &rest[i + 1..i + j];
        out += &rest[..i];
        let items: Vec<&str> = inner.split(',').map(str::trim).collect();
        if items
            .iter()
            .all(|x| x.contains("-macos") || x.contains("-maccatalyst"))
        {
            let mut keep = Vec::new();
            if items.contains(&"x86_64-macos") {
                keep.push("x86_64-macos");
            }
            if items.contains(&"arm64e-macos") || items.contains(&"arm64-macos") {
                keep.push("arm64-macos");
            }
            out += &format!("[ {} ]", keep.join(", "));
        } else {
            out += &rest[i..=i + j];
        }
        rest = &rest[i + j + 1..];
    }
    out + rest
}

/// Is `prog` on PATH?
fn on_path(prog: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|p| std::env::split_paths(&p).any(|d| d.join(prog).is_file()))
}

/// Is the Rust standard library of `target` installed (`rustup target add`)?
fn has_std(target: &str) -> bool {
    Command::new("rustc")
        .args(["--print", "target-libdir", "--target", target])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| PathBuf::from(String::from_utf8_lossy(&o.stdout).trim()))
        .is_some_and(|d| d.is_dir() && std::fs::read_dir(&d).is_ok_and(|mut e| e.next().is_some()))
}

/// Build the FMU's shared library for `p`, stripped; its path. Linux binaries link against
/// glibc [`GLIBC`] with `cargo-zigbuild` where it is at hand; otherwise against the build
/// machine's (with a warning) or, for another architecture, the cross linker's. `Ok(None)`:
/// the toolchain for `p` is missing (said on stderr, with the command that installs it).
fn build_library(root: &Path, target: &Path, p: &Platform) -> Result<Option<PathBuf>, String> {
    // `zupt-fmu` is an rlib for the crates that link it (xtask, the tests); the FMU's cdylib
    // is asked for here only. A `["cdylib", "rlib"]` crate would make every build that links
    // it compile its dependencies twice over (machine code and LTO bitcode), and differently
    // from the CLI's and the wheel's builds, which could then not share them.
    let args = [
        "--release",
        "-p",
        "zupt-fmu",
        "--lib",
        "--crate-type",
        "cdylib",
    ];
    let native = p.rust == TARGET && cfg!(all(target_os = "linux", target_arch = "x86_64"));
    if !native && !has_std(p.rust) {
        eprintln!("xtask: warning: no Rust standard library for {}: the FMUs carry no {} binary (rustup target add {})", p.rust, p.fmi3, p.rust);
        return Ok(None);
    }
    // Stripped: the symbols of a release build are most of its size.
    let strip = ("CARGO_PROFILE_RELEASE_STRIP", "symbols");
    if p.darwin {
        return build_darwin(root, target, p, &args, strip);
    }
    let zb = zigbuild(root).filter(|_| p.glibc);
    if let Some(zb) = zb {
        // zig comes from the same venv (its `python-zig`); put the venv's bin first.
        let dir = zb.parent().expect("a directory").to_path_buf();
        let path = std::env::join_paths(std::iter::once(dir).chain(std::env::split_paths(
            &std::env::var_os("PATH").unwrap_or_default(),
        )))
        .map_err(|e| e.to_string())?;
        let st = Command::new(&zb)
            .arg("rustc")
            .args(args)
            .arg("--target")
            .arg(format!("{}.{GLIBC}", p.rust))
            .env("PATH", path)
            .env(strip.0, strip.1)
            .current_dir(root)
            .status()
            .map_err(|e| format!("{}: {e}", zb.display()))?;
        if !st.success() {
            return Err(format!(
                "cargo zigbuild rustc of zupt-fmu for {} failed",
                p.rust
            ));
        }
        return Ok(Some(target.join(p.rust).join("release").join(p.built_as)));
    }
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut c = Command::new(cargo);
    c.arg("rustc")
        .args(args)
        .env(strip.0, strip.1)
        .current_dir(root);
    let out = if native {
        eprintln!(
            "xtask: warning: cargo-zigbuild not found: the FMU binary links against this machine's glibc, not {GLIBC} (pip install cargo-zigbuild ziglang, or run scripts/test.sh)"
        );
        target.join("release").join(p.built_as)
    } else {
        let Some((linker, _)) = p.linker.filter(|(l, _)| on_path(l)) else {
            let (l, pkg) = p.linker.unwrap_or(("zig", "ziglang"));
            eprintln!(
                "xtask: warning: no {l}: the FMUs carry no {} binary (apt install {pkg})",
                p.fmi3
            );
            return Ok(None);
        };
        let var = format!(
            "CARGO_TARGET_{}_LINKER",
            p.rust.to_uppercase().replace('-', "_")
        );
        c.arg("--target").arg(p.rust).env(var, linker);
        target.join(p.rust).join("release").join(p.built_as)
    };
    let st = c.status().map_err(|e| e.to_string())?;
    if !st.success() {
        return Err(format!("cargo rustc of zupt-fmu for {} failed", p.rust));
    }
    Ok(Some(out))
}

/// Build the macOS library for `p` with `ld64.lld` (LLVM's linker, which honours the export
/// list rustc gives it: zig's own Mach-O linker exports every Rust symbol) against
/// [`darwin_stubs`]. `Ok(None)`: the linker or zig's stubs are missing (said on stderr).
fn build_darwin(
    root: &Path,
    target: &Path,
    p: &Platform,
    args: &[&str],
    strip: (&str, &str),
) -> Result<Option<PathBuf>, String> {
    let Some((linker, _)) = p.linker.filter(|(l, _)| on_path(l)) else {
        let (l, pkg) = p.linker.unwrap_or(("ld64.lld", "lld"));
        eprintln!(
            "xtask: warning: no {l}: the FMUs carry no {} binary (apt install {pkg})",
            p.fmi3
        );
        return Ok(None);
    };
    let Some(sdk) = darwin_stubs(root, target)? else {
        eprintln!(
            "xtask: warning: no zig libSystem stub beside cargo-zigbuild: the FMUs carry no {} binary (pip install -r tests/python/requirements.txt into .venv, as scripts/test.sh does)",
            p.fmi3
        );
        return Ok(None);
    };
    let sdk = sdk
        .to_str()
        .filter(|s| !s.contains(char::is_whitespace))
        .ok_or_else(|| {
            format!(
                "{}: the macOS link stubs need a target directory whose path has no spaces",
                sdk.display()
            )
        })?;
    let up = p.rust.to_uppercase().replace('-', "_");
    let flags = format!(
        "-C linker-flavor=ld64.lld -C link-arg=-syslibroot -C link-arg={sdk} -C link-arg=-install_name -C link-arg=@rpath/{}",
        p.built_as
    );
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let st = Command::new(cargo)
        .arg("rustc")
        .args(args)
        .arg("--target")
        .arg(p.rust)
        .env(format!("CARGO_TARGET_{up}_LINKER"), linker)
        .env(format!("CARGO_TARGET_{up}_RUSTFLAGS"), flags)
        .env("MACOSX_DEPLOYMENT_TARGET", MACOS_MIN)
        .env(strip.0, strip.1)
        .current_dir(root)
        .status()
        .map_err(|e| e.to_string())?;
    if !st.success() {
        return Err(format!("cargo rustc of zupt-fmu for {} failed", p.rust));
    }
    Ok(Some(target.join(p.rust).join("release").join(p.built_as)))
}

/// The universal macOS binary of the x86-64 and ARM64 ones (`llvm-lipo`), for FMI 2.0's
/// `darwin64`; `Ok(None)` when the tool is missing (said on stderr).
fn universal(target: &Path, x86: &[u8], arm: &[u8]) -> Result<Option<Vec<u8>>, String> {
    let (lipo, pkg) = LIPO;
    if !on_path(lipo) {
        eprintln!("xtask: warning: no {lipo}: the FMI 2.0 FMUs carry no {DARWIN64} binary (apt install {pkg})");
        return Ok(None);
    }
    let dir = target.join("darwin-universal");
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let (a, b, u) = (
        dir.join("x86_64.dylib"),
        dir.join("arm64.dylib"),
        dir.join("universal.dylib"),
    );
    std::fs::write(&a, x86).map_err(|e| e.to_string())?;
    std::fs::write(&b, arm).map_err(|e| e.to_string())?;
    let st = Command::new(lipo)
        .arg("-create")
        .arg(&a)
        .arg(&b)
        .arg("-output")
        .arg(&u)
        .status()
        .map_err(|e| format!("{lipo}: {e}"))?;
    if !st.success() {
        return Err(format!("{lipo} -create failed"));
    }
    std::fs::read(&u)
        .map(Some)
        .map_err(|e| format!("{}: {e}", u.display()))
}

/// The FMUs: modelIdentifier, FMI version, its checked-in model description, and that
/// description as the code generates it.
fn fmus() -> [(&'static str, Fmi, &'static str, String); 4] {
    [
        (
            "ZuptEstimator",
            Fmi::V2,
            "modelDescription/modelDescription.xml",
            zupt_fmu::model_description_xml(),
        ),
        (
            "GaitSim",
            Fmi::V2,
            "modelDescription/GaitSim.xml",
            zupt_fmu::gaitsim::model_description_xml(),
        ),
        (
            "ZuptEstimator",
            Fmi::V3,
            "modelDescription/fmi3/ZuptEstimator.xml",
            zupt_fmu::model_description3_xml(),
        ),
        (
            "GaitSim",
            Fmi::V3,
            "modelDescription/fmi3/GaitSim.xml",
            zupt_fmu::gaitsim::model_description3_xml(),
        ),
    ]
}

/// FMI version of a packed FMU.
#[derive(Clone, Copy, PartialEq)]
enum Fmi {
    V2,
    V3,
}

impl Fmi {
    /// Where the FMU goes under `target/fmu`.
    fn dir(self) -> &'static str {
        match self {
            Fmi::V2 => "",
            Fmi::V3 => "fmi3",
        }
    }

    /// Where `p`'s binary goes inside the FMU; `None`: this version does not carry it alone.
    fn binaries(self, p: &Platform) -> Option<String> {
        match self {
            Fmi::V2 => p.fmi2.map(|d| format!("binaries/{d}")),
            Fmi::V3 => Some(format!("binaries/{}", p.fmi3)),
        }
    }
}

fn gaitsim_documentation() -> String {
    let h = String::from(
        "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>GaitSim</title></head><body>\n\
<h1>GaitSim</h1>\n<p>A simulated foot-mounted IMU: the rapier3d foot of zupt-gait-sim and its IMU error model, as <code>zupt simulate</code>. \
At fmi2ExitInitializationMode the walk starts and its first sample is made; each <code>fmi2DoStep</code> at <code>sample_period</code> steps the physics to the next IMU sample, so memory stays flat in the walk's length (a restored FMU state replays the walk to its sample at its next step). \
For the same parameters its samples are bit for bit those of <code>zupt simulate --rate 1/sample_period</code>'s imu.csv. \
Outputs: <code>acc_x..gyro_z</code> (m/s&sup2;, rad/s, IMU body frame, the ZuptEstimator's input names) and the truth (NED).</p>\n\
<table border=\"1\"><tr><th>vr</th><th>name</th><th>causality</th><th>unit</th><th>start</th><th>description</th></tr>\n",
    );
    h + &rows(&zupt_fmu::gaitsim::variables())
}

/// The documentation's table rows of `vars`, and the end of the page.
fn rows(vars: &[zupt_fmu::variables::Variable]) -> String {
    let mut h = String::new();
    for v in vars {
        let c = match v.causality {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
        };
        h += &format!(
            "<tr><td>{}</td><td>{}</td><td>{c}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            v.vr,
            v.name,
            v.unit.unwrap_or(""),
            v.start.clone().unwrap_or_default(),
            v.description.replace('<', "&lt;")
        );
    }
    h + "</table></body></html>\n"
}

/// Build the library once and pack `target/fmu/{ZuptEstimator,GaitSim}.fmu` from it (one
/// binary serves both models, chosen by GUID); the paths.
fn pack(platforms: Platforms) -> Result<Vec<PathBuf>, String> {
    let root = root();
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    // Every platform, or the first only (`--platforms native`); a missing toolchain fails
    // the build under ZUPT_REQUIRE_ALL_PLATFORMS=1 (CI), and is a warning otherwise.
    let require = std::env::var_os("ZUPT_REQUIRE_ALL_PLATFORMS").is_some_and(|v| v == "1");
    let mut bins: Vec<(Platform, Vec<u8>)> = Vec::new();
    for p in PLATFORMS.iter().filter(|p| platforms.wants(p)) {
        match build_library(&root, &target, p)? {
            Some(so) => {
                let bin = std::fs::read(&so).map_err(|e| format!("{}: {e}", so.display()))?;
                bins.push((*p, bin));
            }
            None if require => {
                return Err(format!(
                    "ZUPT_REQUIRE_ALL_PLATFORMS=1 and the toolchain for {} is missing (above)",
                    p.rust
                ))
            }
            None => {}
        }
    }
    let darwin = |arch: &str| {
        bins.iter()
            .find(|(p, _)| p.darwin && p.rust.starts_with(arch))
            .map(|b| &b.1)
    };
    let darwin64 = match (darwin("x86_64"), darwin("aarch64")) {
        (Some(x), Some(a)) if platforms.wants_name(DARWIN64) => universal(&target, x, a)?,
        _ => None,
    };
    let out_dir = target.join("fmu");
    let mut paths = Vec::new();
    for (id, fmi, rel, generated) in fmus() {
        let dir = out_dir.join(fmi.dir());
        std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
        let xml_path = root.join(rel);
        let xml = std::fs::read_to_string(&xml_path)
            .map_err(|e| format!("{}: {e}", xml_path.display()))?;
        if xml != generated {
            return Err(format!(
                "{} is not current: run `cargo xtask model-description`",
                xml_path.display()
            ));
        }
        let mut doc = if id == "GaitSim" {
            gaitsim_documentation()
        } else {
            documentation()
        };
        if fmi == Fmi::V3 {
            doc = doc.replace("FMI 2.0", "FMI 3.0").replace("fmi2", "fmi3");
        }
        let fmu = dir.join(format!("{id}.fmu"));
        let f = std::fs::File::create(&fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
        let mut z = zip::ZipWriter::new(f);
        let opt = zip::write::SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated);
        let mut files = vec![("modelDescription.xml".to_string(), xml.into_bytes())];
        for (p, bin) in &bins {
            if let Some(dir) = fmi.binaries(p) {
                files.push((format!("{dir}/{id}.{}", p.ext), bin.clone()));
            }
        }
        if let (Fmi::V2, Some(bin)) = (fmi, &darwin64) {
            files.push((format!("binaries/{DARWIN64}/{id}.dylib"), bin.clone()));
        }
        files.push(("documentation/index.html".to_string(), doc.into_bytes()));
        for (name, data) in files {
            z.start_file(name, opt).map_err(|e| e.to_string())?;
            z.write_all(&data).map_err(|e| e.to_string())?;
        }
        z.finish().map_err(|e| e.to_string())?;
        paths.push(fmu);
    }
    paths.push(pack_ssp(&out_dir)?);
    Ok(paths)
}

/// The name of `ZuptChain.ssp`'s parameter set. Both components' `.ssv` files carry it, so a
/// host that applies parameter sets by name (Ecos: `init(parameter_set="ZuptChain")`) applies
/// both with one name; libcosim applies every binding itself.
const PARAMETER_SET: &str = "ZuptChain";

/// The parameter set of `ZuptChain.ssp`: the estimator as `zupt run --input DIR --variant 4`
/// configures it for a simulated walk, GaitSim at its defaults (name, type, value).
const CHAIN_PARAMETERS: [(&str, &str, &str); 5] = [
    ("GaitSim.seed", "Integer", "1"),
    ("GaitSim.sample_period", "Real", "0.004"),
    ("ZuptEstimator.variant", "Integer", "4"),
    ("ZuptEstimator.sample_period", "Real", "0.004"),
    ("ZuptEstimator.gravity", "Real", "9.80665"),
];

/// `target/fmu/ZuptChain.ssp`: an SSP 1.0 system of GaitSim's IMU outputs connected to the
/// estimator's inputs, with the two FMUs and a parameter set as resources.
fn pack_ssp(out_dir: &Path) -> Result<PathBuf, String> {
    let imu = ["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"];
    let conn = |name: &str, kind: &str, ty: &str| {
        format!("          <ssd:Connector name=\"{name}\" kind=\"{kind}\"><ssc:{ty}/></ssd:Connector>\n")
    };
    let mut x = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" version=\"1.0\" name=\"ZuptChain\">\n  <ssd:System name=\"ZuptChain\" description=\"GaitSim's IMU samples into ZuptEstimator\">\n    <ssd:Elements>\n      <ssd:Component name=\"GaitSim\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/GaitSim.fmu\">\n        <ssd:Connectors>\n",
    );
    for n in imu {
        x += &conn(n, "output", "Real");
    }
    for n in ["true_pos_n", "true_pos_e", "true_pos_d"] {
        x += &conn(n, "output", "Real");
    }
    x += "        </ssd:Connectors>\n        <ssd:ParameterBindings>\n          <ssd:ParameterBinding source=\"resources/GaitSim.ssv\"/>\n        </ssd:ParameterBindings>\n      </ssd:Component>\n      <ssd:Component name=\"ZuptEstimator\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/ZuptEstimator.fmu\">\n        <ssd:Connectors>\n";
    for n in imu {
        x += &conn(n, "input", "Real");
    }
    for n in ["pos_n", "pos_e", "pos_d"] {
        x += &conn(n, "output", "Real");
    }
    x += &conn("samples", "output", "Integer");
    x += "        </ssd:Connectors>\n        <ssd:ParameterBindings>\n          <ssd:ParameterBinding source=\"resources/ZuptEstimator.ssv\"/>\n        </ssd:ParameterBindings>\n      </ssd:Component>\n    </ssd:Elements>\n    <ssd:Connections>\n";
    for n in imu {
        x += &format!("      <ssd:Connection startElement=\"GaitSim\" startConnector=\"{n}\" endElement=\"ZuptEstimator\" endConnector=\"{n}\"/>\n");
    }
    x += "    </ssd:Connections>\n  </ssd:System>\n  <ssd:DefaultExperiment startTime=\"0.0\" stopTime=\"14.9\"/>\n</ssd:SystemStructureDescription>\n";
    let ssv = |component: &str| {
        let mut v = format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"{PARAMETER_SET}\">\n  <ssv:Parameters>\n"
        );
        for (n, ty, val) in CHAIN_PARAMETERS {
            if let Some(p) = n.strip_prefix(component).and_then(|r| r.strip_prefix('.')) {
                v += &format!(
                    "    <ssv:Parameter name=\"{p}\"><ssv:{ty} value=\"{val}\"/></ssv:Parameter>\n"
                );
            }
        }
        v + "  </ssv:Parameters>\n</ssv:ParameterSet>\n"
    };
    let ssp = out_dir.join("ZuptChain.ssp");
    let f = std::fs::File::create(&ssp).map_err(|e| format!("{}: {e}", ssp.display()))?;
    let mut z = zip::ZipWriter::new(f);
    let opt = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let read = |n: &str| {
        let p = out_dir.join(n);
        std::fs::read(&p).map_err(|e| format!("{}: {e}", p.display()))
    };
    for (name, data) in [
        ("SystemStructure.ssd", x.into_bytes()),
        ("resources/GaitSim.ssv", ssv("GaitSim").into_bytes()),
        (
            "resources/ZuptEstimator.ssv",
            ssv("ZuptEstimator").into_bytes(),
        ),
        ("resources/GaitSim.fmu", read("GaitSim.fmu")?),
        ("resources/ZuptEstimator.fmu", read("ZuptEstimator.fmu")?),
    ] {
        z.start_file(name, opt).map_err(|e| e.to_string())?;
        z.write_all(&data).map_err(|e| e.to_string())?;
    }
    z.finish().map_err(|e| e.to_string())?;
    Ok(ssp)
}

/// Which platforms `cargo xtask fmu` builds for.
#[derive(Debug, Clone, PartialEq)]
enum Platforms {
    /// Every one of [`PLATFORMS`] whose toolchain is at hand (the default).
    All,
    /// The build machine's only: the quick loop while working on the FMU.
    Native,
    /// The named ones: FMI 2.0 or 3.0 binary directories (`darwin64` builds both macOS
    /// binaries and packs the universal one only).
    Named(Vec<String>),
}

impl Platforms {
    fn parse(mut args: impl Iterator<Item = String>) -> Result<Platforms, String> {
        let names: Vec<&str> = PLATFORMS
            .iter()
            .flat_map(|p| p.fmi2.into_iter().chain([p.fmi3]))
            .chain([DARWIN64])
            .collect();
        match (args.next().as_deref(), args.next().as_deref()) {
            (None, _) => Ok(Platforms::All),
            (Some("--platforms"), Some("all")) => Ok(Platforms::All),
            (Some("--platforms"), Some("native")) => Ok(Platforms::Native),
            (Some("--platforms"), Some(list)) => {
                let v: Vec<String> = list.split(',').map(str::to_string).collect();
                match v.iter().find(|n| !names.contains(&n.as_str())) {
                    Some(bad) => Err(format!(
                        "cargo xtask fmu --platforms: unknown platform {bad}: all, native, or a list of {}",
                        names.join(", ")
                    )),
                    None => Ok(Platforms::Named(v)),
                }
            }
            (a, b) => Err(format!(
                "cargo xtask fmu: unexpected {} {}: --platforms all|native|NAME,…",
                a.unwrap_or(""),
                b.unwrap_or("")
            )),
        }
    }

    /// Is `p` built?
    fn wants(&self, p: &Platform) -> bool {
        match self {
            Platforms::All => true,
            Platforms::Native => p.rust == PLATFORMS[0].rust,
            Platforms::Named(_) => {
                p.fmi2.is_some_and(|d| self.wants_name(d))
                    || self.wants_name(p.fmi3)
                    || (p.darwin && self.wants_name(DARWIN64))
            }
        }
    }

    /// Is the binary directory `name` packed?
    fn wants_name(&self, name: &str) -> bool {
        match self {
            Platforms::All => true,
            Platforms::Native => false,
            Platforms::Named(v) => v.iter().any(|n| n == name),
        }
    }
}

fn main() -> ExitCode {
    let task = std::env::args().nth(1).unwrap_or_default();
    let r = match task.as_str() {
        "fmu" => Platforms::parse(std::env::args().skip(2))
            .and_then(pack)
            .map(|ps| {
                for p in ps {
                    println!("{}", p.display());
                }
            }),
        // The build machine's FMU library exactly as `fmu` ships it (the same command, so a
        // second build after `fmu` is a no-op): what the Rust host tests load.
        "native-lib" => {
            let root = root();
            let target = std::env::var_os("CARGO_TARGET_DIR")
                .map(PathBuf::from)
                .unwrap_or_else(|| root.join("target"));
            build_library(&root, &target, &PLATFORMS[0]).and_then(|so| match so {
                Some(so) => {
                    println!("{}", so.display());
                    Ok(())
                }
                None => Err(format!("no toolchain for {}", PLATFORMS[0].rust)),
            })
        }
        "model-description" => fmus().into_iter().try_for_each(|(_, _, rel, xml)| {
            let p = root().join(rel);
            if let Some(d) = p.parent() {
                std::fs::create_dir_all(d).map_err(|e| e.to_string())?;
            }
            std::fs::write(&p, xml)
                .map(|_| println!("{}", p.display()))
                .map_err(|e| e.to_string())
        }),
        _ => Err(
            "usage: cargo xtask fmu [--platforms all|native|NAME,…] | cargo xtask native-lib | cargo xtask model-description"
                .into(),
        ),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}
