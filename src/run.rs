//! `zupt run`.

use crate::error::Result;
use std::path::PathBuf;

use clap::Args;

use crate::engine::{self, Estimator, Input, Outputs, Plan};
use crate::stdout::{print_json, print_text, report_warnings};
use zupt_core::detector::DetectorKind;
use zupt_core::io::Format;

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
    pub stance: Option<DetectorKind>,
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
    #[arg(long, default_value_t = engine::MAX_STANCE_GAP_S)]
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
    /// Force a uniform time base at this rate (Hz): every row is re-timed, the time stamps are
    /// only checked for order, and samples the stamps show as lost vanish (see --fill-gaps).
    /// For Xsens's PacketCounter it is the counter's rate instead.
    #[arg(long)]
    pub rate: Option<f64>,
    /// With --rate: fill samples lost in gaps of the time stamps up to this long (s) by linear
    /// interpolation, with a warning (a logger that drops packets). Delimited files only.
    #[arg(long, value_name = "SECONDS")]
    pub fill_gaps: Option<f64>,
    /// Skip this many lines before the header, unread (a vendor's preamble).
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub skip_rows: usize,
    /// Lines that start with this prefix are comments, skipped anywhere (`//` for Xsens).
    #[arg(long, value_name = "PREFIX")]
    pub comment: Option<String>,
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
            max_stance_gap: engine::MAX_STANCE_GAP_S,
            columns: None,
            acc_unit: Default::default(),
            gyro_unit: Default::default(),
            time_unit: Default::default(),
            axes: Default::default(),
            rate: None,
            fill_gaps: None,
            skip_rows: 0,
            comment: None,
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
            if !(engine::MIN_IMU_RATE_HZ..=engine::MAX_IMU_RATE_HZ).contains(&r) {
                return Err(format!(
                    "--rate {r}: an IMU's sample rate is {} Hz to {} Hz",
                    engine::MIN_IMU_RATE_HZ,
                    engine::MAX_IMU_RATE_HZ
                )
                .into());
            }
        }
        if let Some(g) = self.fill_gaps {
            // Without --rate a packet counter's rate fills (checked when the format is known).
            let rate = self.rate.unwrap_or(0.0);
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
            skip_rows: self.skip_rows,
            comment: self.comment.clone(),
            ..Default::default()
        })
    }

    /// The estimator's settings these options give.
    pub fn estimator(&self) -> Estimator {
        Estimator {
            variant: self.variant,
            config_file: self.config.clone(),
            detector: self.stance,
            threshold: self.threshold,
            window: self.window,
            openshoe_bias_zeroing: self.openshoe_bias_zeroing,
            height_hold: self.height_hold,
            filter_noise: self.filter_noise,
            smooth: self.smooth,
        }
    }

    /// The typed plan of these options: the one place where flags become the engine's values.
    ///
    /// # Errors
    /// A message for a `--rate` or `--fill-gaps` out of range.
    pub fn plan(&self) -> Result<Plan> {
        Ok(Plan {
            input: Input::classify(&self.input, self.format),
            format: self.format,
            spec: self.input_spec()?,
            estimator: self.estimator(),
            outputs: Outputs {
                trajectory: self.output.clone(),
                strides: self.strides.clone(),
                plot: self.plot.clone(),
                force: self.force,
                keep_trajectory: false,
            },
            max_stance_gap_s: self.max_stance_gap,
        })
    }
}

/// Run the command.
pub fn run(a: RunArgs) -> Result<()> {
    let plan = a.plan()?;
    engine::check_outputs(&plan)?;
    let loaded = engine::prepare(&plan)?;
    for n in &loaded.prepared.notes {
        eprintln!("zupt: note: {n}");
    }
    let cfg = engine::config(&plan, &loaded)?;
    if a.print_config {
        return print_text(&toml::to_string(&cfg)?);
    }
    let report = engine::run_loaded(&plan, &loaded, cfg)?;
    let j = &report.summary;
    report_warnings(j);
    if a.summary_json {
        print_json(j)?;
    }
    let n = j["warnings"].as_array().map_or(0, Vec::len);
    if a.strict && n > 0 {
        return Err(crate::error::Error::Strict(n));
    }
    Ok(())
}
