//! Build tasks. `cargo xtask fmu` builds and packs `target/fmu/ZuptEstimator.fmu` and
//! `target/fmu/GaitSim.fmu` (FMI 2.0), `target/fmu/fmi3/{ZuptEstimator,GaitSim}.fmu` (FMI 3.0)
//! and `target/fmu/ZuptChain.ssp` (one Linux binary for all four, linked against glibc 2.28 when `cargo-zigbuild`
//! is at hand);
//! `cargo xtask model-description` rewrites the model descriptions under `modelDescription/`
//! (FMI 3.0 ones in `modelDescription/fmi3/`) from the variable tables (a test fails while the checked-in file is not current).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use zupt_fmu::variables::{table, Causality};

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

/// Build the FMU's shared library; its path. On x86-64 Linux with `cargo-zigbuild` it links
/// against glibc [`GLIBC`]; otherwise against the build machine's, with a warning.
fn build_library(root: &Path, target: &Path) -> Result<PathBuf, String> {
    let args = ["--release", "-p", "zupt-fmu", "--lib"];
    let linux64 = cfg!(all(target_os = "linux", target_arch = "x86_64"));
    if let (true, Some(zb)) = (linux64, zigbuild(root)) {
        // zig comes from the same venv (its `python-zig`); put the venv's bin first.
        let dir = zb.parent().expect("a directory").to_path_buf();
        let path = std::env::join_paths(std::iter::once(dir).chain(std::env::split_paths(
            &std::env::var_os("PATH").unwrap_or_default(),
        )))
        .map_err(|e| e.to_string())?;
        let st = Command::new(&zb)
            .arg("zigbuild")
            .args(args)
            .arg("--target")
            .arg(format!("{TARGET}.{GLIBC}"))
            .env("PATH", path)
            .current_dir(root)
            .status()
            .map_err(|e| format!("{}: {e}", zb.display()))?;
        if !st.success() {
            return Err("cargo zigbuild of zupt-fmu failed".into());
        }
        return Ok(target.join(TARGET).join("release/libzupt_fmu.so"));
    }
    eprintln!(
        "xtask: warning: cargo-zigbuild not found: the FMU binary links against this machine's glibc, not {GLIBC} (pip install cargo-zigbuild ziglang, or run scripts/test.sh)"
    );
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let st = Command::new(cargo)
        .args(["build"])
        .args(args)
        .current_dir(root)
        .status()
        .map_err(|e| e.to_string())?;
    if !st.success() {
        return Err("cargo build of zupt-fmu failed".into());
    }
    Ok(target.join("release/libzupt_fmu.so"))
}

/// The FMUs: modelIdentifier, FMI version, its checked-in model description, and that
/// description as the code generates it.
fn fmus() -> [(&'static str, Fmi, &'static str, String); 4] {
    [
        (
            "ZuptEstimator",
            Fmi::V2,
            "modelDescription/modelDescription.xml",
            zupt_fmu::variables::model_description_xml(),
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
            zupt_fmu::variables::model_description3_xml(),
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
    /// Where the FMU goes under `target/fmu`, and where its Linux binary goes inside it.
    fn dirs(self) -> (&'static str, &'static str) {
        match self {
            Fmi::V2 => ("", "binaries/linux64"),
            Fmi::V3 => ("fmi3", "binaries/x86_64-linux"),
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
fn pack() -> Result<Vec<PathBuf>, String> {
    let root = root();
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target"));
    let so = build_library(&root, &target)?;
    let bin = std::fs::read(&so).map_err(|e| format!("{}: {e}", so.display()))?;
    let out_dir = target.join("fmu");
    let mut paths = Vec::new();
    for (id, fmi, rel, generated) in fmus() {
        let (sub, bin_dir) = fmi.dirs();
        let dir = out_dir.join(sub);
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
        for (name, data) in [
            ("modelDescription.xml".to_string(), xml.into_bytes()),
            (format!("{bin_dir}/{id}.so"), bin.clone()),
            ("documentation/index.html".to_string(), doc.into_bytes()),
        ] {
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

fn main() -> ExitCode {
    let task = std::env::args().nth(1).unwrap_or_default();
    let r = match task.as_str() {
        "fmu" => pack().map(|ps| {
            for p in ps {
                println!("{}", p.display());
            }
        }),
        "model-description" => fmus().into_iter().try_for_each(|(_, _, rel, xml)| {
            let p = root().join(rel);
            if let Some(d) = p.parent() {
                std::fs::create_dir_all(d).map_err(|e| e.to_string())?;
            }
            std::fs::write(&p, xml)
                .map(|_| println!("{}", p.display()))
                .map_err(|e| e.to_string())
        }),
        _ => Err("usage: cargo xtask fmu | cargo xtask model-description".into()),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}
