//! `zupt montecarlo` and `zupt merge`: the paper's comparisons as statistics over simulated walks.
//!
//! A trial is one simulated walk plus one IMU realisation; every requested variant runs on the
//! same samples (a paired design). Trials run in parallel (rayon); each trial's seeds derive
//! from the experiment seed and the trial's index only, so results do not depend on the number
//! of threads, and the output is sorted by trial. Finished trials are appended to
//! `DIR/trials.jsonl` as they finish, so an interrupted run keeps them and `--resume` continues.

use crate::error::Result;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use clap::Args;
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use zupt_core::{navigator, Config};
use zupt_gait_sim::gait::{FootMotion, GaitKind, GaitParams, Physics, GRAVITY};
use zupt_gait_sim::imu_model::Clipped;
use zupt_gait_sim::scenario::{Scenario, ScenarioParams};

use crate::filter_noise::{self, FilterNoise, StanceResidual};
use crate::outdir::{self, DirKind};
use crate::seed::mix;
use crate::simulate::{self, SimSpec};

mod args;
mod experiment;
mod report;
mod stats;
mod trial;
mod walks;

pub use args::{List, McStance, Shard};
use experiment::*;
pub use experiment::{experiment_of, MAX_TRIALS};
pub use report::*;
#[allow(unused_imports)]
use report::*;
pub use stats::*;
pub use trial::*;
#[allow(unused_imports)]
use trial::*;

/// Options of `zupt montecarlo`.
#[derive(Args, Clone)]
pub struct McArgs {
    /// TOML file with any of the keys of the experiment (see `summary.json`'s `experiment`).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Trials per cell (variant × IMU × harshness × rate).
    #[arg(long)]
    pub trials: Option<usize>,
    /// Variants, comma-separated (1–7).
    #[arg(long)]
    pub variants: Option<List<u8>>,
    /// IMU presets, comma-separated.
    #[arg(long)]
    pub imu: Option<List<String>>,
    /// Harshness values, comma-separated.
    #[arg(long)]
    pub harshness: Option<List<f64>>,
    /// IMU output rates (Hz), comma-separated.
    #[arg(long)]
    pub rate: Option<List<f64>>,
    /// Gait speeds (m/s), comma-separated: one cell each (0.5–2.0 walking, 2.5–4.0 running;
    /// `GaitParams::at_speed`). Default: the simulator's default walk.
    #[arg(long)]
    pub speed: Option<List<f64>>,
    /// Gait of `--speed`: walk or run.
    #[arg(long)]
    pub gait: Option<GaitKind>,
    /// Out-of-plane foot motion of the simulated walks: planar (default) or natural
    /// (`zupt simulate --foot-motion`).
    #[arg(long)]
    pub foot_motion: Option<FootMotion>,
    /// How the simulated walks' world is stepped: multi-rate (default) or single
    /// (`zupt simulate --physics`).
    #[arg(long)]
    pub physics: Option<Physics>,
    /// Scenario: straight, rectangle, figure8, random, stairs, corridor.
    #[arg(long)]
    pub scenario: Option<Scenario>,
    /// Experiment seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Stance: adaptive (the estimator's default detector), shoe (fixed threshold) or truth.
    #[arg(long)]
    pub stance: Option<McStance>,
    /// Evaluate the smoothed tracks (Rauch–Tung–Striebel) instead of the forward filter's.
    #[arg(long)]
    pub smooth: bool,
    /// The filter's noise values: OpenShoe's (default), or matched to the simulated IMU's
    /// error model and the simulator's residual stance motion.
    #[arg(long, value_enum)]
    pub filter_noise: Option<FilterNoise>,
    /// Distinct walks per cell; each is reused across `--noise-seeds` IMU realisations.
    #[arg(long)]
    pub walks: Option<usize>,
    /// IMU realisations per walk.
    #[arg(long)]
    pub noise_seeds: Option<usize>,
    /// A walk library: every simulated walk is stored in DIR, keyed by all it depends on and
    /// the simulator's build, and read back by any later run that needs it (results are the
    /// same bits; a damaged or stale entry is simulated again). Off by default.
    #[arg(long, value_name = "DIR")]
    pub walk_cache: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "montecarlo")]
    pub out: PathBuf,
    /// Run only trials with index ≡ I (mod N), as `I/N`, and write partial results.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<Shard>,
    /// Tune the SHOE threshold γ on separate training walks first (variant 1's mean eq. 20
    /// error over `--tune-trials` walks, γ on a grid 10^(k/2), k = 4…12), then evaluate with it.
    #[arg(long)]
    pub tune_threshold: bool,
    /// Training walks per grid point for `--tune-threshold`.
    #[arg(long, default_value_t = DEFAULT_TUNE_TRIALS)]
    pub tune_trials: usize,
    /// Continue an interrupted run in `--out`.
    #[arg(long)]
    pub resume: bool,
    /// Write into a non-empty output directory.
    #[arg(long)]
    pub force: bool,
    /// Print `summary.md` on stdout when done (the CLI does; a library caller may not want it).
    #[arg(skip = true)]
    pub print_summary: bool,
}

impl McArgs {
    /// The options of `zupt montecarlo --out OUT` with nothing else given (the command line's
    /// defaults), printing nothing on stdout.
    pub fn new(out: PathBuf) -> Self {
        Self {
            config: None,
            trials: None,
            variants: None,
            imu: None,
            harshness: None,
            rate: None,
            speed: None,
            gait: None,
            foot_motion: None,
            physics: None,
            scenario: None,
            seed: None,
            stance: None,
            smooth: false,
            filter_noise: None,
            walks: None,
            noise_seeds: None,
            walk_cache: None,
            out,
            shard: None,
            tune_threshold: false,
            tune_trials: DEFAULT_TUNE_TRIALS,
            resume: false,
            force: false,
            print_summary: false,
        }
    }
}

/// Training walks per grid point of `--tune-threshold` by default.
pub const DEFAULT_TUNE_TRIALS: usize = 8;

/// Options of `zupt merge`.
#[derive(Args)]
pub struct MergeArgs {
    /// Shard directories.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Write into a non-empty output directory.
    #[arg(long)]
    pub force: bool,
    /// Print `summary.md` on stdout when done.
    #[arg(skip = true)]
    pub print_summary: bool,
}

/// The experiment: every knob, written into `summary.json` so that a run can be repeated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Experiment {
    /// Trials per cell.
    pub trials: usize,
    /// Variants.
    pub variants: Vec<u8>,
    /// IMU presets.
    pub imu: Vec<String>,
    /// Harshness values.
    pub harshness: Vec<f64>,
    /// IMU output rates (Hz).
    pub rate_hz: Vec<f64>,
    /// Scenario.
    pub scenario: Scenario,
    /// Scenario settings.
    pub scenario_params: ScenarioParams,
    /// Experiment seed.
    pub seed: u64,
    /// Where the stance comes from.
    pub stance: McStance,
    /// Smoothed tracks instead of the forward filter's.
    pub smooth: bool,
    /// SHOE threshold γ.
    pub detector_threshold: f64,
    /// Distinct walks per cell (0: one per trial).
    pub walks: usize,
    /// Where the filter's noise values come from.
    pub filter_noise: FilterNoise,
    /// Gait of `speed_m_s`.
    pub gait: GaitKind,
    /// Gait speeds (m/s), a cell each; empty: the default walk.
    pub speed_m_s: Vec<f64>,
    /// Out-of-plane foot motion of the walks.
    pub foot_motion: FootMotion,
    /// How the walks' world is stepped.
    pub physics: Physics,
}

impl Default for Experiment {
    fn default() -> Self {
        Self {
            trials: 64,
            variants: (1..=7).collect(),
            imu: vec!["bmi085".into()],
            harshness: vec![0.8],
            rate_hz: vec![2000.0],
            scenario: Scenario::Straight,
            scenario_params: ScenarioParams {
                strides: 10,
                ..Default::default()
            },
            seed: 1,
            stance: McStance::Adaptive,
            smooth: false,
            detector_threshold: Config::default().detector.threshold,
            walks: 0,
            filter_noise: FilterNoise::Openshoe,
            gait: GaitKind::Walk,
            speed_m_s: vec![],
            foot_motion: FootMotion::Planar,
            physics: Physics::MultiRate,
        }
    }
}

/// One trial × variant row of `trials.csv`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialRow {
    /// Global trial index.
    pub trial: usize,
    /// IMU preset.
    pub imu: String,
    /// Harshness.
    pub harshness: f64,
    /// Rate (Hz).
    pub rate_hz: f64,
    /// Walk index within the cell.
    pub walk: usize,
    /// Variant.
    pub variant: u8,
    /// Eq. 20 (m).
    pub pos_rms_m: f64,
    /// Eq. 21 (m).
    pub height_rms_m: f64,
    /// Yaw RMS at the checkpoints (deg).
    pub yaw_rms_deg: f64,
    /// End-point horizontal error against the truth (m).
    pub end_error_m: f64,
    /// Largest horizontal error against the truth over the walk (m).
    pub max_error_m: f64,
    /// Filter's horizontal σ at the checkpoints, RMS (m).
    pub predicted_sigma_m: f64,
    /// Mean normalised estimation error squared of the 3-D position at the checkpoints.
    pub nees: f64,
    /// Mean normalised estimation error squared of the yaw at the checkpoints (1 dof).
    #[serde(default = "nan")]
    pub nees_yaw: f64,
    /// Fraction of samples the detector flagged.
    pub stance_fraction: f64,
    /// Position NEES (3 dof) every [`NEES_STEP_S`] from the start, for the NEES-over-time
    /// picture (`trials.jsonl` only).
    #[serde(default)]
    pub nees_over_time: Vec<f64>,
    /// Yaw NEES (1 dof) at the same times.
    #[serde(default)]
    pub nees_yaw_over_time: Vec<f64>,
    /// Gait speed of the cell (m/s); absent for the default walk.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_m_s: Option<f64>,
}

/// Lowest log₁₀ NEES drawn in the NEES-over-time pictures.
const NEES_PLOT_FLOOR_LOG10: f64 = -2.0;

/// Spacing of [`TrialRow::nees_over_time`] (s).
pub const NEES_STEP_S: f64 = 0.5;

fn nan() -> f64 {
    f64::NAN
}

/// A trial's metric: a column of `trials.csv` and a row group of `summary.csv`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Metric {
    /// Eq. 20: horizontal position RMS over the checkpoints (m).
    PosRms,
    /// Eq. 21: height RMS over the checkpoints (m).
    HeightRms,
    /// Yaw RMS over the checkpoints (deg).
    YawRms,
    /// Error at the end of the walk (m).
    EndError,
    /// Largest error over the walk (m).
    MaxError,
    /// The filter's own horizontal σ at the end (m).
    PredictedSigma,
    /// Position NEES (3 degrees of freedom).
    Nees,
    /// Yaw NEES (1 degree of freedom).
    NeesYaw,
    /// Fraction of the samples detected as stance.
    StanceFraction,
}

impl Metric {
    /// Every metric, in table order.
    pub const ALL: [Metric; 9] = [
        Metric::PosRms,
        Metric::HeightRms,
        Metric::YawRms,
        Metric::EndError,
        Metric::MaxError,
        Metric::PredictedSigma,
        Metric::Nees,
        Metric::NeesYaw,
        Metric::StanceFraction,
    ];

    /// Its column name (`trials.csv`, `summary.csv`, `summary.json`).
    pub fn name(self) -> &'static str {
        match self {
            Metric::PosRms => "pos_rms_m",
            Metric::HeightRms => "height_rms_m",
            Metric::YawRms => "yaw_rms_deg",
            Metric::EndError => "end_error_m",
            Metric::MaxError => "max_error_m",
            Metric::PredictedSigma => "predicted_sigma_m",
            Metric::Nees => "nees",
            Metric::NeesYaw => "nees_yaw",
            Metric::StanceFraction => "stance_fraction",
        }
    }
}

impl std::fmt::Display for Metric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Metric {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Metric::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = Metric::ALL.iter().map(|m| m.name()).collect();
                format!("unknown metric `{s}` ({})", names.join(", "))
            })
    }
}

impl TrialRow {
    /// The value of metric `m`.
    pub fn metric(&self, m: Metric) -> f64 {
        match m {
            Metric::PosRms => self.pos_rms_m,
            Metric::HeightRms => self.height_rms_m,
            Metric::YawRms => self.yaw_rms_deg,
            Metric::EndError => self.end_error_m,
            Metric::MaxError => self.max_error_m,
            Metric::PredictedSigma => self.predicted_sigma_m,
            Metric::Nees => self.nees,
            Metric::NeesYaw => self.nees_yaw,
            Metric::StanceFraction => self.stance_fraction,
        }
    }
}

/// Run the command.
pub fn run(a: McArgs) -> Result<()> {
    let mut e = experiment_of(&a)?;
    for &r in &e.rate_hz {
        if let Some(w) = e.physics.sample_rate_warning(r, "--physics single") {
            eprintln!("zupt: warning: {w}");
        }
    }
    if a.walk_cache.as_ref().is_some_and(|d| d == &a.out) {
        return Err(format!(
            "--walk-cache {}: the walk library cannot be the output directory; give it a directory of its own",
            a.out.display()
        )
        .into());
    }
    let library = match &a.walk_cache {
        Some(d) => Some(zupt_gait_sim::library::WalkLibrary::open(d)?),
        None => None,
    };
    let Shard {
        index: shard_i,
        count: shard_n,
    } = a.shard.unwrap_or(Shard::WHOLE);
    if a.tune_threshold {
        let per_walk = TUNE_GRID_HALF_DECADES.len().saturating_mul(cell_count(&e));
        if a.tune_trials == 0 || a.tune_trials.saturating_mul(per_walk) > MAX_TRIALS {
            return Err(format!(
                "--tune-trials {}: need 1 to {} training walks per grid point ({} grid points × {} cells, at most {MAX_TRIALS} walks)",
                a.tune_trials,
                MAX_TRIALS / per_walk.max(1),
                TUNE_GRID_HALF_DECADES.len(),
                cell_count(&e)
            )
            .into());
        }
        let (g, table) = tune_threshold(&e, a.tune_trials, library.as_ref())?;
        for (gamma, m) in &table {
            eprintln!("tuning: γ = {gamma:.3e}: mean eq. 20 error of variant 1 on {} training walks {m:.4} m", a.tune_trials);
        }
        eprintln!("tuning: chose γ = {g:.3e}");
        e.detector_threshold = g;
    }
    let jsonl = a.out.join("trials.jsonl");
    let mut done: Vec<TrialRow> = Vec::new();
    let lock;
    if a.resume {
        let foreign = !jsonl.exists()
            && std::fs::read_dir(&a.out).is_ok_and(|d| {
                d.filter_map(|e| e.ok()).any(|e| {
                    e.file_name() != outdir::LOCK_FILE
                        && e.file_name() != DirKind::MonteCarlo.marker()
                })
            });
        // Not even with --force: a directory of other files is never a run to resume.
        if foreign {
            return Err(format!(
                "{}: --resume into a directory that holds no Monte Carlo run (no trials.jsonl) and is not empty: name the run's directory, or a new one",
                a.out.display()
            )
            .into());
        }
        std::fs::create_dir_all(&a.out).map_err(|er| format!("{}: {er}", a.out.display()))?;
        lock = Some(outdir::lock_dir(&a.out)?);
        outdir::mark(&a.out, DirKind::MonteCarlo)?;
        let (exp, rows) = read_jsonl(&jsonl)?;
        if let Some((x, build)) = exp {
            if x != e {
                return Err(format!(
                    "{}: --resume with a different experiment than the one started there",
                    jsonl.display()
                )
                .into());
            }
            same_build(&jsonl, &build)?;
        }
        // Rows of another experiment are refused, as `zupt merge` refuses them.
        done = merge_rows(&e, rows.into_iter().map(|r| (r, jsonl.clone())).collect())?;
    } else {
        lock = Some(outdir::prepare_dir(&a.out, a.force, DirKind::MonteCarlo)?);
        let _ = std::fs::remove_file(&jsonl);
    }
    // Held until the run ends: a second run into this directory is refused meanwhile.
    let _lock = lock;
    if !jsonl.exists() {
        write(
            &jsonl,
            &report::header_line(&e, &Some(BUILD_FINGERPRINT.into()))?,
        )?;
    }
    let finished: std::collections::BTreeSet<usize> = done.iter().map(|r| r.trial).collect();
    let todo: Vec<TrialId> = trial_ids(&e)
        .into_iter()
        .filter(|t| t.trial % shard_n == shard_i && !finished.contains(&t.trial))
        .collect();
    let t0 = std::time::Instant::now();
    let cal = if todo.is_empty() {
        Calibration::new()
    } else {
        calibrate(&e)?
    };
    for ((imu, h, r, sp), c) in &cal {
        eprintln!(
            "matched filter noise: {imu}, harshness {}, {} Hz{}: stance residual {:.4} m/s, {:.4} rad/s RMS per axis over {} samples; strapdown integration error {:.4} m/s², {:.5} rad/s per sample",
            f64::from_bits(*h),
            f64::from_bits(*r),
            if *sp == u64::MAX {
                String::new()
            } else {
                format!(", {} m/s", f64::from_bits(*sp))
            },
            c.vel_rms_m_s,
            c.rate_rms_rad_s,
            c.samples,
            c.mechanization_acc_m_s2,
            c.mechanization_gyro_rad_s,
        );
    }
    let file = Mutex::new(
        std::fs::OpenOptions::new()
            .append(true)
            .open(&jsonl)
            .map_err(|er| format!("{}: {er}", jsonl.display()))?,
    );
    let pb = if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        let pb = indicatif::ProgressBar::new(todo.len() as u64);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} trials, {elapsed} elapsed, ~{eta} left",
            )
            .expect("template"),
        );
        Some(pb)
    } else {
        None
    };
    let sim_time = Mutex::new(0.0f64);
    // The pictures' ground track and height come from the first trial: it keeps its tracks.
    let first_id = trial_ids(&e).into_iter().next();
    let first = Mutex::new(None);
    // Per cell: trials whose sensor clipped, and their clipped samples.
    let clipped = Mutex::new(BTreeMap::<String, (String, usize, Clipped)>::new());
    // Trials sharing a walk (`--walks`) run one after another and take it from the cache.
    let mut todo = todo;
    walks::walk_order(&e, &mut todo);
    let cache = walks::WalkCache::new(&e, &todo).with_library(library.clone());
    let results: Vec<Result<Vec<TrialRow>>> = todo
        .par_iter()
        .map(|id| {
            let ts = std::time::Instant::now();
            let keep = shard_n == 1 && first_id.as_ref().is_some_and(|f| f.trial == id.trial);
            let (rows, tracks, truth, c) = run_trial(&e, &cal, id, keep, Some(&cache))?;
            if keep {
                *first.lock().expect("lock") = Some((tracks, truth));
            }
            if c.acc + c.gyro > 0 {
                let mut m = clipped.lock().expect("lock");
                let x = m.entry(id.cell_label()).or_insert((
                    id.imu().to_string(),
                    0usize,
                    Clipped::default(),
                ));
                x.1 += 1;
                (x.2.samples, x.2.acc, x.2.gyro) =
                    (x.2.samples + c.samples, x.2.acc + c.acc, x.2.gyro + c.gyro);
            }
            *sim_time.lock().expect("lock") += ts.elapsed().as_secs_f64();
            let line = serde_json::to_string(&rows).map_err(|er| er.to_string())? + "\n";
            file.lock()
                .expect("lock")
                .write_all(line.as_bytes())
                .map_err(|er| er.to_string())?;
            if let Some(pb) = &pb {
                pb.inc(1);
            }
            Ok(rows)
        })
        .collect();
    if let Some(pb) = pb {
        pb.finish_and_clear();
    }
    for r in results {
        done.extend(r?);
    }
    for (cell, (imu, n, c)) in clipped.into_inner().expect("lock") {
        let of = todo.iter().filter(|id| id.cell_label() == cell).count();
        if let Some(w) = simulate::load_imu(&imu)?.clipped_warning(&c) {
            eprintln!("zupt: warning: {cell}: {n} of {of} trials clipped: {w}");
        }
    }
    let wall = t0.elapsed().as_secs_f64();
    let j = write_summary(&a.out, &e, &done)?;
    let _ = j;
    // the pictures: the error bars, and the first trial's tracks (kept by the run)
    if shard_n == 1 {
        let first = first.into_inner().expect("lock");
        pictures(&a.out, &e, &cal, &done, first)?;
    }
    let cpu = *sim_time.lock().expect("lock");
    let mut run_json = serde_json::json!({
        "trials_run": todo.len(),
        "wall_s": wall,
        "trials_per_s": todo.len() as f64 / wall.max(1e-9),
        "trial_cpu_s": cpu,
        "threads": rayon::current_num_threads(),
        "shard": a.shard,
    });
    if let Some((dir, c)) = cache.library_counts() {
        eprintln!(
            "walk library {}: {} walks read, {} simulated and added, {} stale and {} damaged entries replaced",
            dir.display(),
            c.read,
            c.added,
            c.stale,
            c.corrupt
        );
        run_json["walk_cache"] = serde_json::json!({
            "dir": dir,
            "read": c.read,
            "added": c.added,
            "stale": c.stale,
            "corrupt": c.corrupt,
        });
    }
    write(
        &a.out.join("run.json"),
        &(serde_json::to_string_pretty(&run_json).map_err(|er| er.to_string())? + "\n"),
    )?;
    if a.print_summary {
        crate::stdout::print_text(
            &std::fs::read_to_string(a.out.join("summary.md")).map_err(|er| er.to_string())?,
        )?;
    }
    eprintln!(
        "{} trials in {wall:.1} s ({:.2} trials/s); results in {}",
        todo.len(),
        todo.len() as f64 / wall.max(1e-9),
        a.out.display()
    );
    Ok(())
}

/// The rows of several shards as one: a row of a trial or variant the experiment does not
/// have, or in another cell than its trial's, is refused, as are two different results for one
/// trial and variant (both sources named); the same result twice counts once.
///
/// # Errors
/// A message naming the shard file, the trial and the variant.
fn merge_rows(e: &Experiment, rows: Vec<(TrialRow, PathBuf)>) -> Result<Vec<TrialRow>> {
    let ids = trial_ids(e);
    let mut kept: BTreeMap<(usize, u8), (TrialRow, PathBuf)> = BTreeMap::new();
    for (r, src) in rows {
        let id = ids.get(r.trial).ok_or_else(|| {
            format!(
                "{}: trial {} is not in the experiment (it has trials 0 to {}): a shard of another run",
                src.display(),
                r.trial,
                ids.len().saturating_sub(1)
            )
        })?;
        if !e.variants.contains(&r.variant) {
            return Err(format!(
                "{}: trial {} variant {} is not in the experiment (variants {:?}): a shard of another run",
                src.display(),
                r.trial,
                r.variant,
                e.variants
            )
            .into());
        }
        if r.imu != id.imu || r.harshness != id.harshness || r.rate_hz != id.rate {
            return Err(format!(
                "{}: trial {} is {}, harshness {}, {} Hz here, the experiment's trial {} is {}: a shard of another run",
                src.display(),
                r.trial,
                r.imu,
                r.harshness,
                r.rate_hz,
                r.trial,
                id.cell_label()
            )
            .into());
        }
        match kept.get(&(r.trial, r.variant)) {
            Some((x, _)) if *x == r => {}
            Some((_, first)) => {
                return Err(format!(
                    "trial {} variant {} has two different results, in {} and in {}: merge shards of one run only",
                    r.trial,
                    r.variant,
                    first.display(),
                    src.display()
                )
                .into());
            }
            None => {
                kept.insert((r.trial, r.variant), (r, src));
            }
        }
    }
    Ok(kept.into_values().map(|(r, _)| r).collect())
}

/// The fingerprint of this build's sources (`src`, `core/src`, `gait-sim/src`, `Cargo.lock`;
/// hex), written into `trials.jsonl` so that `--resume` and `zupt merge` never mix the trials of
/// two builds. The same on every platform, as the trials are.
pub const BUILD_FINGERPRINT: &str = env!("ZUPT_BUILD_FINGERPRINT");

/// A build for a message.
fn build_name(b: &report::Build) -> &str {
    b.as_deref().unwrap_or("unknown (an older zupt)")
}

/// `--resume` only with the build that started the run: another build's walks or estimates
/// may differ, and the summary would mix them. A file of an older zupt (no fingerprint) is
/// resumed with a warning.
///
/// # Errors
/// Another build's fingerprint, naming the file and both builds.
fn same_build(jsonl: &Path, build: &report::Build) -> Result<()> {
    match build {
        Some(b) if b != BUILD_FINGERPRINT => Err(format!(
            "{}: started by build {b} of zupt, this is build {BUILD_FINGERPRINT}: its trials would mix two builds' walks and estimates; resume with the build that started it, or start a new run (--force)",
            jsonl.display()
        )
        .into()),
        Some(_) => Ok(()),
        None => {
            eprintln!(
                "zupt: warning: {}: no build fingerprint (started by an older zupt): cannot check that its trials come from this build",
                jsonl.display()
            );
            Ok(())
        }
    }
}

/// `zupt merge`.
pub fn merge(a: MergeArgs) -> Result<()> {
    let mut exp: Option<(Experiment, report::Build)> = None;
    let mut rows = Vec::new();
    for d in &a.dirs {
        let p = d.join("trials.jsonl");
        let (x, r) = read_jsonl(&p)?;
        let x = x.ok_or_else(|| format!("{}: missing or empty", p.display()))?;
        if let Some((e, build)) = &exp {
            if *e != x.0 {
                return Err(format!(
                    "{}: a different experiment than {}",
                    p.display(),
                    a.dirs[0].display()
                )
                .into());
            }
            if *build != x.1 {
                return Err(format!(
                    "{}: trials of build {}, but {} holds build {}: shards of two builds of zupt would mix their walks and estimates; run every shard with one build",
                    p.display(),
                    build_name(&x.1),
                    a.dirs[0].display(),
                    build_name(build)
                )
                .into());
            }
        }
        exp = exp.or(Some(x));
        rows.extend(r.into_iter().map(|row| (row, p.clone())));
    }
    let (e, build) = exp.ok_or("no shard directories")?;
    if build.is_none() {
        eprintln!(
            "zupt: warning: {}: no build fingerprint (written by an older zupt): cannot check that every shard comes from one build",
            a.dirs[0].display()
        );
    }
    let rows = merge_rows(&e, rows)?;
    let expected = trial_ids(&e).len() * e.variants.len();
    if rows.len() != expected {
        return Err(format!(
            "merged {} trial rows, the experiment has {expected}: a shard is missing or incomplete",
            rows.len()
        )
        .into());
    }
    let _lock = outdir::prepare_dir(&a.out, a.force, DirKind::MonteCarlo)?;
    write_summary(&a.out, &e, &rows)?;
    let mut lines = report::header_line(&e, &build)?;
    let mut by_trial: BTreeMap<usize, Vec<TrialRow>> = BTreeMap::new();
    for r in rows {
        by_trial.entry(r.trial).or_default().push(r);
    }
    for r in by_trial.values() {
        lines += &(serde_json::to_string(r).map_err(|er| er.to_string())? + "\n");
    }
    write(&a.out.join("trials.jsonl"), &lines)?;
    if a.print_summary {
        crate::stdout::print_text(
            &std::fs::read_to_string(a.out.join("summary.md")).map_err(|er| er.to_string())?,
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wilcoxon's signed-rank p for a known case: ten positive differences give
    /// W = 55 of n(n+1)/2 = 55, z = (55 − 27.5 − 0.5)/√96.25, p ≈ 0.0059.
    #[test]
    fn wilcoxon_known_values() {
        let d: Vec<f64> = (1..=10).map(|k| k as f64).collect();
        let p = wilcoxon(&d);
        assert!((p - 0.005_93).abs() < 2e-4, "{p}");
        let sym = [1.0, -1.0, 2.0, -2.0, 3.0, -3.0];
        assert!(wilcoxon(&sym) > 0.9);
        assert_eq!(wilcoxon(&[0.0, 0.0]), 1.0);
    }

    /// The band of the mean NEES over 64 trials is the issue's [2.43, 3.63] for 3 dof and
    /// [0.68, 1.38] for 1 dof.
    #[test]
    fn chi2_band_of_64_trials() {
        let (lo, hi) = chi2_mean_band(3.0, 64);
        assert!(
            (lo - 2.43).abs() < 0.005 && (hi - 3.63).abs() < 0.005,
            "{lo} {hi}"
        );
        let (lo, hi) = chi2_mean_band(1.0, 64);
        assert!(
            (lo - 0.68).abs() < 0.01 && (hi - 1.38).abs() < 0.01,
            "{lo} {hi}"
        );
    }

    /// The tuner's table is each grid point's mean error as an experiment of its own gives it
    /// ([`run_experiment`], each trial simulating its own walk): simulating the training walks
    /// once for the whole grid changes no bit.
    #[test]
    fn tuner_table_equals_one_experiment_per_gamma() {
        let e = Experiment {
            trials: 1,
            variants: vec![1],
            scenario_params: ScenarioParams {
                strides: 2,
                ..Default::default()
            },
            ..Default::default()
        };
        let (_, table) = tune_threshold(&e, 2, None).unwrap();
        assert_eq!(table.len(), TUNE_GRID_HALF_DECADES.len());
        for (gamma, m) in table {
            let t = Experiment {
                trials: 2,
                variants: vec![1],
                seed: mix(e.seed, 0x7ea1_0000),
                detector_threshold: gamma,
                stance: McStance::Shoe,
                ..e.clone()
            };
            let rows = run_experiment(&t).unwrap();
            let want = rows.iter().map(|r| r.pos_rms_m).sum::<f64>() / rows.len() as f64;
            assert_eq!(m.to_bits(), want.to_bits(), "γ {gamma}: {m} against {want}");
        }
    }

    #[test]
    fn stats_ci() {
        let s = stats(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.median, 2.5);
        assert!((s.sd - 1.290_994).abs() < 1e-6);
        assert!((s.ci_high - s.mean - 3.182 * s.sd / 2.0).abs() < 1e-12);
    }
}
