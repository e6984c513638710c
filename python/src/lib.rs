//! `zupt._zupt`: the Python extension of the wheel `zupt`, a thin layer over
//! [`zupt::engine`] (which knows nothing of Python). The Python package `zupt` wraps it with
//! NumPy arrays, `warnings` and docstrings.

use std::path::PathBuf;
use std::str::FromStr;

use pyo3::create_exception;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyBytes, PyDict};

use zupt::engine::{self, Estimator, Input, Outputs, Plan};
use zupt_core::input::InputSpec;

create_exception!(
    _zupt,
    ZuptError,
    PyException,
    "Every error of zupt; the message names the file, line and field, or the argument."
);
create_exception!(
    _zupt,
    InputError,
    ZuptError,
    "The input could not be read, or is wrong (file, line, field)."
);
create_exception!(
    _zupt,
    ConfigError,
    ZuptError,
    "A configuration (TOML file or argument) is invalid."
);
create_exception!(
    _zupt,
    EstimatorError,
    ZuptError,
    "The estimator failed on the input (a covariance that is no longer positive definite)."
);

/// The Python exception of a zupt error, with the CLI's message.
fn to_py(e: zupt::error::Error) -> PyErr {
    use zupt::error::Error as E;
    let msg = e.to_string();
    let config = |c: &zupt_core::Error| match c {
        zupt_core::Error::Config { .. } => true,
        zupt_core::Error::Parse { path, .. } => path.extension().is_some_and(|x| x == "toml"),
        _ => false,
    };
    match &e {
        E::Estimator { .. } => EstimatorError::new_err(msg),
        E::Core(c) if config(c) => ConfigError::new_err(msg),
        _ => InputError::new_err(msg),
    }
}

/// An optional argument parsed as the CLI parses its flag.
fn parse<T: FromStr>(name: &str, v: Option<&str>) -> PyResult<Option<T>>
where
    T::Err: std::fmt::Display,
{
    v.map(|s| T::from_str(s).map_err(|e| PyValueError::new_err(format!("{name}={s:?}: {e}"))))
        .transpose()
}

/// The trajectory rows of `outs` as a Python `bytes` (little-endian f64, [`zupt::trajectory::CSV_HEADER`]'s
/// columns), written in place.
fn trajectory_bytes<'py>(
    py: Python<'py>,
    outs: &[zupt_core::Output],
) -> PyResult<Bound<'py, PyByteArray>> {
    const ROW: usize = 21 * 8;
    // A bytearray: NumPy takes it as a writable array without a copy.
    PyByteArray::new_with(py, outs.len() * ROW, |buf| {
        for (o, chunk) in outs.iter().zip(buf.chunks_exact_mut(ROW)) {
            for (x, b) in zupt::trajectory::values_of(o)
                .iter()
                .zip(chunk.chunks_exact_mut(8))
            {
                b.copy_from_slice(&x.to_le_bytes());
            }
        }
        Ok(())
    })
}

/// The input declarations of `run` and `read`, as the CLI's flags of the same names.
struct Declared<'a> {
    columns: Option<&'a str>,
    acc_unit: Option<&'a str>,
    gyro_unit: Option<&'a str>,
    time_unit: Option<&'a str>,
    axes: Option<&'a str>,
    rate_hz: Option<f64>,
    fill_gaps_s: Option<f64>,
    skip_rows: usize,
    comment: Option<&'a str>,
}

impl Declared<'_> {
    /// Parsed as the CLI parses them.
    fn spec(&self) -> PyResult<InputSpec> {
        let d = InputSpec::default();
        Ok(InputSpec {
            columns: parse("columns", self.columns)?,
            acc_unit: parse("acc_unit", self.acc_unit)?.unwrap_or(d.acc_unit),
            gyro_unit: parse("gyro_unit", self.gyro_unit)?.unwrap_or(d.gyro_unit),
            time_unit: parse("time_unit", self.time_unit)?.unwrap_or(d.time_unit),
            axes: parse("axes", self.axes)?.unwrap_or(d.axes),
            rate_hz: self.rate_hz,
            fill_gaps_s: self.fill_gaps_s,
            skip_rows: self.skip_rows,
            comment: self.comment.map(str::to_string),
            ..d
        })
    }
}

/// Little-endian `f64`s from bytes (a trailing partial value is dropped).
fn floats(b: &[u8]) -> Vec<f64> {
    b.chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")))
        .collect()
}

/// The little-endian bytes of rows of numbers.
fn rows_bytes<const N: usize>(rows: impl Iterator<Item = [f64; N]>) -> Vec<u8> {
    let mut out = Vec::new();
    for r in rows {
        for x in r {
            out.extend_from_slice(&x.to_le_bytes());
        }
    }
    out
}

/// A delimited text of samples `t_s,ax,ay,az,gx,gy,gz` from little-endian `f64` bytes (`t`:
/// n values, `acc` and `gyro`: n × 3, row-major), numbers shortest round-trip.
fn samples_csv(t: &[u8], acc: &[u8], gyro: &[u8]) -> PyResult<Vec<u8>> {
    let (t, a, g) = (floats(t), floats(acc), floats(gyro));
    if a.len() != 3 * t.len() || g.len() != 3 * t.len() {
        return Err(PyValueError::new_err(format!(
            "acc and gyro need 3 columns for each of the {} times (have {} and {} values)",
            t.len(),
            a.len(),
            g.len()
        )));
    }
    let mut out = Vec::with_capacity(24 * 7 * t.len() + 32);
    out.extend_from_slice(b"t_s,ax,ay,az,gx,gy,gz\n");
    let mut num = zmij::Buffer::new();
    for k in 0..t.len() {
        let row = [
            t[k],
            a[3 * k],
            a[3 * k + 1],
            a[3 * k + 2],
            g[3 * k],
            g[3 * k + 1],
            g[3 * k + 2],
        ];
        for (i, x) in row.iter().enumerate() {
            // Shortest round-trip: the reader gets the very f64 back.
            out.extend_from_slice(num.format(*x).as_bytes());
            out.push(if i == 6 { b'\n' } else { b',' });
        }
    }
    Ok(out)
}

/// Run the estimator, as `zupt run`; see the Python package's `zupt.run`.
#[pyfunction]
#[pyo3(signature = (
    path=None, *, samples=None, format=None, variant=None, stance=None, threshold=None,
    window=None, smooth=false, config=None, height_hold=None, gyro_bias=None, rate_hz=None,
    fill_gaps_s=None,
    acc_unit=None, gyro_unit=None, time_unit=None, axes=None, columns=None, skip_rows=0,
    comment=None, max_stance_gap_s=engine::MAX_STANCE_GAP_S
))]
#[allow(clippy::type_complexity)]
fn run<'py>(
    py: Python<'py>,
    path: Option<PathBuf>,
    samples: Option<(Vec<u8>, Vec<u8>, Vec<u8>)>,
    format: Option<&str>,
    variant: Option<u8>,
    stance: Option<&str>,
    threshold: Option<f64>,
    window: Option<usize>,
    smooth: bool,
    config: Option<PathBuf>,
    height_hold: Option<&str>,
    gyro_bias: Option<&str>,
    rate_hz: Option<f64>,
    fill_gaps_s: Option<f64>,
    acc_unit: Option<&str>,
    gyro_unit: Option<&str>,
    time_unit: Option<&str>,
    axes: Option<&str>,
    columns: Option<&str>,
    skip_rows: usize,
    comment: Option<&str>,
    max_stance_gap_s: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let input = match (path, samples) {
        (Some(p), None) => Input::classify(&p, parse("format", format)?),
        (None, Some((t, a, g))) => Input::Bytes {
            label: PathBuf::from("<samples>"),
            bytes: samples_csv(&t, &a, &g)?,
        },
        _ => {
            return Err(PyValueError::new_err(
                "give a path or samples, one of the two",
            ))
        }
    };
    let plan = Plan {
        input,
        format: parse("format", format)?,
        spec: Declared {
            columns,
            acc_unit,
            gyro_unit,
            time_unit,
            axes,
            rate_hz,
            fill_gaps_s,
            skip_rows,
            comment,
        }
        .spec()?,
        estimator: Estimator {
            variant,
            config_file: config,
            detector: parse("stance", stance)?,
            threshold,
            window,
            openshoe_bias_zeroing: false,
            height_hold: parse("height_hold", height_hold)?,
            gyro_bias: parse("gyro_bias", gyro_bias)?,
            filter_noise: None,
            smooth,
        },
        outputs: Outputs {
            keep_trajectory: true,
            ..Outputs::default()
        },
        max_stance_gap_s,
    };
    // The estimator runs without the GIL: other Python threads go on meanwhile.
    let (report, notes) = py
        .detach(|| -> zupt::error::Result<_> {
            engine::check_outputs(&plan)?;
            let loaded = engine::prepare(&plan)?;
            let cfg = engine::config(&plan, &loaded)?;
            let report = engine::run_loaded(&plan, &loaded, cfg)?;
            Ok((report, loaded.prepared.notes.clone()))
        })
        .map_err(to_py)?;
    let traj = trajectory_bytes(py, &report.trajectory)?;
    let strides = rows_bytes(report.strides.iter().map(|s| s.values()));
    let out = PyDict::new(py);
    out.set_item("trajectory", traj)?;
    out.set_item("strides", PyBytes::new(py, &strides))?;
    out.set_item("summary", report.summary.to_json().to_string())?;
    out.set_item("notes", notes)?;
    out.set_item(
        "config",
        toml_text(&report.config).map_err(PyValueError::new_err)?,
    )?;
    Ok(out)
}

/// The configuration as TOML.
fn toml_text(cfg: &zupt_core::Config) -> Result<String, String> {
    zupt::engine::config_toml(cfg).map_err(|e| e.to_string())
}

/// The trajectory's and the strides' column names, in their CSV order.
#[pyfunction]
fn columns() -> (Vec<&'static str>, Vec<&'static str>) {
    (
        zupt::trajectory::CSV_HEADER.split(',').collect(),
        zupt_core::strides::STRIDE_CSV_HEADER.split(',').collect(),
    )
}

/// Read and check a recording as `zupt run` does, without running the estimator.
#[pyfunction]
#[pyo3(signature = (
    path, *, format=None, rate_hz=None, fill_gaps_s=None, acc_unit=None, gyro_unit=None,
    time_unit=None, axes=None, columns=None, skip_rows=0, comment=None
))]
fn read<'py>(
    py: Python<'py>,
    path: PathBuf,
    format: Option<&str>,
    rate_hz: Option<f64>,
    fill_gaps_s: Option<f64>,
    acc_unit: Option<&str>,
    gyro_unit: Option<&str>,
    time_unit: Option<&str>,
    axes: Option<&str>,
    columns: Option<&str>,
    skip_rows: usize,
    comment: Option<&str>,
) -> PyResult<Bound<'py, PyDict>> {
    let format = parse("format", format)?;
    let plan = Plan {
        format,
        spec: Declared {
            columns,
            acc_unit,
            gyro_unit,
            time_unit,
            axes,
            rate_hz,
            fill_gaps_s,
            skip_rows,
            comment,
        }
        .spec()?,
        ..Plan::new(Input::classify(&path, format))
    };
    let (all, notes, warnings, label) = py
        .detach(|| -> zupt::error::Result<_> {
            let loaded = engine::prepare(&plan)?;
            let all = loaded.prepared.collect()?;
            Ok((
                all,
                loaded.prepared.notes.clone(),
                // The reader's and pass 2's (samples filled, a forced time base over a jump).
                loaded.prepared.all_warnings(&loaded.label),
                loaded.label,
            ))
        })
        .map_err(to_py)?;
    let out = PyDict::new(py);
    out.set_item(
        "samples",
        PyBytes::new(
            py,
            &rows_bytes(all.samples.iter().map(|s| {
                let (a, g) = (s.acc_m_s2, s.gyro_rad_s);
                [s.t_s, a.x, a.y, a.z, g.x, g.y, g.z]
            })),
        ),
    )?;
    if let Some(st) = &all.stance {
        out.set_item("stance", st.clone())?;
    }
    if let Some(tr) = &all.truth_pos_m {
        out.set_item(
            "truth",
            PyBytes::new(py, &rows_bytes(tr.iter().map(|p| [p.x, p.y, p.z]))),
        )?;
    }
    out.set_item("notes", notes)?;
    out.set_item("warnings", warnings)?;
    out.set_item("label", label)?;
    Ok(out)
}

/// Simulate a walk and its IMU in memory, as `zupt simulate` does.
#[pyfunction]
#[pyo3(signature = (
    *, scenario="rectangle", imu="bmi085", seed=1, harshness=None, rate_hz=None, strides=None,
    speed=None, gait="walk", foot_motion="planar", physics="multi-rate", mount_tilt_deg=None
))]
fn simulate<'py>(
    py: Python<'py>,
    scenario: &str,
    imu: &str,
    seed: u64,
    harshness: Option<f64>,
    rate_hz: Option<f64>,
    strides: Option<usize>,
    speed: Option<f64>,
    gait: &str,
    foot_motion: &str,
    physics: &str,
    mount_tilt_deg: Option<(f64, f64, f64)>,
) -> PyResult<Bound<'py, PyDict>> {
    let mount_tilt = mount_tilt_deg
        .map(|(r, p, y)| format!("{r:?},{p:?},{y:?}").parse::<zupt::simulate::MountTilt>())
        .transpose()
        .map_err(|e| PyValueError::new_err(format!("mount_tilt_deg: {e}")))?;
    let args = zupt::simulate::SimArgs {
        scenario: parse("scenario", Some(scenario))?.unwrap_or_default(),
        imu: imu.to_string(),
        harshness,
        rate: rate_hz,
        seed,
        strides,
        riser: None,
        steps: None,
        speed,
        gait: parse("gait", Some(gait))?.expect("given"),
        foot_motion: parse("foot_motion", Some(foot_motion))?.expect("given"),
        physics: parse("physics", Some(physics))?.expect("given"),
        mount_tilt,
        out: PathBuf::new(),
        plot: false,
        force: false,
    };
    let (spec, run) = py
        .detach(|| -> zupt::error::Result<_> {
            let spec = zupt::simulate::spec_of(&args)?;
            let run = zupt::simulate::run_spec(&spec)?;
            Ok((spec, run))
        })
        .map_err(to_py)?;
    let w = &run.walk;
    let imu_rows = run.imu.iter().map(|s| {
        let (a, g) = (s.acc_m_s2, s.gyro_rad_s);
        [s.t_s, a.x, a.y, a.z, g.x, g.y, g.z]
    });
    // The truth at each IMU sample (the physics step it stands for), NED.
    let truth_rows = run.imu.iter().map(|s| {
        let t = w.truth_for(s.t_s);
        let (r, p, y) = t.q_nb.euler_angles();
        [
            s.t_s,
            t.pos_m.x,
            t.pos_m.y,
            t.pos_m.z,
            t.vel_m_s.x,
            t.vel_m_s.y,
            t.vel_m_s.z,
            r,
            p,
            y,
        ]
    });
    let cps = w
        .checkpoints
        .iter()
        .map(|c| [c.t_s, c.pos_m[0], c.pos_m[1], c.pos_m[2], c.yaw_rad]);
    let out = PyDict::new(py);
    out.set_item("imu", PyBytes::new(py, &rows_bytes(imu_rows)))?;
    out.set_item("stance", run.stance.clone())?;
    out.set_item("truth", PyBytes::new(py, &rows_bytes(truth_rows)))?;
    out.set_item("checkpoints", PyBytes::new(py, &rows_bytes(cps)))?;
    out.set_item(
        "config",
        toml::to_string(&spec).map_err(|e| PyValueError::new_err(e.to_string()))?,
    )?;
    Ok(out)
}

/// `zupt montecarlo --out OUT`, its files written there; `shard` is `(i, n)`.
#[pyfunction]
#[pyo3(signature = (
    out, *, trials=None, shard=None, config=None, seed=None, variants=None, imu=None,
    harshness=None, rate_hz=None, scenario=None, stance=None, smooth=false, walks=None,
    noise_seeds=None, resume=false, force=false, physics=None, walk_cache=None
))]
fn montecarlo(
    py: Python<'_>,
    out: PathBuf,
    trials: Option<usize>,
    shard: Option<(usize, usize)>,
    config: Option<PathBuf>,
    seed: Option<u64>,
    variants: Option<Vec<u8>>,
    imu: Option<Vec<String>>,
    harshness: Option<Vec<f64>>,
    rate_hz: Option<Vec<f64>>,
    scenario: Option<String>,
    stance: Option<String>,
    smooth: bool,
    walks: Option<usize>,
    noise_seeds: Option<usize>,
    resume: bool,
    force: bool,
    physics: Option<&str>,
    walk_cache: Option<PathBuf>,
) -> PyResult<()> {
    use zupt::montecarlo::{List, Shard};
    let shard = shard
        .map(|(i, n)| {
            Shard::new(i, n).map_err(|e| PyValueError::new_err(format!("shard=({i}, {n}): {e}")))
        })
        .transpose()?;
    let a = zupt::montecarlo::McArgs {
        config,
        trials,
        variants: variants.map(List),
        imu: imu.map(List),
        harshness: harshness.map(List),
        rate: rate_hz.map(List),
        scenario: parse("scenario", scenario.as_deref())?,
        seed,
        stance: parse("stance", stance.as_deref())?,
        smooth,
        walks,
        noise_seeds,
        shard,
        resume,
        force,
        physics: parse("physics", physics)?,
        walk_cache,
        ..zupt::montecarlo::McArgs::new(out)
    };
    py.detach(|| zupt::montecarlo::run(a)).map_err(to_py)
}

/// Both feet's files, left first: `zupt run`'s checks of `--input LEFT --input RIGHT` or of a
/// directory of one walk's pair.
#[pyfunction]
fn feet(paths: Vec<PathBuf>) -> PyResult<(PathBuf, PathBuf)> {
    let [l, r] = zupt::run::both_feet(&paths).map_err(to_py)?;
    Ok((l, r))
}

/// The cross-foot check of `zupt run --input LEFT --input RIGHT`
/// (`zupt::run::feet_warning`): each foot's stance phases and duration (s); the foot with
/// too few phases (`"left"` or `"right"`) and the warning, or `None`.
#[pyfunction]
fn feet_warning(left: (u64, f64), right: (u64, f64)) -> Option<(&'static str, String)> {
    zupt::run::feet_warning(left, right).map(|(f, w)| (f.name(), w))
}

/// `zupt merge DIRS --out OUT`.
#[pyfunction]
#[pyo3(signature = (dirs, out, *, force=false))]
fn merge(py: Python<'_>, dirs: Vec<PathBuf>, out: PathBuf, force: bool) -> PyResult<()> {
    let a = zupt::montecarlo::MergeArgs {
        dirs,
        out,
        force,
        print_summary: false,
    };
    py.detach(|| zupt::montecarlo::merge(a)).map_err(to_py)
}

/// One sample at a time, for live data: the estimator of `zupt run` on a stream.
#[pyclass(unsendable)]
struct Navigator {
    nav: zupt_core::Navigator,
}

#[pymethods]
impl Navigator {
    /// A navigator for samples at `rate_hz` (Hz), the paper's `variant` (default: the default
    /// estimate) and an optional TOML `config` on top.
    #[new]
    #[pyo3(signature = (rate_hz, *, variant=None, config=None, stance=None))]
    fn new(
        rate_hz: f64,
        variant: Option<u8>,
        config: Option<PathBuf>,
        stance: Option<&str>,
    ) -> PyResult<Self> {
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(PyValueError::new_err(format!(
                "rate_hz={rate_hz}: must be finite and > 0 (Hz)"
            )));
        }
        let est = Estimator {
            variant,
            config_file: config,
            detector: parse("stance", stance)?,
            ..Estimator::default()
        };
        let cfg = est
            .config(
                std::path::Path::new("<live>"),
                zupt_core::io::Format::Csv,
                Some(1.0 / rate_hz),
                None,
            )
            .map_err(to_py)?;
        let nav =
            zupt_core::Navigator::new(&cfg).map_err(|e| to_py(zupt::error::Error::Core(e)))?;
        Ok(Self { nav })
    }

    /// Push samples: `t` (n, s), `acc` (n × 3, m/s², body frame) and `gyro` (n × 3, rad/s) as
    /// little-endian f64 bytes. Returns the outputs that became available, as trajectory rows.
    fn push_many<'py>(
        &mut self,
        py: Python<'py>,
        t: Vec<u8>,
        acc: Vec<u8>,
        gyro: Vec<u8>,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let (t, a, g) = (floats(&t), floats(&acc), floats(&gyro));
        if a.len() != 3 * t.len() || g.len() != 3 * t.len() {
            return Err(PyValueError::new_err(
                "acc and gyro need 3 columns for each time",
            ));
        }
        let mut rows = Vec::new();
        for k in 0..t.len() {
            let s = zupt_core::ImuSample {
                t_s: t[k],
                acc_m_s2: nalgebra::Vector3::new(a[3 * k], a[3 * k + 1], a[3 * k + 2]),
                gyro_rad_s: nalgebra::Vector3::new(g[3 * k], g[3 * k + 1], g[3 * k + 2]),
            };
            self.nav
                .push(s, None, |o| rows.push(zupt::trajectory::values_of(o)))
                .map_err(|e| InputError::new_err(format!("sample {k} (t = {} s): {e}", t[k])))?;
        }
        Ok(PyBytes::new(py, &rows_bytes(rows.into_iter())))
    }

    /// The outputs still held (the detector's window, a record that never aligned).
    fn finish<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let mut rows = Vec::new();
        self.nav
            .finish(|o| rows.push(zupt::trajectory::values_of(o)))
            .map_err(|e| EstimatorError::new_err(e.to_string()))?;
        Ok(PyBytes::new(py, &rows_bytes(rows.into_iter())))
    }

    /// Samples pushed so far.
    #[getter]
    fn pushed(&self) -> u64 {
        self.nav.pushed()
    }
}

/// The extension module.
#[pymodule]
fn _zupt(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(read, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(montecarlo, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(feet, m)?)?;
    m.add_function(wrap_pyfunction!(feet_warning, m)?)?;
    m.add_class::<Navigator>()?;
    m.add_function(wrap_pyfunction!(columns, m)?)?;
    let py = m.py();
    m.add("ZuptError", py.get_type::<ZuptError>())?;
    m.add("InputError", py.get_type::<InputError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("EstimatorError", py.get_type::<EstimatorError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
