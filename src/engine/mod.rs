//! The one engine behind `zupt run` and `zupt tune`: a typed [`Plan`] in, a [`Report`] out.
//!
//! The command line's flags become a [`Plan`] at the edge ([`crate::run::RunArgs::plan`]);
//! from there every source (a file, standard input, a `zupt simulate` directory, a Sensor
//! Logger export, samples in memory) goes through the same steps:
//!
//! 1. [`prepare`]: the input read and checked ([`Prepared`]), with a simulated directory's
//!    spec and checkpoints;
//! 2. [`Estimator::config`]: the configuration (variant, the format's settings, the simulated
//!    IMU, the matched noise, the TOML file, the flags, in that order);
//! 3. [`execute`]: the streaming run ([`crate::pipeline::stream`]) into the trajectory sink
//!    and the statistics, and the [`Report`].
//!
//! ```no_run
//! use zupt::engine::{execute, Input, Plan};
//! let plan = Plan::new(Input::Path("walk.csv".into()));
//! let report = execute(&plan)?;
//! println!("{} m", report.summary.end_error_horizontal_m);
//! # Ok::<(), zupt::error::Error>(())
//! ```

pub mod pictures;

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::filter_noise::{self, FilterNoise};
use crate::pipeline::{stream, Prepared, RunSummary, Source, Stats};
use crate::simulate::SimSpec;
use crate::trajectory::TrajectoryWriter;
use zupt_core::config::{Config, HeightHold};
use zupt_core::detector::DetectorKind;
use zupt_core::input::InputSpec;
use zupt_core::io::{self, Format};
use zupt_core::strides::Stride;
use zupt_gait_sim::gait::Checkpoint;

use crate::checkpoints;
pub use crate::checkpoints::{checkpoint_errors, end_error_to_truth, AtTimes};
pub use pictures::{plot_tracks, Track};

/// Where a run's samples come from.
#[derive(Debug, Clone)]
pub enum Input {
    /// A file, `-` for standard input, or a pipe or FIFO; its format from the plan or
    /// recognised from its contents.
    Path(PathBuf),
    /// A directory written by `zupt simulate` (`imu.csv`, `config.toml`, `checkpoints.csv`).
    Simulated(PathBuf),
    /// A phone's Sensor Logger export (a directory or a zip).
    SensorLogger(PathBuf),
    /// A delimited text in memory (a CSV built by a caller), read and checked as a file.
    Bytes {
        /// Its name in messages.
        label: PathBuf,
        /// The text.
        bytes: Vec<u8>,
    },
    /// Samples in memory, already in SI units and the body frame and checked.
    Record {
        /// Its name in messages.
        label: PathBuf,
        /// The samples.
        record: Box<io::Record>,
        /// The format its defaults come from.
        format: Format,
    },
}

impl Input {
    /// The input `path` names: a simulated directory, a Sensor Logger export (or `format`
    /// says so), else a file.
    pub fn classify(path: &Path, format: Option<Format>) -> Self {
        let sensorlogger = format == Some(Format::Sensorlogger)
            || (format.is_none() && zupt_core::io::sensorlogger::is_export(path));
        if sensorlogger {
            Input::SensorLogger(path.to_path_buf())
        } else if path.is_dir() {
            Input::Simulated(path.to_path_buf())
        } else {
            Input::Path(path.to_path_buf())
        }
    }

    /// Its name in messages (`-` for standard input).
    pub fn label(&self) -> &Path {
        match self {
            Input::Path(p) | Input::Simulated(p) | Input::SensorLogger(p) => p,
            Input::Record { label, .. } | Input::Bytes { label, .. } => label,
        }
    }
}

/// The estimator's settings as the user gave them; [`Estimator::config`] resolves them
/// against the input.
#[derive(Debug, Clone, Default)]
pub struct Estimator {
    /// The paper's variant 1–7; `None` is the default estimate ([`Config::recommended`]).
    pub variant: Option<u8>,
    /// A TOML configuration applied on top of the variant and the input's own settings.
    pub config_file: Option<PathBuf>,
    /// The stance detector (`--stance`).
    pub detector: Option<DetectorKind>,
    /// A fixed detector threshold γ.
    pub threshold: Option<f64>,
    /// The detector window W (samples); replaces the adaptive detector's duration.
    pub window: Option<usize>,
    /// OpenShoe's bias-zeroing quirk.
    pub openshoe_bias_zeroing: bool,
    /// The stance-to-stance height constraint.
    pub height_hold: Option<HeightHold>,
    /// Where the gyro-bias state starts (`--gyro-bias`; config key `gyro_bias_init`).
    pub gyro_bias: Option<zupt_core::config::GyroBiasInit>,
    /// A simulated directory's filter noise (OpenShoe's, or matched to its IMU model).
    pub filter_noise: Option<FilterNoise>,
    /// The Rauch–Tung–Striebel smoother instead of the forward filter.
    pub smooth: bool,
}

impl Estimator {
    /// The paper's variant `n` (or the default estimate for `None`), nothing else changed.
    pub fn variant(n: Option<u8>) -> Self {
        Self {
            variant: n,
            ..Self::default()
        }
    }

    /// The summary's `variant`: the paper's number, 1 for the default estimate (variant 1
    /// with [`Config::recommended`]'s changes).
    pub fn variant_number(&self) -> u8 {
        self.variant.unwrap_or(zupt_core::config::DEFAULT_VARIANT)
    }

    /// The configuration for an input `label` in `format` whose mean sample interval is
    /// `mean_dt_s` (s): the variant, then the format's settings, then a simulated
    /// directory's IMU (`sim`) and the matched noise, then the TOML file, then the flags.
    ///
    /// # Errors
    /// A message for an invalid variant, configuration file or flag, or a time base that
    /// does not advance.
    pub fn config(
        &self,
        label: &Path,
        format: Format,
        mean_dt_s: Option<f64>,
        sim: Option<&SimSpec>,
    ) -> Result<Config> {
        self.config_with(label, format, mean_dt_s, sim.map(|s| (s, None)))
    }

    /// [`Estimator::config`] for a simulated walk whose matched noise's stance residual may
    /// be known already (the Monte Carlo calibrates once per cell): `sim` is the walk's spec
    /// and, if known, [`filter_noise::stance_residual`]'s result for the detector the flags
    /// choose; when it is `None` and the noise is matched, the calibration walks are run.
    ///
    /// # Errors
    /// As [`Estimator::config`].
    pub fn config_with(
        &self,
        label: &Path,
        format: Format,
        mean_dt_s: Option<f64>,
        sim: Option<(&SimSpec, Option<&filter_noise::StanceResidual>)>,
    ) -> Result<Config> {
        let mut cfg = match self.variant {
            Some(n) => Config::variant(n)?,
            None => Config::recommended(),
        };
        if format == Format::Pyshoe {
            // PyShoe's settings for its data (its published configuration).
            cfg.gravity_m_s2 = PYSHOE_GRAVITY_M_S2;
            cfg.sample_period_s = 1.0 / PYSHOE_RATE_HZ;
        }
        match format {
            Format::Csv
            | Format::Pyshoe
            | Format::Sensorconnect
            | Format::Xio
            | Format::Sensorlogger
            | Format::Xsens
            | Format::Ximu => {
                if let Some(dt) = mean_dt_s {
                    if !(dt.is_finite() && dt > 0.0) {
                        return Err(format!(
                            "{}: the time column does not advance (its mean interval is {dt} s): give the time stamps' column with --columns t=NAME, or --rate HZ if the file has no clock",
                            label.display()
                        )
                        .into());
                    }
                    if !(MIN_IMU_RATE_HZ..=MAX_IMU_RATE_HZ).contains(&(1.0 / dt)) {
                        return Err(format!(
                            "{}: the time base gives a mean interval of {dt} s ({:.6} Hz), not an IMU's rate ({MIN_IMU_RATE_HZ} Hz to {MAX_IMU_RATE_HZ} Hz): check --time-unit and --rate, or the time column (--columns t=NAME)",
                            label.display(),
                            1.0 / dt
                        )
                        .into());
                    }
                    // A file in PyShoe's layout keeps PyShoe's period where its time stamps
                    // agree with it, and its own time base where they do not.
                    let pyshoe_rate = format == Format::Pyshoe
                        && (dt * PYSHOE_RATE_HZ - 1.0).abs() <= PYSHOE_RATE_MATCH;
                    if !pyshoe_rate {
                        cfg.sample_period_s = dt;
                    }
                }
            }
            Format::Openshoe => {}
        }
        if let Some((spec, known)) = sim {
            cfg.gravity_m_s2 = spec.gravity_m_s2;
            cfg.sample_period_s = 1.0 / spec.imu.output_rate_hz;
            // The matched noise depends on the detector the flags choose.
            self.flags(&mut cfg);
            let noise = self.filter_noise.unwrap_or_default();
            if let (FilterNoise::Matched | FilterNoise::MatchedClipping, Some(r)) = (noise, known) {
                filter_noise::apply(noise, spec, r, &mut cfg);
            } else if noise != FilterNoise::Openshoe {
                let r = filter_noise::stance_residual(spec, cfg.detector.kind, noise)?;
                eprintln!(
                    "matched filter noise: stance residual {:.4} m/s, {:.4} rad/s RMS per axis; unmodelled sensor and integration error {:.4} m/s², {:.5} rad/s per sample ({} calibration walks)",
                    r.vel_rms_m_s,
                    r.rate_rms_rad_s,
                    r.mechanization_acc_m_s2,
                    r.mechanization_gyro_rad_s,
                    filter_noise::CALIBRATION_WALKS
                );
                filter_noise::apply(noise, spec, &r, &mut cfg);
            }
        } else if self
            .filter_noise
            .is_some_and(|n| n != FilterNoise::Openshoe)
        {
            return Err(format!(
                "{}: --filter-noise matched needs a directory written by `zupt simulate` (its IMU model); for a recording use --config or `zupt tune`",
                label.display()
            )
            .into());
        }
        if let Some(p) = &self.config_file {
            let text = zupt_core::toml_lines::read(p).map_err(|e| Error::io(p, e))?;
            cfg = Config::from_toml_over(&cfg, &text, p)?;
        }
        self.flags(&mut cfg);
        cfg.validate()?;
        Ok(cfg)
    }

    /// The flags over `cfg` (they win over the configuration file).
    fn flags(&self, cfg: &mut Config) {
        if let Some(k) = self.detector {
            cfg.detector.kind = k;
        }
        if let Some(t) = self.threshold {
            cfg.detector.threshold = t;
        }
        if let Some(w) = self.window {
            cfg.detector.window = w;
            // An explicit window in samples replaces the adaptive detector's duration.
            cfg.detector.adaptive.window_s = 0.0;
        }
        if self.openshoe_bias_zeroing {
            cfg.openshoe_bias_zeroing = true;
        }
        if let Some(h) = self.height_hold {
            cfg.height_hold.mode = h;
        }
        if let Some(g) = self.gyro_bias {
            cfg.gyro_bias_init = g;
        }
    }
}

/// What a run writes besides its [`Report`].
#[derive(Debug, Clone, Default)]
pub struct Outputs {
    /// The trajectory CSV ([`crate::trajectory::CSV_HEADER`]).
    pub trajectory: Option<PathBuf>,
    /// One row per stride ([`zupt_core::strides::STRIDE_CSV_HEADER`]).
    pub strides: Option<PathBuf>,
    /// A directory for the pictures (ground track, height, stance, stride length and speed).
    pub plot: Option<PathBuf>,
    /// Replace existing outputs.
    pub force: bool,
    /// Keep every output in [`Report::trajectory`] (memory grows with the input: about 250
    /// bytes a sample).
    pub keep_trajectory: bool,
    /// Keep the `--plot` points in [`Report::plot_points`] (at most
    /// [`crate::pipeline::PLOT_POINTS`]), for pictures drawn by the caller (both feet in one).
    pub keep_plot_points: bool,
}

/// Everything one run needs, decided before a byte of input is read.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The samples' source.
    pub input: Input,
    /// Its format; recognised from the contents when `None`.
    pub format: Option<Format>,
    /// The user's declarations of columns, units, axes and rate.
    pub spec: InputSpec,
    /// The estimator's settings.
    pub estimator: Estimator,
    /// Files and pictures to write.
    pub outputs: Outputs,
    /// Warn when no stance is detected for longer than this (s).
    pub max_stance_gap_s: f64,
}

/// PyShoe's published configuration for its data: the VN-100's rate (Hz) and the gravity
/// (m/s²) of its lab, used for a file in PyShoe's layout whose time stamps agree with it.
pub const PYSHOE_RATE_HZ: f64 = 200.0;
/// See [`PYSHOE_RATE_HZ`].
pub const PYSHOE_GRAVITY_M_S2: f64 = 9.8029;
/// How close (relative) a PyShoe-layout file's mean interval must be to 1 / [`PYSHOE_RATE_HZ`]
/// to keep PyShoe's period: a clock's drift is parts per million, a file at another rate is
/// tens of per cent off.
pub const PYSHOE_RATE_MATCH: f64 = 0.01;

/// Lowest sample rate taken for an IMU (Hz): below it a stride is a few samples.
pub const MIN_IMU_RATE_HZ: f64 = 1.0;
/// Highest sample rate taken for an IMU (Hz): MEMS IMUs output at most a few kHz.
pub const MAX_IMU_RATE_HZ: f64 = 100_000.0;

/// The default of [`Plan::max_stance_gap_s`] (s): a walk stops within a few strides.
pub const MAX_STANCE_GAP_S: f64 = 5.0;

impl Plan {
    /// The default estimate over `input`, nothing written.
    pub fn new(input: Input) -> Self {
        Self {
            input,
            format: None,
            spec: InputSpec::default(),
            estimator: Estimator::default(),
            outputs: Outputs::default(),
            max_stance_gap_s: MAX_STANCE_GAP_S,
        }
    }
}

/// A run's input, read and checked, with what it brings along.
pub struct Loaded {
    /// The samples, ready to stream.
    pub prepared: Prepared,
    /// Its name in messages.
    pub label: PathBuf,
    /// A simulated directory's spec and truth checkpoints.
    pub simulated: Option<(SimSpec, Vec<Checkpoint>)>,
}

/// Read and check the plan's input (a delimited file is scanned once, not held).
///
/// # Errors
/// The reader's error, naming the file, line and field; a flag the source cannot honour.
pub fn prepare(plan: &Plan) -> Result<Loaded> {
    let spec = &plan.spec;
    Ok(match &plan.input {
        Input::SensorLogger(path) => {
            let rec = zupt_core::io::sensorlogger::read(path, spec)?;
            Loaded {
                prepared: Prepared::record(rec, Format::Sensorlogger),
                label: path.clone(),
                simulated: None,
            }
        }
        Input::Simulated(dir) => {
            if !dir.join("config.toml").is_file() || !dir.join("imu.csv").is_file() {
                return Err(format!(
                    "{}: a directory input is one written by `zupt simulate` (imu.csv, truth.csv, checkpoints.csv, config.toml) or a phone's Sensor Logger export (Gyroscope.csv with TotalAcceleration.csv, or Accelerometer.csv with Gravity.csv); this one is neither: give a file",
                    dir.display()
                )
                .into());
            }
            if let Some(f) = plan.format.filter(|f| *f != Format::Csv) {
                return Err(format!(
                    "{}: --format {} cannot be applied to a `zupt simulate` directory (its imu.csv is zupt's own CSV): drop it",
                    dir.display(),
                    format!("{f:?}").to_lowercase()
                )
                .into());
            }
            refuse_declarations(
                dir,
                spec,
                "a `zupt simulate` directory (its imu.csv is SI, body frame, at the simulated rate)",
            )?;
            let sim = crate::simulate::read_spec(&dir.join("config.toml"))?;
            let cps = crate::simulate::read_checkpoints(&dir.join("checkpoints.csv"))?;
            let imu = dir.join("imu.csv");
            // The same streaming reader and checks as any CSV (its defaults: no declaration
            // applies, as refused above).
            Loaded {
                prepared: Prepared::csv(Source::File(imu.clone()), Format::Csv, spec)?,
                label: imu,
                simulated: Some((sim, cps)),
            }
        }
        Input::Record {
            label,
            record,
            format,
        } => Loaded {
            prepared: Prepared::record((**record).clone(), *format),
            label: label.clone(),
            simulated: None,
        },
        Input::Bytes { label, bytes } => {
            crate::pipeline::check_text_head(
                label,
                &bytes[..bytes.len().min(crate::pipeline::HEAD_BYTES)],
            )?;
            let source = Source::Memory {
                label: label.clone(),
                bytes: bytes.clone(),
            };
            let format = plan.format.unwrap_or(Format::Csv);
            Loaded {
                prepared: Prepared::open(source, format, spec)?,
                label: label.clone(),
                simulated: None,
            }
        }
        Input::Path(path) => {
            let source = Source::new(path)?;
            let label = source.label().to_path_buf();
            let format = match plan.format {
                Some(f) => f,
                None => io::sniff_text(&source.head()?),
            };
            Loaded {
                prepared: Prepared::open(source, format, spec)?,
                label,
                simulated: None,
            }
        }
    })
}

/// A declaration the source cannot honour, refused with the flag named (an ignored flag would
/// pass in silence).
fn refuse_declarations(label: &Path, spec: &InputSpec, what: &str) -> Result<()> {
    let d = InputSpec::default();
    let given: Vec<&str> = [
        (spec.columns.is_some(), "--columns"),
        (spec.acc_unit != d.acc_unit, "--acc-unit"),
        (spec.gyro_unit != d.gyro_unit, "--gyro-unit"),
        (spec.time_unit != d.time_unit, "--time-unit"),
        (spec.axes != d.axes, "--axes"),
        (spec.rate_hz.is_some(), "--rate"),
        (spec.fill_gaps_s.is_some(), "--fill-gaps"),
    ]
    .into_iter()
    .filter_map(|(g, f)| g.then_some(f))
    .collect();
    if given.is_empty() {
        return Ok(());
    }
    Err(format!(
        "{}: {} cannot be applied to {what}: drop {}",
        label.display(),
        given.join(", "),
        if given.len() == 1 { "it" } else { "them" }
    )
    .into())
}

/// What a run found.
pub struct Report {
    /// The summary (the `--summary-json` object is [`RunSummary::to_json`]).
    pub summary: RunSummary,
    /// Every stride.
    pub strides: Vec<Stride>,
    /// The configuration it ran.
    pub config: Config,
    /// Every output, with [`Outputs::keep_trajectory`] (else empty).
    pub trajectory: Vec<zupt_core::Output>,
    /// The reader's decisions (units, axes, time base), for the user.
    pub notes: Vec<String>,
    /// The thinned outputs of the pictures, with [`Outputs::keep_plot_points`] (else empty).
    pub plot_points: Vec<crate::pipeline::PlotPoint>,
}

/// Run the plan: read, configure, stream through the estimator into the outputs, summarise.
/// Nothing is printed: the reader's notes and the summary's warnings are in the [`Report`].
///
/// Outputs are checked before the input is read; the trajectory is moved into place only
/// when the run succeeds.
///
/// # Errors
/// The input's, the configuration's, the estimator's or an output's error.
pub fn execute(plan: &Plan) -> Result<Report> {
    check_outputs(plan)?;
    let loaded = prepare(plan)?;
    let cfg = config(plan, &loaded)?;
    run_loaded(plan, &loaded, cfg)
}

/// The plan's configuration for its loaded input.
///
/// # Errors
/// As [`Estimator::config`]; a delimited-only flag on a record read whole; `--stance file`
/// without a stance column.
pub fn config(plan: &Plan, loaded: &Loaded) -> Result<Config> {
    let input = &loaded.prepared;
    let label = &loaded.label;
    if plan.spec.fill_gaps_s.is_some() && !input.is_delimited() {
        return Err(format!(
            "{}: --fill-gaps reads delimited files (csv, pyshoe, sensorconnect, xio); this input is read whole",
            label.display()
        )
        .into());
    }
    let cfg = plan.estimator.config(
        label,
        input.format,
        input.mean_dt_s,
        loaded.simulated.as_ref().map(|s| &s.0),
    )?;
    if cfg.detector.kind == DetectorKind::External && !input.has_stance {
        return Err(format!(
            "{}: --stance file needs a stance column (zv_shoe_opt or stance)",
            label.display()
        )
        .into());
    }
    Ok(cfg)
}

/// [`execute`] after [`prepare`] and [`config`].
///
/// # Errors
/// The estimator's or an output's error.
pub fn run_loaded(plan: &Plan, loaded: &Loaded, cfg: Config) -> Result<Report> {
    let (input, label) = (&loaded.prepared, &loaded.label);
    let external = cfg.detector.kind == DetectorKind::External;
    let outs = &plan.outputs;
    let mut writer = outs
        .trajectory
        .as_deref()
        .map(|p| TrajectoryWriter::create(p, outs.force))
        .transpose()?;
    let mut stats = Stats::new(
        input.n,
        input.mean_dt_s.unwrap_or(0.0),
        plan.max_stance_gap_s,
        input.has_truth,
        outs.plot.is_some() || outs.keep_plot_points,
    );
    if outs.keep_trajectory {
        stats.kept = Some(Vec::with_capacity(input.n));
    }
    if let Some((_, cps)) = &loaded.simulated {
        stats.at_times = Some(AtTimes::new(cps.iter().map(|c| c.t_s).collect()));
    }
    stream(
        input,
        label,
        &cfg,
        external,
        plan.estimator.smooth,
        writer.as_mut(),
        &mut stats,
    )?;
    let filled = input.filled();
    let mut warnings = input.all_warnings(label);
    warnings.extend(period_warning(&cfg, input.mean_dt_s));
    let mut j = stats.summary(&cfg, warnings, plan.estimator.variant_number());
    if input.duplicates > 0 {
        j.checks.duplicate_rows = Some(input.duplicates);
    }
    if input.fill_rate_hz.is_some() {
        j.checks.filled_samples = Some(filled.samples);
        j.checks.filled_gaps = Some(filled.gaps);
    }
    if let (Some((spec, cps)), Some(at)) = (&loaded.simulated, &stats.at_times) {
        let picked = at.picked();
        j.distance_m = Some(spec.stats.map(|s| s.distance_m).unwrap_or(f64::NAN));
        if let Some((h, v, y)) = checkpoints::errors_at(&picked, cps) {
            j.checkpoint_rms_horizontal_m = Some(h);
            j.checkpoint_rms_height_m = Some(v);
            j.checkpoint_rms_yaw_deg = Some(y);
        }
        if let Some((h, v)) = checkpoints::end_error_at(&picked, cps) {
            j.end_error_to_truth_horizontal_m = Some(h);
            j.end_error_to_truth_vertical_m = Some(v);
        }
    }
    if let Some(w) = writer {
        w.commit()?;
    }
    let strides = stats.all_strides();
    let trajectory = stats.kept.take().unwrap_or_default();
    if let Some(p) = &outs.strides {
        crate::trajectory::write_strides(p, outs.force, &strides)?;
    }
    if let (Some(d), Some(p)) = (&outs.plot, &stats.plot) {
        let track = pictures::Track {
            label: "estimate",
            points: &p.points,
            strides: &strides,
        };
        pictures::plot_tracks(d, outs.force, &[track])?;
    }
    let plot_points = match (outs.keep_plot_points, stats.plot.take()) {
        (true, Some(p)) => p.points,
        _ => Vec::new(),
    };
    Ok(Report {
        summary: j,
        strides,
        config: cfg,
        trajectory,
        notes: input.notes.clone(),
        plot_points,
    })
}

/// Check the plan's outputs before the input is read: an existing file without `force` is
/// refused at once, one the run reads is refused even with it, and two outputs may not be
/// one file.
///
/// # Errors
/// A message naming the output.
pub fn check_outputs(plan: &Plan) -> Result<()> {
    let input = plan.input.label();
    let o = &plan.outputs;
    if let Some(out) = &o.trajectory {
        check_output(input, out, o.force)?;
    }
    if let Some(d) = &o.plot {
        crate::outdir::check_dir(d, o.force, crate::outdir::DirKind::Plot)
            .map_err(|e| format!("--plot: {e}"))?;
    }
    if let Some(st) = &o.strides {
        check_output(input, st, o.force)?;
        if o.trajectory.as_deref() == Some(st.as_path()) {
            return Err(format!(
                "--strides {} is also --output: give the two files different names",
                st.display()
            )
            .into());
        }
    }
    if !(plan.max_stance_gap_s.is_finite() && plan.max_stance_gap_s > 0.0) {
        return Err(format!(
            "--max-stance-gap {}: must be finite and > 0 (s)",
            plan.max_stance_gap_s
        )
        .into());
    }
    Ok(())
}

/// A `sample_period_s` (from `--config`) that the input's time base contradicts by more than
/// [`zupt_core::input::RATE_TOLERANCE`]: the filter would integrate every sample over the
/// wrong interval.
pub fn period_warning(cfg: &Config, mean_dt_s: Option<f64>) -> Option<String> {
    let dt = mean_dt_s.filter(|d| *d > 0.0)?;
    ((cfg.sample_period_s / dt - 1.0).abs() > zupt_core::input::RATE_TOLERANCE).then(|| {
        format!(
            "sample_period_s = {} s (--config), but the input's time base averages {dt} s: the track is scaled by {:.3}; drop sample_period_s from the configuration, or use --rate if the time stamps are wrong",
            cfg.sample_period_s,
            cfg.sample_period_s / dt
        )
    })
}

/// Files a directory input is read from: a `zupt simulate` directory's and a Sensor Logger
/// export's.
const DIRECTORY_INPUTS: [&str; 8] = [
    "imu.csv",
    "truth.csv",
    "checkpoints.csv",
    "config.toml",
    "Gyroscope.csv",
    "Accelerometer.csv",
    "Gravity.csv",
    "TotalAcceleration.csv",
];

/// Check one output before the input is read: an existing file without `force` is refused
/// at once (not after a scan of the whole input), and a file the run reads (the input itself,
/// or one of a directory input's files) is refused even with `force`, where the output
/// would have replaced the recording.
///
/// # Errors
/// [`Error::Exists`] or [`Error::OutputIsInput`].
pub fn check_output(input: &Path, out: &Path, force: bool) -> Result<()> {
    if std::fs::metadata(out).is_err() {
        return Ok(());
    }
    let same = |a: &Path| match (std::fs::canonicalize(a), std::fs::canonicalize(out)) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    let reads = if input.is_dir() {
        DIRECTORY_INPUTS.iter().any(|f| same(&input.join(f)))
    } else {
        input != Path::new("-") && same(input)
    };
    if reads {
        return Err(Error::OutputIsInput {
            path: out.to_path_buf(),
        });
    }
    if !force {
        // As [`TrajectoryWriter::create`] does, devices included.
        return Err(Error::Exists {
            path: out.to_path_buf(),
        });
    }
    Ok(())
}

/// `cfg` as TOML (every default included), as `zupt run --print-config` prints it.
///
/// # Errors
/// A configuration that does not serialise.
pub fn config_toml(cfg: &Config) -> Result<String> {
    Ok(toml::to_string(cfg)?)
}
