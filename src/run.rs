//! `zupt run`.

use crate::error::Result;
use std::path::{Path, PathBuf};

use clap::Args;

use crate::engine::{self, Estimator, Input, Outputs, Plan};
use crate::stdout::{print_json, print_text};
use zupt_core::detector::DetectorKind;
use zupt_core::io::Format;

/// Options of `zupt run`.
#[derive(Args, Clone)]
pub struct RunArgs {
    /// IMU log to process, `-` for standard input, or a directory written by `zupt simulate`.
    /// Twice for both feet, the left foot's first: one trajectory, strides file and summary
    /// per foot (`--output T.csv` writes `T_left.csv` and `T_right.csv`), both in one `--plot`.
    #[arg(long, required = true)]
    pub input: Vec<PathBuf>,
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
    /// only checked for order, and samples the stamps show as lost vanish, so it hides lost
    /// samples (add --fill-gaps to fill them at this rate). For Xsens's PacketCounter it is
    /// the counter's rate instead.
    #[arg(long)]
    pub rate: Option<f64>,
    /// Fill samples lost in gaps of the time stamps up to this long (s) by linear
    /// interpolation, with a warning (a logger that drops packets). Regular time stamps are
    /// filled on their own period up to 0.15 s by default; with --rate or a packet counter,
    /// at that rate. Delimited files only.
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
    /// Where the gyro-bias state starts: zero (default, OpenShoe's), or stand (the mean rate
    /// of the record's initial stand, at least 0.5 s from its start, for a gyro whose bias is
    /// stable but not calibrated out; it hurts a gyro whose bias drifts after power-on).
    /// Config key `gyro_bias_init`.
    #[arg(long, value_name = "zero|stand")]
    pub gyro_bias: Option<zupt_core::config::GyroBiasInit>,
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
            input: vec![input],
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
            gyro_bias: None,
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
            gyro_bias: self.gyro_bias,
            filter_noise: self.filter_noise,
            smooth: self.smooth,
        }
    }

    /// The typed plan of these options for `input` (one foot of two with `foot`): the one
    /// place where flags become the engine's values.
    ///
    /// # Errors
    /// A message for a `--rate` or `--fill-gaps` out of range.
    pub fn plan(&self, input: &Path, foot: Option<Foot>) -> Result<Plan> {
        let each = |p: &Option<PathBuf>| match foot {
            Some(f) => p.as_deref().map(|p| f.path(p)),
            None => p.clone(),
        };
        Ok(Plan {
            input: Input::classify(input, self.format),
            format: self.format,
            spec: self.input_spec()?,
            estimator: self.estimator(),
            outputs: Outputs {
                trajectory: each(&self.output),
                strides: each(&self.strides),
                plot: if foot.is_some() {
                    None
                } else {
                    self.plot.clone()
                },
                force: self.force,
                keep_trajectory: false,
                keep_plot_points: foot.is_some() && self.plot.is_some(),
            },
            max_stance_gap_s: self.max_stance_gap,
        })
    }
}

/// One foot of `zupt run --input LEFT --input RIGHT`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Foot {
    /// The first `--input`.
    Left,
    /// The second `--input`.
    Right,
}

impl Foot {
    /// `left` or `right`: the summary's key, the legend and the outputs' suffix.
    pub fn name(self) -> &'static str {
        match self {
            Foot::Left => "left",
            Foot::Right => "right",
        }
    }

    /// This foot's file for an output named `p`: `track.csv` → `track_left.csv`.
    pub fn path(self, p: &Path) -> PathBuf {
        let stem = p
            .file_stem()
            .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
        let name = match p.extension() {
            Some(e) => format!("{stem}_{}.{}", self.name(), e.to_string_lossy()),
            None => format!("{stem}_{}", self.name()),
        };
        p.with_file_name(name)
    }

    /// The foot a file's name says it holds, by a word of its stem (`…_lf.txt`, `left.csv`,
    /// `walk-R.csv`; not `straight.csv`), if any.
    pub fn named(p: &Path) -> Option<Foot> {
        let stem = p.file_stem()?.to_string_lossy().to_lowercase();
        let words: Vec<&str> = stem.split(['_', '-', '.', ' ']).collect();
        let says = |names: [&str; 3]| words.iter().any(|w| names.contains(w));
        match (says(["left", "lf", "l"]), says(["right", "rf", "r"])) {
            (true, false) => Some(Foot::Left),
            (false, true) => Some(Foot::Right),
            _ => None,
        }
    }
}

/// How much shorter (as a fraction of the longer) one foot's record may be for the two to be
/// taken as the same walk by [`feet_warning`]: a logger's lost packets or a late start shorten
/// one file by a few per cent (the shared Xsens walk 10-3: 37.68 s against 37.99 s).
pub const SAME_WALK_DURATION_FRACTION: f64 = 0.9;

/// The cross-foot check of `zupt run --input LEFT --input RIGHT`: the two feet of one walk
/// alternate (in walking and in running each foot's swing lies within the other's stance or
/// a flight between two stances), so their stance phases, after merging fragments
/// (`strides.stance_phases`), differ by at most one. A larger difference means that one
/// detector missed foot-flats or split them beyond merging; the warning goes to the foot with
/// fewer phases, where a missed foot-flat is the likely cause (fragments are merged). Records
/// whose durations differ by more than [`SAME_WALK_DURATION_FRACTION`] are not compared.
/// Arguments: each foot's stance phases and record duration (s).
pub fn feet_warning(left: (u64, f64), right: (u64, f64)) -> Option<(Foot, String)> {
    let ((nl, tl), (nr, tr)) = (left, right);
    let same_walk =
        tl.is_finite() && tr.is_finite() && tl.min(tr) >= SAME_WALK_DURATION_FRACTION * tl.max(tr);
    if !same_walk || nl.abs_diff(nr) < 2 {
        return None;
    }
    let (l, r) = ((Foot::Left, nl, tl), (Foot::Right, nr, tr));
    let ((few, n, t_few), (many, m, t_many)) = if nl < nr { (l, r) } else { (r, l) };
    let missed = match m - n - 1 {
        1 => "a foot-flat or more".to_owned(),
        k => format!("{k} foot-flats or more"),
    };
    Some((
        few,
        format!(
            "the {} foot has {n} stance phases and the {} foot {m} over the same walk ({t_few:.1} s and {t_many:.1} s): \
             the feet alternate, so the counts differ by at most 1; the {} foot's detector likely missed \
             {missed} (or the {} foot's split some): look at its `stance` column (--output, --plot), \
             and where foot-flats are missed a fixed threshold between their level and the swing's \
             (--stance shoe --threshold γ) finds them",
            few.name(),
            many.name(),
            few.name(),
            many.name(),
        ),
    ))
}

/// The two `--input`s as (foot, path), the left foot's first.
///
/// # Errors
/// More than two inputs, one file twice, or names that say the order is swapped.
fn feet(inputs: &[PathBuf]) -> Result<[(Foot, &Path); 2]> {
    let [l, r] = inputs else {
        return Err(format!(
            "--input given {} times: give one file, or two (the left foot's, then the right's)",
            inputs.len()
        )
        .into());
    };
    if l == r {
        return Err(format!(
            "--input {} is given twice: give the left foot's file, then the right's",
            l.display()
        )
        .into());
    }
    match (Foot::named(l), Foot::named(r)) {
        (Some(Foot::Right), Some(Foot::Left)) => Err(format!(
            "--input: the left foot's file comes first, but {} is named as the right foot's and {} as the left's: swap them",
            l.display(),
            r.display()
        )
        .into()),
        (Some(a), Some(b)) if a == b => Err(format!(
            "--input: {} and {} are both named as the {} foot's: give the left foot's file, then the right's",
            l.display(),
            r.display(),
            a.name()
        )
        .into()),
        _ => Ok([(Foot::Left, l.as_path()), (Foot::Right, r.as_path())]),
    }
}

/// The walk of a directory that holds one sensor's file per foot (`…_lf.txt` and `…_rf.txt`,
/// `left.csv` and `right.csv`): the two files, left first. `Ok(None)`: the directory holds no
/// file named for a foot (a simulated directory, a Sensor Logger export, anything else).
///
/// # Errors
/// Files of more than one walk (a pair is named by its stem without the foot's word), or one
/// foot alone: the message lists them and names the fix.
pub fn foot_pair(dir: &Path) -> Result<Option<[PathBuf; 2]>> {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return Ok(None);
    };
    // Per walk (the stem without its foot word): its left and right files.
    let mut walks = std::collections::BTreeMap::<String, [Vec<PathBuf>; 2]>::new();
    for e in rd.flatten() {
        let p = e.path();
        let hidden = p
            .file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with('.'));
        if hidden || !p.is_file() {
            continue;
        }
        let Some(foot) = Foot::named(&p) else {
            continue;
        };
        let stem = p
            .file_stem()
            .map(|s| s.to_string_lossy().to_lowercase())
            .unwrap_or_default();
        let walk: Vec<&str> = stem
            .split(['_', '-', '.', ' '])
            .filter(|w| Foot::named(Path::new(w)).is_none())
            .collect();
        walks.entry(walk.join("-")).or_default()[foot as usize].push(p);
    }
    if walks.is_empty() {
        return Ok(None);
    }
    for [l, r] in walks.values_mut() {
        l.sort();
        r.sort();
    }
    match walks.values().next() {
        Some([l, r]) if walks.len() == 1 && l.len() == 1 && r.len() == 1 => {
            Ok(Some([l[0].clone(), r[0].clone()]))
        }
        _ => {
            let files: Vec<String> = walks
                .values()
                .flat_map(|[l, r]| l.iter().chain(r))
                .map(|p| {
                    p.file_name()
                        .unwrap_or_default()
                        .to_string_lossy()
                        .into_owned()
                })
                .collect();
            Err(format!(
                "{}: a directory of both feet holds one walk, one file per foot; this one holds {}: give --input LEFT --input RIGHT",
                dir.display(),
                files.join(", ")
            )
            .into())
        }
    }
}

/// The two files of both feet, left first, as `zupt run` takes them: two paths (checked as
/// for `--input LEFT --input RIGHT`), or one directory of one walk's pair ([`foot_pair`]).
///
/// # Errors
/// More than two paths, one file twice, names that say the order is swapped; as
/// [`foot_pair`] for a directory, and a directory without files named for a foot.
pub fn both_feet(inputs: &[PathBuf]) -> Result<[PathBuf; 2]> {
    if let [dir] = inputs {
        return foot_pair(dir)?.ok_or_else(|| {
            format!(
                "{}: no file named for a foot (…_lf, …_rf, left, right): give the left foot's file, then the right's",
                dir.display()
            )
            .into()
        });
    }
    let [(_, l), (_, r)] = feet(inputs)?;
    Ok([l.to_path_buf(), r.to_path_buf()])
}

/// Run the command.
pub fn run(a: RunArgs) -> Result<()> {
    if a.input.len() != 1 {
        return run_feet(&a);
    }
    let simulated = a.input[0].join("config.toml").is_file();
    if a.input[0].is_dir() && !simulated && a.format.is_none() {
        if let Some(pair) = foot_pair(&a.input[0])? {
            eprintln!(
                "zupt: note: {}: both feet: {} (left) and {} (right)",
                a.input[0].display(),
                pair[0].display(),
                pair[1].display()
            );
            return run_feet(&RunArgs {
                input: pair.to_vec(),
                ..a
            });
        }
    }
    let plan = a.plan(&a.input[0], None)?;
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
    j.report_warnings();
    if a.summary_json {
        print_json(&j.to_json())?;
    }
    let n = j.warnings.len();
    if a.strict && n > 0 {
        return Err(crate::error::Error::Strict(n));
    }
    Ok(())
}

/// `zupt run --input LEFT --input RIGHT`: each foot's own run, as alone, with its outputs
/// suffixed (`_left`, `_right`); one `--plot` with both tracks; one summary object
/// `{"left": …, "right": …}`. Every output of both feet is checked before either input is
/// read.
///
/// # Errors
/// As [`run`], for either foot (the error names its file).
fn run_feet(a: &RunArgs) -> Result<()> {
    let feet = feet(&a.input)?;
    let plans = feet
        .iter()
        .map(|(foot, p)| a.plan(p, Some(*foot)))
        .collect::<Result<Vec<_>>>()?;
    for (k, plan) in plans.iter().enumerate() {
        engine::check_outputs(plan)?;
        // Neither foot writes over the other's input.
        let other = plans[1 - k].input.label();
        for out in [&plan.outputs.trajectory, &plan.outputs.strides]
            .into_iter()
            .flatten()
        {
            engine::check_output(other, out, a.force)?;
        }
    }
    if let Some(d) = &a.plot {
        crate::outdir::check_dir(d, a.force, crate::outdir::DirKind::Plot)
            .map_err(|e| format!("--plot: {e}"))?;
    }
    let mut reports = Vec::with_capacity(2);
    let mut configs = String::new();
    for ((foot, path), plan) in feet.iter().zip(&plans) {
        let loaded = engine::prepare(plan)?;
        for n in &loaded.prepared.notes {
            eprintln!("zupt: note: {}: {n}", foot.name());
        }
        let cfg = engine::config(plan, &loaded)?;
        if a.print_config {
            configs += &format!(
                "# {} foot: {}\n{}\n",
                foot.name(),
                path.display(),
                toml::to_string(&cfg)?
            );
            continue;
        }
        reports.push(engine::run_loaded(plan, &loaded, cfg)?);
    }
    if a.print_config {
        return print_text(&configs);
    }
    if let Some(d) = &a.plot {
        let tracks: Vec<engine::pictures::Track> = feet
            .iter()
            .zip(&reports)
            .map(|((foot, _), r)| engine::pictures::Track {
                label: foot.name(),
                points: &r.plot_points,
                strides: &r.strides,
            })
            .collect();
        engine::pictures::plot_tracks(d, a.force, &tracks)?;
    }
    let phases = |r: &engine::Report| (r.summary.strides.stance_phases, r.summary.duration_s);
    if let [l, r] = reports.as_mut_slice() {
        if let Some((foot, w)) = feet_warning(phases(l), phases(r)) {
            let r = if foot == Foot::Left { l } else { r };
            r.summary.warnings.push(w);
        }
    }
    let mut both = serde_json::Map::new();
    let mut n = 0;
    for ((foot, _), r) in feet.iter().zip(&reports) {
        r.summary.report_warnings();
        n += r.summary.warnings.len();
        both.insert(foot.name().into(), r.summary.to_json());
    }
    if a.summary_json {
        print_json(&serde_json::Value::Object(both))?;
    }
    if a.strict && n > 0 {
        return Err(crate::error::Error::Strict(n));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Alternating feet differ by at most one stance phase: one is no warning, two warn the
    /// foot with fewer, and records of different lengths are not compared.
    #[test]
    fn the_feet_alternate() {
        assert_eq!(feet_warning((18, 30.0), (17, 30.0)), None);
        assert_eq!(feet_warning((17, 30.0), (17, 29.0)), None);
        let (foot, w) = feet_warning((18, 37.7), (16, 38.0)).unwrap();
        assert_eq!(foot, Foot::Right);
        assert!(
            w.contains("right foot has 16 stance phases and the left foot 18")
                && w.contains("missed a foot-flat or more")
                && w.contains("--stance shoe --threshold"),
            "{w}"
        );
        let (foot, w) = feet_warning((10, 30.0), (14, 30.0)).unwrap();
        assert_eq!(foot, Foot::Left);
        assert!(w.contains("missed 3 foot-flats or more"), "{w}");
        // Not the same walk: one record a fifth shorter.
        assert_eq!(feet_warning((10, 24.0), (14, 30.0)), None);
        assert_eq!(feet_warning((10, f64::NAN), (14, 30.0)), None);
    }
}
