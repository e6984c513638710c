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
use zupt_core::detector::DetectorKind;
use zupt_core::{navigator, Config};
use zupt_gait_sim::gait::{FootMotion, GaitKind, GaitParams, GRAVITY};
use zupt_gait_sim::scenario::ScenarioParams;

use crate::filter_noise::{self, FilterNoise, StanceResidual};
use crate::simulate::{self, SimSpec};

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
    pub variants: Option<String>,
    /// IMU presets, comma-separated.
    #[arg(long)]
    pub imu: Option<String>,
    /// Harshness values, comma-separated.
    #[arg(long)]
    pub harshness: Option<String>,
    /// IMU output rates (Hz), comma-separated.
    #[arg(long)]
    pub rate: Option<String>,
    /// Gait speeds (m/s), comma-separated: one cell each (0.5–2.0 walking, 2.5–4.0 running;
    /// `GaitParams::at_speed`). Default: the simulator's default walk.
    #[arg(long)]
    pub speed: Option<String>,
    /// Gait of `--speed`: walk or run.
    #[arg(long)]
    pub gait: Option<GaitKind>,
    /// Out-of-plane foot motion of the simulated walks: planar (default) or natural
    /// (`zupt simulate --foot-motion`).
    #[arg(long)]
    pub foot_motion: Option<FootMotion>,
    /// Scenario.
    #[arg(long)]
    pub scenario: Option<String>,
    /// Experiment seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Stance: adaptive (the estimator's default detector), shoe (fixed threshold) or truth.
    #[arg(long)]
    pub stance: Option<String>,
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
    /// Output directory.
    #[arg(long, default_value = "montecarlo")]
    pub out: PathBuf,
    /// Run only trials with index ≡ I (mod N), as `I/N`, and write partial results.
    #[arg(long)]
    pub shard: Option<String>,
    /// Tune the SHOE threshold γ on separate training walks first (variant 1's mean eq. 20
    /// error over `--tune-trials` walks, γ on a grid 10^(k/2), k = 4…12), then evaluate with it.
    #[arg(long)]
    pub tune_threshold: bool,
    /// Training walks per grid point for `--tune-threshold`.
    #[arg(long, default_value_t = 8)]
    pub tune_trials: usize,
    /// Continue an interrupted run in `--out`.
    #[arg(long)]
    pub resume: bool,
    /// Write into a non-empty output directory.
    #[arg(long)]
    pub force: bool,
}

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
    pub scenario: String,
    /// Scenario settings.
    pub scenario_params: ScenarioParams,
    /// Experiment seed.
    pub seed: u64,
    /// `adaptive`, `shoe` or `truth`.
    pub stance: String,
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
}

impl Default for Experiment {
    fn default() -> Self {
        Self {
            trials: 64,
            variants: (1..=7).collect(),
            imu: vec!["bmi085".into()],
            harshness: vec![0.8],
            rate_hz: vec![2000.0],
            scenario: "straight".into(),
            scenario_params: ScenarioParams {
                strides: 10,
                ..Default::default()
            },
            seed: 1,
            stance: "adaptive".into(),
            smooth: false,
            detector_threshold: Config::default().detector.threshold,
            walks: 0,
            filter_noise: FilterNoise::Openshoe,
            gait: GaitKind::Walk,
            speed_m_s: vec![],
            foot_motion: FootMotion::Planar,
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

/// Metric names, in table order.
pub const METRICS: [&str; 9] = [
    "pos_rms_m",
    "height_rms_m",
    "yaw_rms_deg",
    "end_error_m",
    "max_error_m",
    "predicted_sigma_m",
    "nees",
    "nees_yaw",
    "stance_fraction",
];

impl TrialRow {
    fn metric(&self, m: &str) -> f64 {
        match m {
            "pos_rms_m" => self.pos_rms_m,
            "height_rms_m" => self.height_rms_m,
            "yaw_rms_deg" => self.yaw_rms_deg,
            "end_error_m" => self.end_error_m,
            "max_error_m" => self.max_error_m,
            "predicted_sigma_m" => self.predicted_sigma_m,
            "nees" => self.nees,
            "nees_yaw" => self.nees_yaw,
            _ => self.stance_fraction,
        }
    }
}

fn parse_list<T: std::str::FromStr>(flag: &str, s: &str) -> Result<Vec<T>> {
    s.split(',')
        .map(|x| {
            x.trim()
                .parse::<T>()
                .map_err(|_| format!("--{flag}: `{x}` is not valid").into())
        })
        .collect()
}

/// The experiment from defaults, the config file and the flags.
pub fn experiment_of(a: &McArgs) -> Result<Experiment> {
    let mut e = Experiment::default();
    if let Some(p) = &a.config {
        let text = std::fs::read_to_string(p).map_err(|er| format!("{}: {er}", p.display()))?;
        e = toml::from_str(&text).map_err(|er: toml::de::Error| {
            let line = er
                .span()
                .map(|s| text[..s.start.min(text.len())].lines().count().max(1))
                .unwrap_or(1);
            format!("{}:{line}: {}", p.display(), er.message())
        })?;
    }
    if let Some(n) = a.trials {
        e.trials = n;
    }
    if let Some(v) = &a.variants {
        e.variants = parse_list("variants", v)?;
    }
    if let Some(v) = &a.imu {
        e.imu = v.split(',').map(|s| s.trim().to_string()).collect();
    }
    if let Some(v) = &a.harshness {
        e.harshness = parse_list("harshness", v)?;
    }
    if let Some(v) = &a.rate {
        e.rate_hz = parse_list("rate", v)?;
    }
    if let Some(v) = &a.scenario {
        e.scenario = v.clone();
    }
    if let Some(v) = a.seed {
        e.seed = v;
    }
    if let Some(v) = &a.stance {
        e.stance = v.clone();
    }
    if a.smooth {
        e.smooth = true;
    }
    if let Some(w) = a.walks {
        e.walks = w;
    }
    if let Some(f) = a.filter_noise {
        e.filter_noise = f;
    }
    if let Some(v) = &a.speed {
        e.speed_m_s = parse_list("speed", v)?;
    }
    if let Some(g) = a.gait {
        e.gait = g;
    }
    if let Some(m) = a.foot_motion {
        e.foot_motion = m;
    }
    if let (Some(k), Some(w)) = (a.noise_seeds, a.walks) {
        e.trials = k * w;
    }
    if e.trials == 0
        || e.variants.is_empty()
        || e.imu.is_empty()
        || e.harshness.is_empty()
        || e.rate_hz.is_empty()
    {
        return Err("an empty experiment: trials, variants, imu, harshness and rate need at least one value each".into());
    }
    for v in &e.variants {
        Config::variant(*v).map_err(|er| er.to_string())?;
    }
    for i in &e.imu {
        let imu = simulate::load_imu(i)?;
        for &r in &e.rate_hz {
            let mut m = imu.clone();
            simulate::set_rate(&mut m, r).map_err(|er| format!("--rate: {er}"))?;
        }
    }
    // Everything a trial needs is checked here, before any file is written.
    for &h in &e.harshness {
        GaitParams {
            harshness: h,
            ..Default::default()
        }
        .validate()
        .map_err(|er| format!("--harshness {h}: {er}"))?;
    }
    for &v in &e.speed_m_s {
        GaitParams::default()
            .at_speed(e.gait, v)
            .map_err(|er| format!("--speed {v}: {er}"))?;
    }
    if !["adaptive", "shoe", "truth"].contains(&e.stance.as_str()) {
        return Err(format!("--stance {}: adaptive, shoe or truth", e.stance).into());
    }
    Ok(e)
}

/// A trial's place: the cell and the index in it.
#[derive(Debug, Clone)]
struct TrialId {
    trial: usize,
    imu: String,
    harshness: f64,
    rate: f64,
    /// Gait speed (m/s); `None`: the default walk.
    speed: Option<f64>,
    k: usize,
}

fn trial_ids(e: &Experiment) -> Vec<TrialId> {
    let mut out = Vec::new();
    for imu in &e.imu {
        for &h in &e.harshness {
            for &r in &e.rate_hz {
                let speeds: Vec<Option<f64>> = if e.speed_m_s.is_empty() {
                    vec![None]
                } else {
                    e.speed_m_s.iter().map(|&v| Some(v)).collect()
                };
                for speed in speeds {
                    for k in 0..e.trials {
                        out.push(TrialId {
                            trial: out.len(),
                            imu: imu.clone(),
                            harshness: h,
                            rate: r,
                            speed,
                            k,
                        });
                    }
                }
            }
        }
    }
    out
}

/// splitmix64 of a combination of `a` and `b`: independent seed streams per (seed, index).
pub(crate) fn mix(a: u64, b: u64) -> u64 {
    let mut z = a.wrapping_mul(0x9e37_79b9_7f4a_7c15) ^ b.wrapping_add(0x632b_e59b_d9b4_e019);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Per-sample data of one variant on one trial, for the pictures.
pub struct Track {
    /// Variant.
    pub variant: u8,
    /// (t, N, E, D) estimates.
    pub points: Vec<(f64, f64, f64, f64)>,
}

/// A trial's rows, its variants' tracks and the truth track (t, N, E, D relative to the start).
type TrialOutcome = (Vec<TrialRow>, Vec<Track>, Vec<(f64, f64, f64, f64)>);

/// The simulation of a trial: its cell's gait, sensor and rate, its walk's and noise seeds.
fn trial_spec(e: &Experiment, id: &TrialId) -> Result<(SimSpec, usize)> {
    let mut imu = simulate::load_imu(&id.imu)?;
    simulate::set_rate(&mut imu, id.rate)?;
    let walk_k = if e.walks > 0 { id.k % e.walks } else { id.k };
    let mut cell = mix(
        e.seed,
        (id.harshness.to_bits() ^ id.rate.to_bits()).rotate_left(7)
            ^ mix(id.imu.len() as u64, id.imu.bytes().map(u64::from).sum()),
    );
    if let Some(v) = id.speed {
        cell = mix(cell, v.to_bits());
    }
    let walk_seed = mix(cell, walk_k as u64);
    let noise_seed = mix(cell ^ 0xdead_beef, id.k as u64);
    let mut gait = GaitParams {
        harshness: id.harshness,
        ..Default::default()
    }
    .with_foot_motion(e.foot_motion);
    if let Some(v) = id.speed {
        gait = gait.at_speed(e.gait, v).map_err(|er| er.to_string())?;
    }
    let spec = SimSpec {
        scenario: e.scenario.clone(),
        seed: walk_seed,
        imu_seed: noise_seed,
        gravity_m_s2: GRAVITY,
        gait,
        scenario_params: e.scenario_params,
        imu,
        stats: None,
    };
    Ok((spec, walk_k))
}

fn detector_kind(stance: &str) -> DetectorKind {
    match stance {
        "truth" => DetectorKind::External,
        "shoe" => DetectorKind::Shoe,
        _ => DetectorKind::Adaptive,
    }
}

/// Key of a cell: IMU, harshness, rate and speed (bits; `u64::MAX` for the default walk).
type CellId = (String, u64, u64, u64);

fn speed_bits(v: Option<f64>) -> u64 {
    v.map_or(u64::MAX, f64::to_bits)
}

/// The stance residual of every cell, for `--filter-noise matched` (empty otherwise), measured
/// on calibration walks of each cell ([`filter_noise::stance_residual`]).
pub type Calibration = BTreeMap<CellId, StanceResidual>;

/// Measure [`Calibration`] for `e`: cells in parallel, deterministic.
///
/// # Errors
/// A simulation error.
pub fn calibrate(e: &Experiment) -> Result<Calibration> {
    if e.filter_noise == FilterNoise::Openshoe {
        return Ok(Calibration::new());
    }
    let cells: Vec<TrialId> = trial_ids(e).into_iter().filter(|t| t.k == 0).collect();
    cells
        .par_iter()
        .map(|id| {
            let (spec, _) = trial_spec(e, id)?;
            let r = filter_noise::stance_residual(&spec, detector_kind(&e.stance), e.filter_noise)?;
            Ok((
                (
                    id.imu.clone(),
                    id.harshness.to_bits(),
                    id.rate.to_bits(),
                    speed_bits(id.speed),
                ),
                r,
            ))
        })
        .collect()
}

/// Run one trial: simulate, then every variant on the same samples.
fn run_trial(
    e: &Experiment,
    cal: &Calibration,
    id: &TrialId,
    keep_tracks: bool,
) -> Result<TrialOutcome> {
    let (spec, walk_k) = trial_spec(e, id)?;
    let noise_seed = spec.imu_seed;
    let walk = simulate::walk(&spec)?;
    let (samples, stance) = simulate::imu_of(&walk, &spec.imu, noise_seed)?;
    let cps = &walk.checkpoints;
    let start = cps.first().ok_or("no checkpoints")?;
    let p0 = Vector3::from(start.pos_m);
    let dt = 1.0 / walk.rate_hz;
    let truth_at = |t: f64| {
        &walk.truth[((t / dt).round() as usize)
            .saturating_sub(1)
            .min(walk.truth.len() - 1)]
    };
    let mut rows = Vec::new();
    let mut tracks = Vec::new();
    for &v in &e.variants {
        let mut cfg = Config::variant(v).map_err(|er| er.to_string())?;
        cfg.gravity_m_s2 = spec.gravity_m_s2;
        cfg.sample_period_s = 1.0 / spec.imu.output_rate_hz;
        cfg.detector.threshold = e.detector_threshold;
        let ext = e.stance == "truth";
        cfg.detector.kind = detector_kind(&e.stance);
        if e.filter_noise != FilterNoise::Openshoe {
            let r = cal
                .get(&(
                    id.imu.clone(),
                    id.harshness.to_bits(),
                    id.rate.to_bits(),
                    speed_bits(id.speed),
                ))
                .ok_or("no calibration for the cell")?;
            filter_noise::apply(e.filter_noise, &spec, r, &mut cfg);
        }
        let stance_in = ext.then_some(&stance[..]);
        let out = if e.smooth {
            zupt_core::smoother::run(&cfg, &samples, stance_in)
        } else {
            navigator::run(&cfg, &samples, stance_in)
        }
        .map_err(|er| er.to_string())?;
        let (h, z, y) =
            crate::run::checkpoint_errors(&out, cps).ok_or("no checkpoints after the start")?;
        let mut max_err: f64 = 0.0;
        for o in out.iter().step_by(10) {
            let tr = truth_at(o.t_s);
            let d = o.state.pos_m - (tr.pos_m - p0);
            max_err = max_err.max((d.x * d.x + d.y * d.y).sqrt());
        }
        let last = out.last().ok_or("no output")?;
        let tl = truth_at(last.t_s);
        let de = last.state.pos_m - (tl.pos_m - p0);
        // predicted σ and NEES at the checkpoints (3-D position, diagonal of P: the position
        // block is nearly diagonal here; NEES uses the diagonal).
        let mut s2 = 0.0;
        let mut nees = 0.0;
        let mut nees_yaw = 0.0;
        let mut n = 0.0;
        for c in cps.iter().skip(1) {
            let k = out.partition_point(|o| o.t_s < c.t_s).min(out.len() - 1);
            let o = &out[k];
            let d = o.state.pos_m - (Vector3::from(c.pos_m) - p0);
            let dyaw = zupt_core::metrics::wrap_pi(o.euler_rad.z - (c.yaw_rad - start.yaw_rad));
            nees_yaw += (dyaw / o.yaw_std_rad.max(1e-12)).powi(2);
            s2 += o.pos_std_m.x.powi(2) + o.pos_std_m.y.powi(2);
            nees += (0..3)
                .map(|i| (d[i] / o.pos_std_m[i].max(1e-12)).powi(2))
                .sum::<f64>();
            n += 1.0;
        }
        let (mut nees_over_time, mut nees_yaw_over_time) = (Vec::new(), Vec::new());
        let yaw0 = start.yaw_rad;
        let mut t = out[0].t_s + NEES_STEP_S;
        while t <= last.t_s {
            let k = out.partition_point(|o| o.t_s < t).min(out.len() - 1);
            let o = &out[k];
            let tr = truth_at(o.t_s);
            let d = o.state.pos_m - (tr.pos_m - p0);
            nees_over_time.push(
                (0..3)
                    .map(|i| (d[i] / o.pos_std_m[i].max(1e-12)).powi(2))
                    .sum::<f64>(),
            );
            let true_yaw = tr.q_nb.euler_angles().2;
            let dyaw = zupt_core::metrics::wrap_pi(o.euler_rad.z - (true_yaw - yaw0));
            nees_yaw_over_time.push((dyaw / o.yaw_std_rad.max(1e-12)).powi(2));
            t += NEES_STEP_S;
        }
        rows.push(TrialRow {
            trial: id.trial,
            imu: id.imu.clone(),
            harshness: id.harshness,
            rate_hz: id.rate,
            walk: walk_k,
            variant: v,
            pos_rms_m: h,
            height_rms_m: z,
            yaw_rms_deg: y,
            end_error_m: (de.x * de.x + de.y * de.y).sqrt(),
            max_error_m: max_err,
            predicted_sigma_m: (s2 / n).sqrt(),
            nees: nees / n,
            nees_yaw: nees_yaw / n,
            stance_fraction: out.iter().filter(|o| o.stance).count() as f64 / out.len() as f64,
            nees_over_time,
            nees_yaw_over_time,
            speed_m_s: id.speed,
        });
        if keep_tracks {
            tracks.push(Track {
                variant: v,
                points: out
                    .iter()
                    .step_by(20)
                    .map(|o| (o.t_s, o.state.pos_m.x, o.state.pos_m.y, o.state.pos_m.z))
                    .collect(),
            });
        }
    }
    let truth_track = if keep_tracks {
        walk.truth
            .iter()
            .step_by(80)
            .map(|x| (x.t_s, x.pos_m.x - p0.x, x.pos_m.y - p0.y, x.pos_m.z - p0.z))
            .collect()
    } else {
        vec![]
    };
    Ok((rows, tracks, truth_track))
}

/// Run every trial of `e` in memory (parallel, deterministic), rows sorted by trial and variant.
///
/// # Errors
/// The first trial's error.
pub fn run_experiment(e: &Experiment) -> Result<Vec<TrialRow>> {
    let ids = trial_ids(e);
    let cal = calibrate(e)?;
    let res: Result<Vec<Vec<TrialRow>>> = ids
        .par_iter()
        .map(|id| run_trial(e, &cal, id, false).map(|r| r.0))
        .collect();
    let mut rows: Vec<TrialRow> = res?.into_iter().flatten().collect();
    rows.sort_by_key(|r| (r.trial, r.variant));
    Ok(rows)
}

/// Two-sided 95 % band of the mean of `n` independent NEES values of `dof` degrees of freedom
/// each: the 2.5 % and 97.5 % quantiles of χ²(n·dof), divided by n (Wilson–Hilferty; within
/// 0.5 % of the exact quantiles from 30 degrees of freedom on). For 64 trials of 3 dof:
/// [2.43, 3.63]; of 1 dof: [0.68, 1.38].
pub fn chi2_mean_band(dof: f64, n: usize) -> (f64, f64) {
    let k = dof * n.max(1) as f64;
    let q = |z: f64| {
        let a = 2.0 / (9.0 * k);
        k * (1.0 - a + z * a.sqrt()).powi(3)
    };
    let n = n.max(1) as f64;
    (q(-1.959_964) / n, q(1.959_964) / n)
}

/// Paired differences `b − a` of a metric over the trials both variants ran.
pub fn paired(rows: &[TrialRow], a: u8, b: u8, metric: &str) -> Vec<f64> {
    let by = |v: u8| -> BTreeMap<usize, f64> {
        rows.iter()
            .filter(|r| r.variant == v)
            .map(|r| (r.trial, r.metric(metric)))
            .collect()
    };
    let (ta, tb) = (by(a), by(b));
    ta.iter()
        .filter_map(|(t, x)| tb.get(t).map(|y| y - x))
        .collect()
}

/// Descriptive statistics.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Stats {
    /// Count.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Median.
    pub median: f64,
    /// Sample standard deviation.
    pub sd: f64,
    /// 95 % confidence interval of the mean (Student t), lower.
    pub ci_low: f64,
    /// Upper.
    pub ci_high: f64,
}

/// Two-sided 97.5 % Student-t quantile for `df` degrees of freedom.
fn t975(df: usize) -> f64 {
    const T: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    if df == 0 {
        f64::NAN
    } else if df <= 30 {
        T[df - 1]
    } else {
        1.96 + 2.4 / df as f64
    }
}

/// Statistics of `x`.
pub fn stats(x: &[f64]) -> Stats {
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n.max(1) as f64;
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    let median = if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    };
    let sd = if n > 1 {
        (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
    } else {
        f64::NAN
    };
    let h = t975(n.saturating_sub(1)) * sd / (n as f64).sqrt();
    Stats {
        n,
        mean,
        median,
        sd,
        ci_low: mean - h,
        ci_high: mean + h,
    }
}

/// Two-sided p-value of the Wilcoxon signed-rank test of paired differences `d` (zeros dropped,
/// average ranks for ties, normal approximation with tie and continuity corrections).
pub fn wilcoxon(d: &[f64]) -> f64 {
    let mut a: Vec<(f64, f64)> = d
        .iter()
        .filter(|v| **v != 0.0)
        .map(|v| (v.abs(), v.signum()))
        .collect();
    let n = a.len();
    if n == 0 {
        return 1.0;
    }
    a.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut ranks = vec![0.0; n];
    let mut tie = 0.0;
    let mut i = 0;
    while i < n {
        let mut j = i;
        while j + 1 < n && a[j + 1].0 == a[i].0 {
            j += 1;
        }
        let r = 0.5 * ((i + 1) + (j + 1)) as f64;
        for rk in ranks.iter_mut().take(j + 1).skip(i) {
            *rk = r;
        }
        let t = (j - i + 1) as f64;
        tie += t * t * t - t;
        i = j + 1;
    }
    let w: f64 = ranks
        .iter()
        .zip(&a)
        .filter(|(_, x)| x.1 > 0.0)
        .map(|(r, _)| r)
        .sum();
    let nf = n as f64;
    let mu = nf * (nf + 1.0) / 4.0;
    let var = nf * (nf + 1.0) * (2.0 * nf + 1.0) / 24.0 - tie / 48.0;
    if var <= 0.0 {
        return 1.0;
    }
    let z = ((w - mu).abs() - 0.5).max(0.0) / var.sqrt();
    (2.0 * (1.0 - normal_cdf(z))).min(1.0)
}

fn normal_cdf(z: f64) -> f64 {
    // Abramowitz–Stegun 7.1.26 for erf; error below 1.5e-7
    let x = z / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.327_591_1 * x.abs());
    let y = 1.0
        - (((((1.061_405_429 * t - 1.453_152_027) * t) + 1.421_413_741) * t - 0.284_496_736) * t
            + 0.254_829_592)
            * t
            * (-x * x).exp();
    0.5 * (1.0 + if x >= 0.0 { y } else { -y })
}

type CellKey = CellId;

fn cell_key(r: &TrialRow) -> CellKey {
    (
        r.imu.clone(),
        r.harshness.to_bits(),
        r.rate_hz.to_bits(),
        speed_bits(r.speed_m_s),
    )
}

/// A speed as a CSV field: empty for the default walk.
fn speed_field(bits: u64) -> String {
    if bits == u64::MAX {
        String::new()
    } else {
        f64::from_bits(bits).to_string()
    }
}

/// Write `trials.csv` and `summary.{csv,json,md}`; deterministic (no times, dates or hosts).
pub fn write_summary(dir: &Path, e: &Experiment, rows: &[TrialRow]) -> Result<serde_json::Value> {
    let mut rows = rows.to_vec();
    rows.sort_by_key(|r| (r.trial, r.variant));
    let mut w = String::from("trial,imu,harshness,rate_hz,walk,variant,");
    w += &METRICS.join(",");
    w += ",speed_m_s\n";
    for r in &rows {
        w += &format!(
            "{},{},{},{},{},{}",
            r.trial, r.imu, r.harshness, r.rate_hz, r.walk, r.variant
        );
        for m in METRICS {
            w += &format!(",{}", r.metric(m));
        }
        w += &format!(",{}\n", speed_field(speed_bits(r.speed_m_s)));
    }
    write(&dir.join("trials.csv"), &w)?;
    let mut cells: BTreeMap<CellKey, Vec<&TrialRow>> = BTreeMap::new();
    for r in &rows {
        cells.entry(cell_key(r)).or_default().push(r);
    }
    let mut csv = String::from(
        "imu,harshness,rate_hz,variant,metric,n,mean,median,sd,ci_low,ci_high,speed_m_s\n",
    );
    let mut json_cells = Vec::new();
    let mut md = String::new();
    for ((imu, h, r, sp), rs) in &cells {
        let (h, r) = (f64::from_bits(*h), f64::from_bits(*r));
        let spf = speed_field(*sp);
        let speed_label = if spf.is_empty() {
            String::new()
        } else {
            let g = match e.gait {
                GaitKind::Walk => "walking",
                GaitKind::Run => "running",
            };
            format!(", {g} at {spf} m/s")
        };
        md += &format!(
            "\n### {imu}, harshness {h}, {r} Hz{speed_label}, {} trials, stance: {}\n\n",
            rs.len() / e.variants.len(),
            e.stance
        );
        md += "| variant | eq. 20 position (m) | eq. 21 height (m) | yaw (deg) | end (m) | largest (m) | predicted σ (m) | NEES (3) | yaw NEES (1) |\n|---|---|---|---|---|---|---|---|---|\n";
        let mut per_variant = serde_json::Map::new();
        for &v in &e.variants {
            let vs: Vec<&&TrialRow> = rs.iter().filter(|x| x.variant == v).collect();
            let mut mj = serde_json::Map::new();
            let mut line = format!("| {v} ");
            for m in METRICS {
                let xs: Vec<f64> = vs.iter().map(|x| x.metric(m)).collect();
                let s = stats(&xs);
                csv += &format!(
                    "{imu},{h},{r},{v},{m},{},{},{},{},{},{},{spf}\n",
                    s.n, s.mean, s.median, s.sd, s.ci_low, s.ci_high
                );
                mj.insert(m.into(), serde_json::to_value(s).expect("stats serialise"));
                if m != "stance_fraction" {
                    line += &format!("| {:.4} ± {:.4} ", s.mean, 0.5 * (s.ci_high - s.ci_low));
                }
            }
            md += &line;
            md += "|\n";
            per_variant.insert(v.to_string(), mj.into());
        }
        // paired differences: each variant against the one before it, and against variant 1
        let mut pairs = Vec::new();
        md += "\nPaired differences (b − a; negative: b better), mean with 95 % CI, Wilcoxon signed-rank p:\n\n| a → b | eq. 20 position (m) | p | eq. 21 height (m) | p | yaw (deg) | p |\n|---|---|---|---|---|---|---|\n";
        let mut todo: Vec<(u8, u8)> = e.variants.windows(2).map(|w| (w[0], w[1])).collect();
        if let Some(&first) = e.variants.first() {
            for &v in e.variants.iter().skip(2) {
                todo.push((first, v));
            }
        }
        for (a, b) in todo {
            let by_trial = |v: u8| -> BTreeMap<usize, &TrialRow> {
                rs.iter()
                    .filter(|x| x.variant == v)
                    .map(|x| (x.trial, *x))
                    .collect()
            };
            let (ta, tb) = (by_trial(a), by_trial(b));
            let mut pj = serde_json::Map::new();
            let mut line = format!("| {a} → {b} ");
            for m in ["pos_rms_m", "height_rms_m", "yaw_rms_deg", "end_error_m"] {
                let d: Vec<f64> = ta
                    .iter()
                    .filter_map(|(t, ra)| tb.get(t).map(|rb| rb.metric(m) - ra.metric(m)))
                    .collect();
                let s = stats(&d);
                let p = wilcoxon(&d);
                csv += &format!(
                    "{imu},{h},{r},{a}->{b},{m}_diff,{},{},{},{},{},{},{spf}\n",
                    s.n, s.mean, s.median, s.sd, s.ci_low, s.ci_high
                );
                pj.insert(m.into(), serde_json::json!({"stats": s, "wilcoxon_p": p}));
                if m != "end_error_m" {
                    line += &format!(
                        "| {:+.4} [{:+.4}, {:+.4}] | {:.3} ",
                        s.mean, s.ci_low, s.ci_high, p
                    );
                }
            }
            md += &line;
            md += "|\n";
            pairs.push(serde_json::json!({"a": a, "b": b, "metrics": pj}));
        }
        let speed = (*sp != u64::MAX).then(|| f64::from_bits(*sp));
        json_cells.push(serde_json::json!({"imu": imu, "harshness": h, "rate_hz": r, "speed_m_s": speed, "variants": per_variant, "paired": pairs}));
    }
    let head = format!("# Monte Carlo summary\n\nScenario `{}`, seed {}, {} trial(s) per cell, variants {:?}. Mean ± half-width of the 95 % confidence interval.\n", e.scenario, e.seed, e.trials, e.variants);
    write(&dir.join("summary.md"), &(head + &md))?;
    write(&dir.join("summary.csv"), &csv)?;
    let j = serde_json::json!({"experiment": e, "cells": json_cells});
    write(
        &dir.join("summary.json"),
        &(serde_json::to_string_pretty(&j).map_err(|er| er.to_string())? + "\n"),
    )?;
    Ok(j)
}

fn write(p: &Path, s: &str) -> Result<()> {
    std::fs::write(p, s).map_err(|e| crate::error::Error::io(p, e))
}

fn read_jsonl(p: &Path) -> Result<(Option<Experiment>, Vec<TrialRow>)> {
    if !p.exists() {
        return Ok((None, vec![]));
    }
    let text = std::fs::read_to_string(p).map_err(|e| crate::error::Error::io(p, e))?;
    let mut rows = Vec::new();
    let mut exp = None;
    for (i, l) in text.lines().enumerate() {
        if l.trim().is_empty() {
            continue;
        }
        if i == 0 {
            exp = Some(
                serde_json::from_str::<Experiment>(l)
                    .map_err(|e| format!("{}:1: experiment header: {e}", p.display()))?,
            );
            continue;
        }
        match serde_json::from_str::<Vec<TrialRow>>(l) {
            Ok(r) => {
                // A trial written twice (a copy, a merge gone wrong) counts once; two different
                // results for one trial are an error.
                for row in r {
                    match rows
                        .iter()
                        .find(|x: &&TrialRow| x.trial == row.trial && x.variant == row.variant)
                    {
                        Some(x) if *x == row => {}
                        Some(_) => {
                            return Err(format!(
                                "{}:{}: trial {} variant {} appears twice with different results",
                                p.display(),
                                i + 1,
                                row.trial,
                                row.variant
                            )
                            .into())
                        }
                        None => rows.push(row),
                    }
                }
            }
            // a line cut by an interruption is the last one; it is redone
            Err(_) if i + 1 == text.lines().count() => {}
            Err(e) => return Err(format!("{}:{}: {e}", p.display(), i + 1).into()),
        }
    }
    Ok((exp, rows))
}

/// Choose γ on training walks (seeds disjoint from the evaluation's): the grid value with the
/// smallest mean eq. 20 error of variant 1. Returns γ and the table (γ, mean error).
pub fn tune_threshold(e: &Experiment, trials: usize) -> Result<(f64, Vec<(f64, f64)>)> {
    let mut table = Vec::new();
    for k in 4..=12 {
        let gamma = 10f64.powf(k as f64 / 2.0);
        let t = Experiment {
            trials: trials.max(1),
            variants: vec![1],
            seed: mix(e.seed, 0x7ea1_0000),
            detector_threshold: gamma,
            stance: "shoe".into(),
            ..e.clone()
        };
        let rows = run_experiment(&t)?;
        let m = rows.iter().map(|r| r.pos_rms_m).sum::<f64>() / rows.len().max(1) as f64;
        table.push((gamma, m));
    }
    let best = table
        .iter()
        .copied()
        .filter(|x| x.1.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or("no finite training result")?;
    Ok((best.0, table))
}

/// Run the command.
pub fn run(a: McArgs) -> Result<()> {
    let mut e = experiment_of(&a)?;
    if a.tune_threshold {
        let (g, table) = tune_threshold(&e, a.tune_trials)?;
        for (gamma, m) in &table {
            eprintln!("tuning: γ = {gamma:.3e}: mean eq. 20 error of variant 1 on {} training walks {m:.4} m", a.tune_trials);
        }
        eprintln!("tuning: chose γ = {g:.3e}");
        e.detector_threshold = g;
    }
    let (shard_i, shard_n) = match &a.shard {
        Some(s) => {
            let (i, n) = s.split_once('/').ok_or("--shard I/N")?;
            let (i, n): (usize, usize) = (
                i.parse().map_err(|_| "--shard I/N")?,
                n.parse().map_err(|_| "--shard I/N")?,
            );
            if n == 0 || i >= n {
                return Err(format!("--shard {s}: need 0 <= I < N").into());
            }
            (i, n)
        }
        None => (0, 1),
    };
    let jsonl = a.out.join("trials.jsonl");
    let mut done: Vec<TrialRow> = Vec::new();
    if a.resume {
        let (exp, rows) = read_jsonl(&jsonl)?;
        if let Some(x) = exp {
            if x != e {
                return Err(format!(
                    "{}: --resume with a different experiment than the one started there",
                    jsonl.display()
                )
                .into());
            }
        }
        done = rows;
    } else {
        simulate::prepare_dir(&a.out, a.force)?;
        let _ = std::fs::remove_file(&jsonl);
    }
    std::fs::create_dir_all(&a.out).map_err(|er| format!("{}: {er}", a.out.display()))?;
    if !jsonl.exists() {
        write(
            &jsonl,
            &(serde_json::to_string(&e).map_err(|er| er.to_string())? + "\n"),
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
    let results: Vec<Result<Vec<TrialRow>>> = todo
        .par_iter()
        .map(|id| {
            let ts = std::time::Instant::now();
            let (rows, _, _) = run_trial(&e, &cal, id, false)?;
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
    let wall = t0.elapsed().as_secs_f64();
    let j = write_summary(&a.out, &e, &done)?;
    let _ = j;
    // pictures from the first trial (cheap to redo) and the error bars
    if shard_n == 1 {
        pictures(&a.out, &e, &cal, &done)?;
    }
    let cpu = *sim_time.lock().expect("lock");
    let run_json = serde_json::json!({
        "trials_run": todo.len(),
        "wall_s": wall,
        "trials_per_s": todo.len() as f64 / wall.max(1e-9),
        "trial_cpu_s": cpu,
        "threads": rayon::current_num_threads(),
        "shard": a.shard,
    });
    write(
        &a.out.join("run.json"),
        &(serde_json::to_string_pretty(&run_json).map_err(|er| er.to_string())? + "\n"),
    )?;
    crate::run::print_text(
        &std::fs::read_to_string(a.out.join("summary.md")).map_err(|er| er.to_string())?,
    )?;
    eprintln!(
        "{} trials in {wall:.1} s ({:.2} trials/s); results in {}",
        todo.len(),
        todo.len() as f64 / wall.max(1e-9),
        a.out.display()
    );
    Ok(())
}

fn pictures(dir: &Path, e: &Experiment, cal: &Calibration, rows: &[TrialRow]) -> Result<()> {
    use crate::plot::{error_bars, lines, Series};
    let key = rows.first().map(cell_key);
    for (m, label) in [
        ("pos_rms_m", "eq. 20 position error (m)"),
        ("height_rms_m", "eq. 21 height error (m)"),
        ("yaw_rms_deg", "yaw error (deg)"),
    ] {
        let cats: Vec<(String, f64, f64, f64)> = e
            .variants
            .iter()
            .map(|&v| {
                let xs: Vec<f64> = rows
                    .iter()
                    .filter(|r| r.variant == v && Some(cell_key(r)) == key)
                    .map(|r| r.metric(m))
                    .collect();
                let s = stats(&xs);
                (format!("No. {v}"), s.mean, s.ci_low.max(0.0), s.ci_high)
            })
            .collect();
        for ext in ["png", "svg"] {
            error_bars(
                &dir.join(format!("errorbars_{m}.{ext}")),
                &format!("{label}: mean and 95 % CI ({} trials)", e.trials),
                label,
                &cats,
            )?;
        }
    }
    for (field, dof, name, label) in [
        (0usize, 3.0, "nees_over_time", "position NEES (3 dof)"),
        (1, 1.0, "nees_yaw_over_time", "yaw NEES (1 dof)"),
    ] {
        let mut series_data: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
        let mut band: Vec<(f64, f64, f64)> = Vec::new();
        for &v in &e.variants {
            let mut sum: Vec<(f64, usize)> = Vec::new();
            for r in rows
                .iter()
                .filter(|r| r.variant == v && Some(cell_key(r)) == key)
            {
                let xs = if field == 0 {
                    &r.nees_over_time
                } else {
                    &r.nees_yaw_over_time
                };
                for (i, x) in xs.iter().enumerate() {
                    if sum.len() <= i {
                        sum.push((0.0, 0));
                    }
                    sum[i].0 += x;
                    sum[i].1 += 1;
                }
            }
            if band.is_empty() {
                band = sum
                    .iter()
                    .enumerate()
                    .map(|(i, &(_, n))| {
                        let (lo, hi) = chi2_mean_band(dof, n);
                        ((i + 1) as f64 * NEES_STEP_S, lo, hi)
                    })
                    .collect();
            }
            series_data.push((
                format!("No. {v}"),
                sum.iter()
                    .enumerate()
                    .filter(|(_, &(x, n))| n > 0 && x > 0.0)
                    // Below 0.01 (a filter at rest, errors far inside σ) drawn at 0.01, so the
                    // scale shows the band.
                    .map(|(i, &(x, n))| {
                        (
                            (i + 1) as f64 * NEES_STEP_S,
                            (x / n as f64).log10().max(NEES_PLOT_FLOOR_LOG10),
                        )
                    })
                    .collect(),
            ));
        }
        let lo: Vec<(f64, f64)> = band.iter().map(|b| (b.0, b.1.log10())).collect();
        let hi: Vec<(f64, f64)> = band.iter().map(|b| (b.0, b.2.log10())).collect();
        let mut series: Vec<Series> = series_data
            .iter()
            .map(|(l, p)| Series {
                label: l.clone(),
                points: p,
            })
            .collect();
        series.push(Series {
            label: "χ² 95 % band, low".into(),
            points: &lo,
        });
        series.push(Series {
            label: "χ² 95 % band, high".into(),
            points: &hi,
        });
        for ext in ["png", "svg"] {
            lines(
                &dir.join(format!("{name}.{ext}")),
                &format!(
                    "mean {label} over {} trials, and the two-sided 95 % band of that mean",
                    e.trials
                ),
                "time (s)",
                &format!("log₁₀ mean {label} (floor −2)"),
                &series,
                false,
            )?;
        }
    }
    let ids = trial_ids(e);
    let cal = if cal.is_empty() { &calibrate(e)? } else { cal };
    let (_, tracks, truth) = run_trial(e, cal, &ids[0], true)?;
    let tt: Vec<(f64, f64)> = truth.iter().map(|p| (p.2, p.1)).collect();
    let data: Vec<Vec<(f64, f64)>> = tracks
        .iter()
        .map(|t| t.points.iter().map(|p| (p.2, p.1)).collect())
        .collect();
    let mut series = vec![Series {
        label: "truth".into(),
        points: &tt,
    }];
    for (t, d) in tracks.iter().zip(&data) {
        series.push(Series {
            label: format!("No. {}", t.variant),
            points: d,
        });
    }
    for ext in ["png", "svg"] {
        lines(
            &dir.join(format!("ground_track.{ext}")),
            "ground track, trial 0",
            "east (m)",
            "north (m)",
            &series,
            true,
        )?;
    }
    let th: Vec<(f64, f64)> = truth.iter().map(|p| (p.0, -p.3)).collect();
    let hd: Vec<Vec<(f64, f64)>> = tracks
        .iter()
        .map(|t| t.points.iter().map(|p| (p.0, -p.3)).collect())
        .collect();
    let mut series = vec![Series {
        label: "truth".into(),
        points: &th,
    }];
    for (t, d) in tracks.iter().zip(&hd) {
        series.push(Series {
            label: format!("No. {}", t.variant),
            points: d,
        });
    }
    for ext in ["png", "svg"] {
        lines(
            &dir.join(format!("height.{ext}")),
            "height over time, trial 0",
            "time (s)",
            "height (m)",
            &series,
            false,
        )?;
    }
    Ok(())
}

/// `zupt merge`.
pub fn merge(a: MergeArgs) -> Result<()> {
    let mut exp: Option<Experiment> = None;
    let mut rows = Vec::new();
    for d in &a.dirs {
        let p = d.join("trials.jsonl");
        let (x, r) = read_jsonl(&p)?;
        let x = x.ok_or_else(|| format!("{}: missing or empty", p.display()))?;
        if let Some(e) = &exp {
            if *e != x {
                return Err(format!(
                    "{}: a different experiment than {}",
                    p.display(),
                    a.dirs[0].display()
                )
                .into());
            }
        }
        exp = Some(x);
        rows.extend(r);
    }
    let e = exp.ok_or("no shard directories")?;
    let mut seen = std::collections::BTreeSet::new();
    rows.retain(|r| seen.insert((r.trial, r.variant)));
    let expected = trial_ids(&e).len() * e.variants.len();
    if rows.len() != expected {
        return Err(format!(
            "merged {} trial rows, the experiment has {expected}: a shard is missing or incomplete",
            rows.len()
        )
        .into());
    }
    simulate::prepare_dir(&a.out, a.force)?;
    write_summary(&a.out, &e, &rows)?;
    let mut lines = serde_json::to_string(&e).map_err(|er| er.to_string())? + "\n";
    let mut by_trial: BTreeMap<usize, Vec<TrialRow>> = BTreeMap::new();
    for r in rows {
        by_trial.entry(r.trial).or_default().push(r);
    }
    for r in by_trial.values() {
        lines += &(serde_json::to_string(r).map_err(|er| er.to_string())? + "\n");
    }
    write(&a.out.join("trials.jsonl"), &lines)?;
    crate::run::print_text(
        &std::fs::read_to_string(a.out.join("summary.md")).map_err(|er| er.to_string())?,
    )?;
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

    #[test]
    fn stats_ci() {
        let s = stats(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(s.median, 2.5);
        assert!((s.sd - 1.290_994).abs() < 1e-6);
        assert!((s.ci_high - s.mean - 3.182 * s.sd / 2.0).abs() < 1e-12);
    }
}
