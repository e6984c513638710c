//! `zupt run`.

use crate::error::Result;
use std::io::Write;
use std::path::{Path, PathBuf};

use clap::Args;

use crate::filter_noise::{self, FilterNoise};
use crate::pipeline::{stream, Prepared, Source, Stats};
use crate::trajectory::TrajectoryWriter;
use nalgebra::Vector3;
use zupt_core::config::Config;
use zupt_core::detector::DetectorKind;
use zupt_core::io::{self, Format};
use zupt_core::{metrics, navigator, Output};

/// Options of `zupt run`.
#[derive(Args, Clone)]
pub struct RunArgs {
    /// IMU log to process, `-` for standard input, or a directory written by `zupt simulate`.
    #[arg(long)]
    pub input: PathBuf,
    /// Input format: csv, openshoe, pyshoe, sensorconnect or xio (`zupt formats` lists them;
    /// recognised from the contents when absent).
    #[arg(long)]
    pub format: Option<Format>,
    /// The paper's variant, 1 to 7 (default 1: OpenShoe's 9-state filter, the one that holds best on walks nobody tuned for). `zupt variants` lists them.
    #[arg(long)]
    pub variant: Option<u8>,
    /// Stance detector: adaptive (default: needs no threshold), shoe, are, mv, mag at a fixed
    /// threshold, or file / truth (the stance column of the input).
    #[arg(long)]
    pub stance: Option<String>,
    /// Fixed detector threshold γ (overrides the configuration; not used by `adaptive`).
    #[arg(long)]
    pub threshold: Option<f64>,
    /// Detector window W in samples (overrides the configuration).
    #[arg(long)]
    pub window: Option<usize>,
    /// OpenShoe's bias-zeroing quirk: zero the bias estimates after every time update.
    #[arg(long)]
    pub openshoe_bias_zeroing: bool,
    /// TOML configuration on top of the variant and the format's defaults.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Write the trajectory as CSV here.
    #[arg(long)]
    pub output: Option<PathBuf>,
    /// Overwrite an existing output file.
    #[arg(long)]
    pub force: bool,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub summary_json: bool,
    /// Smooth the whole record (Rauch–Tung–Striebel, offline) instead of the forward filter.
    #[arg(long)]
    pub smooth: bool,
    /// With `--input SIMDIR` only: the filter's noise values from OpenShoe (default) or
    /// matched to the directory's simulated IMU and the simulator's residual stance motion
    /// (applied before `--config`).
    #[arg(long, value_enum)]
    pub filter_noise: Option<crate::filter_noise::FilterNoise>,
    /// Warn when no stance is detected for longer than this (s).
    #[arg(long, default_value_t = 5.0)]
    pub max_stance_gap: f64,
    /// Which file columns hold the inputs: t=NAME,ax=NAME,ay=NAME,az=NAME,gx=NAME,gy=NAME,gz=NAME
    /// (a leading * matches any prefix). Default: t_s,ax,ay,az,gx,gy,gz.
    #[arg(long)]
    pub columns: Option<zupt_core::input::ColumnMap>,
    /// Unit of the specific force: m/s2, g or auto (from the at-rest |f|).
    #[arg(long, default_value = "auto")]
    pub acc_unit: zupt_core::input::AccUnit,
    /// Unit of the angular rate: rad/s, deg/s or auto (from the peak |ω|).
    #[arg(long, default_value = "auto")]
    pub gyro_unit: zupt_core::input::GyroUnit,
    /// Unit of the time column: s, ms, us, ns or auto (from the mean interval).
    #[arg(long, default_value = "auto")]
    pub time_unit: zupt_core::input::TimeUnit,
    /// Body axes from sensor axes, x=…,y=…,z=… (for a z-up sensor x=x,y=-y,z=-z), or auto.
    #[arg(long, default_value = "auto")]
    pub axes: zupt_core::input::Axes,
    /// Force a uniform time base at this rate (Hz); time stamps are then only checked for order.
    #[arg(long)]
    pub rate: Option<f64>,
    /// With --rate: fill samples lost in gaps of the time stamps up to this long (s) by linear
    /// interpolation, with a warning (a logger that drops packets). Delimited files only.
    #[arg(long, value_name = "SECONDS", requires = "rate")]
    pub fill_gaps: Option<f64>,
    /// Draw the ground track, the height and the stance over time into this directory (PNG and SVG).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Write one row per stride to this CSV (from the middle of one stance to the middle of
    /// the next: t_start_s, t_end_s, length_m, duration_s, speed_m_s, stance_s, swing_s,
    /// turn_deg, clearance_m, lateral_m, height_change_m); refuses an existing file unless
    /// --force.
    #[arg(long, value_name = "FILE.csv")]
    pub strides: Option<PathBuf>,
    /// Stance-to-stance height constraint (paper §II.C's ZUPT says nothing of height): off
    /// (default), level (every stance at the first one's height: one floor only), auto (a
    /// stance at the previous one's height unless they differ by a step,
    /// `[height_hold] step_m` = 0.075 m). Config key `[height_hold] mode`.
    #[arg(long, value_name = "off|level|auto")]
    pub height_hold: Option<zupt_core::config::HeightHold>,
    /// Exit non-zero when the run has warnings (after writing its outputs).
    #[arg(long)]
    pub strict: bool,
    /// Print the effective configuration as TOML (every default included) and exit.
    #[arg(long)]
    pub print_config: bool,
}

/// Longest gap `--fill-gaps` may fill (s): a stance and a swing; past it no interpolation
/// stands for a foot's motion.
pub const MAX_FILL_S: f64 = 2.0;
/// Most samples one filled gap may hold (bounds the work a bad `--rate` could ask for).
pub const MAX_FILL_SAMPLES: f64 = 1e6;

impl RunArgs {
    /// The options of `zupt run --input INPUT` with nothing else given (the command line's
    /// defaults).
    pub fn new(input: PathBuf) -> Self {
        Self {
            input,
            format: None,
            variant: None,
            stance: None,
            threshold: None,
            window: None,
            openshoe_bias_zeroing: false,
            config: None,
            output: None,
            force: false,
            summary_json: false,
            smooth: false,
            filter_noise: None,
            max_stance_gap: 5.0,
            columns: None,
            acc_unit: Default::default(),
            gyro_unit: Default::default(),
            time_unit: Default::default(),
            axes: Default::default(),
            rate: None,
            fill_gaps: None,
            plot: None,
            strides: None,
            height_hold: None,
            strict: false,
            print_config: false,
        }
    }

    /// The input declarations of these options.
    ///
    /// # Errors
    /// A message for a rate that is not finite and positive.
    pub fn input_spec(&self) -> Result<zupt_core::input::InputSpec> {
        if let Some(r) = self.rate {
            if !(r.is_finite() && r > 0.0) {
                return Err(format!("--rate {r}: must be finite and > 0 (Hz)").into());
            }
        }
        if let Some(g) = self.fill_gaps {
            let rate = self
                .rate
                .ok_or("--fill-gaps needs --rate HZ, the sensor's sample rate")?;
            if !(g > 0.0 && g <= MAX_FILL_S) || g * rate > MAX_FILL_SAMPLES {
                return Err(format!(
                    "--fill-gaps {g}: need more than 0 and at most {MAX_FILL_S} s, and at most {MAX_FILL_SAMPLES} samples at --rate {rate} Hz"
                )
                .into());
            }
        }
        Ok(zupt_core::input::InputSpec {
            columns: self.columns.clone(),
            acc_unit: self.acc_unit,
            gyro_unit: self.gyro_unit,
            time_unit: self.time_unit,
            axes: self.axes,
            rate_hz: self.rate,
            skip_empty_rows: false,
            fill_gaps_s: self.fill_gaps,
        })
    }
}

/// The configuration for a run: variant, then the data set's own settings, then the file, then flags.
pub fn build_config(a: &RunArgs, format: Format, rec: &io::Record) -> Result<Config> {
    build_config_dt(a, format, rec.mean_dt_s())
}

/// [`build_config`] for an input whose mean sample interval is `mean_dt_s` (s).
///
/// # Errors
/// A message for an invalid variant, configuration file or flag.
pub fn build_config_dt(a: &RunArgs, format: Format, mean_dt_s: Option<f64>) -> Result<Config> {
    let mut cfg = match a.variant {
        Some(n) => Config::variant(n)?,
        None => Config::recommended(),
    };
    match format {
        // PyShoe's settings for its data (its published configuration).
        Format::Pyshoe => {
            cfg.gravity_m_s2 = 9.8029;
            cfg.sample_period_s = 1.0 / 200.0;
        }
        Format::Csv | Format::Sensorconnect | Format::Xio | Format::Sensorlogger => {
            if let Some(dt) = mean_dt_s {
                if !(dt.is_finite() && dt > 0.0) {
                    return Err(format!(
                        "{}: the time column does not advance (its mean interval is {dt} s): give the time stamps' column with --columns t=NAME, or --rate HZ if the file has no clock",
                        a.input.display()
                    )
                    .into());
                }
                cfg.sample_period_s = dt;
            }
        }
        Format::Openshoe => {}
    }
    if let Some(p) = &a.config {
        let text = std::fs::read_to_string(p).map_err(|e| crate::error::Error::io(p, e))?;
        cfg = Config::from_toml_over(&cfg, &text, p)?;
    }
    if let Some(s) = &a.stance {
        cfg.detector.kind = s.parse::<DetectorKind>()?;
    }
    if let Some(t) = a.threshold {
        cfg.detector.threshold = t;
    }
    if let Some(w) = a.window {
        cfg.detector.window = w;
        // An explicit window in samples replaces the adaptive detector's duration.
        cfg.detector.adaptive.window_s = 0.0;
    }
    if a.openshoe_bias_zeroing {
        cfg.openshoe_bias_zeroing = true;
    }
    if let Some(h) = a.height_hold {
        cfg.height_hold.mode = h;
    }
    cfg.validate()?;
    Ok(cfg)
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

/// Header of the trajectory CSV.
pub const CSV_HEADER: &str = "t_s,pos_n_m,pos_e_m,pos_d_m,vel_n_m_s,vel_e_m_s,vel_d_m_s,roll_rad,pitch_rad,yaw_rad,bias_acc_x_m_s2,bias_acc_y_m_s2,bias_acc_z_m_s2,bias_gyro_x_rad_s,bias_gyro_y_rad_s,bias_gyro_z_rad_s,stance,pos_std_n_m,pos_std_e_m,pos_std_d_m,yaw_std_rad";

/// Write the trajectory CSV to `path` (refusing to replace a file unless `force`).
///
/// # Errors
/// A message naming the file.
pub fn write_trajectory(path: &Path, force: bool, out: &[Output]) -> Result<()> {
    let mut w = TrajectoryWriter::create(path, force)?;
    for o in out {
        w.row(o)?;
    }
    w.commit()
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

/// Check `--output` before the input is read: an existing file without `--force` is refused
/// at once (not after a scan of the whole input), and a file the run reads (the input itself,
/// or one of a directory input's files) is refused even with `--force`, where the trajectory
/// would have replaced the recording.
///
/// # Errors
/// [`crate::error::Error::Exists`] or [`crate::error::Error::OutputIsInput`].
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
        return Err(crate::error::Error::OutputIsInput {
            path: out.to_path_buf(),
        });
    }
    if !force {
        // As [`TrajectoryWriter::create`] does, devices included.
        return Err(crate::error::Error::Exists {
            path: out.to_path_buf(),
        });
    }
    Ok(())
}

/// Create `path` for writing, refusing to replace an existing file unless `force`.
pub fn create_new(path: &Path, force: bool) -> Result<std::fs::File> {
    let mut oo = std::fs::OpenOptions::new();
    oo.write(true);
    if force {
        oo.create(true).truncate(true);
    } else {
        oo.create_new(true);
    }
    oo.open(path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::AlreadyExists {
            crate::error::Error::Exists {
                path: path.to_path_buf(),
            }
        } else {
            crate::error::Error::io(path, e)
        }
    })
}

/// The estimate at checkpoint `c` (the first output at or after its time, else the last) and
/// the checkpoint's true position relative to `start` (where the filter starts).
fn at_checkpoint<'a>(
    out: &'a [Output],
    start: &zupt_gait_sim::gait::Checkpoint,
    c: &zupt_gait_sim::gait::Checkpoint,
) -> Option<(&'a Output, Vector3<f64>)> {
    let k = out
        .partition_point(|o| o.t_s < c.t_s)
        .min(out.len().checked_sub(1)?);
    let reference = Vector3::from(c.pos_m) - Vector3::from(start.pos_m);
    Some((&out[k], reference))
}

/// Checkpoint metrics of a run against the truth checkpoints of a simulated directory:
/// eq. 20 (horizontal RMS), eq. 21 (height RMS) and the yaw RMS (deg), over every checkpoint
/// after the start one, with the truth taken relative to the start (where the filter starts).
pub fn checkpoint_errors(
    out: &[Output],
    cps: &[zupt_gait_sim::gait::Checkpoint],
) -> Option<(f64, f64, f64)> {
    let start = cps.first()?;
    let mut est = Vec::new();
    let mut reference = Vec::new();
    let mut yaw2 = 0.0;
    for c in cps.iter().skip(1) {
        let (o, r) = at_checkpoint(out, start, c)?;
        est.push(o.state.pos_m);
        reference.push(r);
        yaw2 += metrics::wrap_pi(o.euler_rad.z - (c.yaw_rad - start.yaw_rad)).powi(2);
    }
    if est.is_empty() {
        return None;
    }
    Some((
        metrics::rms_horizontal(&est, &reference),
        metrics::rms_height(&est, &reference),
        (yaw2 / est.len() as f64).sqrt().to_degrees(),
    ))
}

/// The error at the walk's last checkpoint of a simulated directory (where every scenario
/// ends), horizontal and vertical (m), with the truth taken relative to the start: the end
/// error against the truth, where the summary's `end_error_*` is the distance from the start.
pub fn end_error_to_truth(
    out: &[Output],
    cps: &[zupt_gait_sim::gait::Checkpoint],
) -> Option<(f64, f64)> {
    let (start, end) = (cps.first()?, cps.last()?);
    if cps.len() < 2 {
        return None;
    }
    let (o, r) = at_checkpoint(out, start, end)?;
    let d = o.state.pos_m - r;
    Some(((d.x * d.x + d.y * d.y).sqrt(), d.z.abs()))
}

/// The forward filter, or with `smooth` the smoother, over a record.
///
/// # Errors
/// The estimator's error, prefixed by `path`.
pub fn estimate(
    cfg: &Config,
    samples: &[zupt_core::ImuSample],
    stance: Option<&[bool]>,
    smooth: bool,
    path: &Path,
) -> Result<Vec<Output>> {
    let r = if smooth {
        zupt_core::smoother::run(cfg, samples, stance)
    } else {
        navigator::run(cfg, samples, stance)
    };
    r.map_err(|source| crate::error::Error::Estimator {
        path: path.to_path_buf(),
        source,
    })
}

/// Run the command.
pub fn run(a: RunArgs) -> Result<()> {
    if let Some(out) = &a.output {
        check_output(&a.input, out, a.force)?;
    }
    if let Some(d) = &a.plot {
        crate::simulate::check_dir(d, a.force).map_err(|e| format!("--plot: {e}"))?;
    }
    if let Some(st) = &a.strides {
        check_output(&a.input, st, a.force)?;
        if a.output.as_deref() == Some(st.as_path()) {
            return Err(format!(
                "--strides {} is also --output: give the two files different names",
                st.display()
            )
            .into());
        }
    }
    if !(a.max_stance_gap.is_finite() && a.max_stance_gap > 0.0) {
        return Err(format!(
            "--max-stance-gap {}: must be finite and > 0 (s)",
            a.max_stance_gap
        )
        .into());
    }
    let sensorlogger = a.format == Some(Format::Sensorlogger)
        || (a.format.is_none() && zupt_core::sensorlogger::is_export(&a.input));
    if a.input.is_dir() && !sensorlogger {
        return run_dir(a);
    }
    if a.filter_noise.is_some_and(|n| n != FilterNoise::Openshoe) {
        return Err(format!(
            "{}: --filter-noise matched needs a directory written by `zupt simulate` (its IMU model); for a recording use --config or `zupt tune`",
            a.input.display()
        ).into());
    }
    let spec = a.input_spec()?;
    let (input, label) = if sensorlogger {
        let rec = zupt_core::sensorlogger::read(&a.input, &spec)?;
        (Prepared::record(rec, Format::Sensorlogger), a.input.clone())
    } else {
        let source = Source::new(&a.input)?;
        let label = source.label().to_path_buf();
        let format = match a.format {
            Some(f) => f,
            None => io::sniff_text(&source.head()?),
        };
        let input = if format == Format::Openshoe {
            let rec = io::parse_text(&label, &source.text()?, format, &spec)?;
            Prepared::record(rec, format)
        } else {
            Prepared::csv(source, format, &spec)?
        };
        (input, label)
    };
    if a.fill_gaps.is_some() && !input.is_delimited() {
        return Err(format!(
            "{}: --fill-gaps reads delimited files (csv, pyshoe, sensorconnect, xio); this input is read whole",
            label.display()
        )
        .into());
    }
    for n in &input.notes {
        eprintln!("zupt: note: {n}");
    }
    let cfg = build_config_dt(&a, input.format, input.mean_dt_s)?;
    if a.print_config {
        return print_config(&cfg);
    }
    let external = cfg.detector.kind == DetectorKind::External;
    if external && !input.has_stance {
        return Err(format!(
            "{}: --stance file needs a stance column (zv_shoe_opt or stance)",
            label.display()
        )
        .into());
    }
    let mut writer = a
        .output
        .as_deref()
        .map(|p| TrajectoryWriter::create(p, a.force))
        .transpose()?;
    let mut stats = Stats::new(
        input.n,
        input.mean_dt_s.unwrap_or(0.0),
        a.max_stance_gap,
        input.has_truth,
        a.plot.is_some(),
    );
    stream(
        &input,
        &label,
        &cfg,
        external,
        a.smooth,
        writer.as_mut(),
        &mut stats,
    )?;
    let variant = a.variant.unwrap_or(zupt_core::config::DEFAULT_VARIANT);
    let filled = input.filled();
    let mut warnings = input.warnings.clone();
    warnings.extend(a.rate.and_then(|rate| filled.warning(&label, rate)));
    warnings.extend(period_warning(&cfg, input.mean_dt_s));
    let mut j = stats.summary(&cfg, warnings, variant);
    if a.fill_gaps.is_some() {
        let f = filled;
        j["checks"]["filled_samples"] = f.samples.into();
        j["checks"]["filled_gaps"] = f.gaps.into();
    }
    report_warnings(&j);
    if let Some(w) = writer {
        w.commit()?;
    }
    if let Some(p) = &a.strides {
        crate::trajectory::write_strides(p, a.force, &stats.all_strides())?;
    }
    if let (Some(d), Some(p)) = (&a.plot, &stats.plot) {
        plot_points(d, a.force, &p.points)?;
        plot_strides(d, &stats.all_strides())?;
    }
    if a.summary_json {
        print_json(&j)?;
    }
    strict(&a, &j)
}

/// `--plot DIR`: `ground_track`, `height` and `stance` over time, each as PNG and SVG; a
/// non-empty directory is refused unless `force`.
///
/// # Errors
/// A message naming the directory or file.
pub fn plot_run(dir: &Path, force: bool, out: &[Output]) -> Result<()> {
    let step = (out.len() / crate::pipeline::PLOT_POINTS).max(1);
    let points: Vec<_> = out
        .iter()
        .step_by(step)
        .map(|o| (o.t_s, o.state.pos_m, o.stance))
        .collect();
    plot_points(dir, force, &points)
}

/// [`plot_run`] on `(t_s, position NED m, stance)` points.
///
/// # Errors
/// A message naming the directory or file.
pub fn plot_points(dir: &Path, force: bool, points: &[crate::pipeline::PlotPoint]) -> Result<()> {
    use crate::plot::{lines, Series};
    crate::simulate::prepare_dir(dir, force)?;
    let pick = |f: &dyn Fn(&crate::pipeline::PlotPoint) -> (f64, f64)| -> Vec<(f64, f64)> {
        points.iter().map(f).collect()
    };
    let track = pick(&|o| (o.1.y, o.1.x));
    let height = pick(&|o| (o.0, -o.1.z));
    let stance = pick(&|o| (o.0, o.2 as u8 as f64));
    for ext in ["png", "svg"] {
        let one = |points| {
            [Series {
                label: "estimate".into(),
                points,
            }]
        };
        lines(
            &dir.join(format!("ground_track.{ext}")),
            "ground track",
            "east (m)",
            "north (m)",
            &one(&track),
            true,
        )?;
        lines(
            &dir.join(format!("height.{ext}")),
            "height over time",
            "time (s)",
            "height (m)",
            &one(&height),
            false,
        )?;
        lines(
            &dir.join(format!("stance.{ext}")),
            "stance (1) over time",
            "time (s)",
            "stance",
            &one(&stance),
            false,
        )?;
    }
    Ok(())
}

/// `--plot DIR`'s `stride_length` and `stride_speed` over time (each stride at its end), PNG
/// and SVG, into a directory [`plot_points`] prepared.
///
/// # Errors
/// A message naming the file.
pub fn plot_strides(dir: &Path, strides: &[zupt_core::strides::Stride]) -> Result<()> {
    use crate::plot::{lines, Series};
    let pick = |f: fn(&zupt_core::strides::Stride) -> f64| -> Vec<(f64, f64)> {
        strides.iter().map(|s| (s.t_end_s, f(s))).collect()
    };
    let (length, speed) = (pick(|s| s.length_m), pick(|s| s.speed_m_s));
    let one = |points| {
        [Series {
            label: "estimate".into(),
            points,
        }]
    };
    for ext in ["png", "svg"] {
        lines(
            &dir.join(format!("stride_length.{ext}")),
            "stride length",
            "time (s)",
            "stride length (m)",
            &one(&length),
            false,
        )?;
        lines(
            &dir.join(format!("stride_speed.{ext}")),
            "stride speed",
            "time (s)",
            "speed (m/s)",
            &one(&speed),
            false,
        )?;
    }
    Ok(())
}

/// With `--strict`, an error when the summary has warnings.
fn strict(a: &RunArgs, j: &serde_json::Value) -> Result<()> {
    let n = j["warnings"].as_array().map_or(0, Vec::len);
    if a.strict && n > 0 {
        return Err(crate::error::Error::Strict(n));
    }
    Ok(())
}

/// Print `cfg` as TOML on stdout.
fn print_config(cfg: &Config) -> Result<()> {
    print_text(&toml::to_string(cfg)?)
}

/// `zupt run --input DIR` on a directory written by `zupt simulate`.
fn run_dir(a: RunArgs) -> Result<()> {
    let dir = a.input.clone();
    if !dir.join("config.toml").is_file() || !dir.join("imu.csv").is_file() {
        return Err(format!(
            "{}: a directory input is one written by `zupt simulate` (imu.csv, truth.csv, checkpoints.csv, config.toml) or a phone's Sensor Logger export (Gyroscope.csv with TotalAcceleration.csv, or Accelerometer.csv with Gravity.csv); this one is neither: give a file",
            dir.display()
        )
        .into());
    }
    let spec = crate::simulate::read_spec(&dir.join("config.toml"))?;
    let imu_path = dir.join("imu.csv");
    let rec = io::read(&imu_path, Format::Csv)?;
    report_notes(&rec);
    let mut cfg = build_config(
        &RunArgs {
            input: imu_path.clone(),
            format: Some(Format::Csv),
            config: None,
            ..a.clone()
        },
        Format::Csv,
        &rec,
    )?;
    cfg.gravity_m_s2 = spec.gravity_m_s2;
    cfg.sample_period_s = 1.0 / spec.imu.output_rate_hz;
    let noise = a.filter_noise.unwrap_or_default();
    if noise != FilterNoise::Openshoe {
        let r = filter_noise::stance_residual(&spec, cfg.detector.kind, noise)?;
        eprintln!(
            "matched filter noise: stance residual {:.4} m/s, {:.4} rad/s RMS per axis; unmodelled sensor and integration error {:.4} m/s², {:.5} rad/s per sample ({} calibration walks)",
            r.vel_rms_m_s,
            r.rate_rms_rad_s,
            r.mechanization_acc_m_s2,
            r.mechanization_gyro_rad_s,
            filter_noise::CALIBRATION_WALKS
        );
        filter_noise::apply(noise, &spec, &r, &mut cfg);
    }
    if let Some(p) = &a.config {
        let text = std::fs::read_to_string(p).map_err(|e| crate::error::Error::io(p, e))?;
        cfg = Config::from_toml_over(&cfg, &text, p)?;
    }
    if let Some(h) = a.height_hold {
        cfg.height_hold.mode = h;
    }
    if a.print_config {
        return print_config(&cfg);
    }
    let stance = if cfg.detector.kind == DetectorKind::External {
        Some(
            rec.stance
                .as_deref()
                .ok_or_else(|| format!("{}: no stance column", imu_path.display()))?,
        )
    } else {
        None
    };
    let out = estimate(&cfg, &rec.samples, stance, a.smooth, &imu_path)?;
    let mut j = summary(
        &cfg,
        &rec,
        &out,
        a.variant.unwrap_or(zupt_core::config::DEFAULT_VARIANT),
        a.max_stance_gap,
    );
    report_warnings(&j);
    if let Some(p) = &a.output {
        write_trajectory(p, a.force, &out)?;
    }
    if let Some(p) = &a.strides {
        let mut t = zupt_core::strides::StrideTracker::new();
        let mut rows = Vec::new();
        for o in &out {
            t.push(o.t_s, o.state.pos_m.into(), o.euler_rad.z, o.stance, |s| {
                rows.push(*s)
            });
        }
        t.finish(|s| rows.push(*s));
        crate::trajectory::write_strides(p, a.force, &rows)?;
    }
    if a.summary_json {
        let cps = crate::simulate::read_checkpoints(&dir.join("checkpoints.csv"))?;
        j["distance_m"] = spec.stats.map(|s| s.distance_m).unwrap_or(f64::NAN).into();
        if let Some((h, v, y)) = checkpoint_errors(&out, &cps) {
            j["checkpoint_rms_horizontal_m"] = h.into();
            j["checkpoint_rms_height_m"] = v.into();
            j["checkpoint_rms_yaw_deg"] = y.into();
        }
        if let Some((h, v)) = end_error_to_truth(&out, &cps) {
            j["end_error_to_truth_horizontal_m"] = h.into();
            j["end_error_to_truth_vertical_m"] = v.into();
        }
        print_json(&j)?;
    }
    strict(&a, &j)
}

/// Print a JSON value and a newline on stdout; a closed or full stdout is an error, not a panic.
///
/// # Errors
/// The write error.
pub fn print_json(j: &serde_json::Value) -> Result<()> {
    print_text(&format!("{j}\n"))
}

/// Write `text` on stdout; a closed or full stdout is an error, not a panic.
///
/// # Errors
/// The write error.
pub fn print_text(text: &str) -> Result<()> {
    let mut o = std::io::stdout().lock();
    o.write_all(text.as_bytes())
        .and_then(|_| o.flush())
        .map_err(crate::error::Error::Stdout)
}

/// Print the summary's sanity report on stderr in two lines, then its `warnings`, one a line.
pub fn report_warnings(j: &serde_json::Value) {
    let c = &j["checks"];
    let f = |k: &str| c[k].as_f64().unwrap_or(f64::NAN);
    let b = |i: usize| c["gyro_bias_at_rest_rad_s"][i].as_f64().unwrap_or(f64::NAN);
    eprintln!(
        "zupt: checks: {:.2} Hz (jitter {:.1} %), at-rest |f| {:.3} m/s² against g = {:.4}, at-rest rate [{:.4}, {:.4}, {:.4}] rad/s",
        f("rate_hz"),
        100.0 * f("jitter_fraction"),
        f("gravity_at_rest_m_s2"),
        f("gravity_configured_m_s2"),
        b(0),
        b(1),
        b(2)
    );
    eprintln!(
        "zupt: checks: stance {:.1} % in {} phases, longest gap {:.2} s, {} warnings",
        100.0 * f("stance_fraction"),
        c["stance_count"],
        f("longest_stance_gap_s"),
        j["warnings"].as_array().map_or(0, Vec::len)
    );
    for n in c["notes"].as_array().into_iter().flatten() {
        if let Some(n) = n.as_str() {
            eprintln!("zupt: note: {n}");
        }
    }
    for w in j["warnings"].as_array().into_iter().flatten() {
        if let Some(w) = w.as_str() {
            eprintln!("zupt: warning: {w}");
        }
    }
}

/// Print the reader's decisions on stderr, one line each.
pub fn report_notes(rec: &io::Record) {
    for n in &rec.notes {
        eprintln!("zupt: note: {n}");
    }
}

/// The summary object of a run; `max_gap_s` (s) is the stance-gap limit of its warnings.
pub fn summary(
    cfg: &Config,
    rec: &io::Record,
    out: &[Output],
    variant: u8,
    max_gap_s: f64,
) -> serde_json::Value {
    let n = rec.samples.len();
    let mean_dt = rec.mean_dt_s().unwrap_or(0.0);
    let mut stats = Stats::new(n, mean_dt, max_gap_s, rec.truth_pos_m.is_some(), false);
    for (k, s) in rec.samples.iter().enumerate() {
        stats.input(s, rec.truth_pos_m.as_ref().map(|p| p[k]));
    }
    for o in out {
        stats.output(o);
    }
    stats.aligned = zupt_core::navigator::alignment_of(cfg, &rec.samples);
    stats.summary(cfg, rec.warnings.clone(), variant)
}
