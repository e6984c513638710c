//! Trials: their seeds and simulations, the variants run on them, the calibration of matched noise, the γ tuner.

use super::*;

/// A trial's place: the cell and the index in it.
#[derive(Debug, Clone)]
pub(super) struct TrialId {
    pub(super) trial: usize,
    pub(super) imu: String,
    pub(super) harshness: f64,
    pub(super) rate: f64,
    /// Gait speed (m/s); `None`: the default walk.
    speed: Option<f64>,
    pub(super) k: usize,
}

impl TrialId {
    /// The IMU of its cell (a preset name or a TOML file).
    pub(super) fn imu(&self) -> &str {
        &self.imu
    }

    /// Its cell in words: IMU, harshness, rate and speed.
    pub(super) fn cell_label(&self) -> String {
        let speed = self.speed.map(|v| format!(", {v} m/s")).unwrap_or_default();
        format!(
            "{}, harshness {}, {} Hz{speed}",
            self.imu, self.harshness, self.rate
        )
    }
}

pub(super) fn trial_ids(e: &Experiment) -> Vec<TrialId> {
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

/// Per-sample data of one variant on one trial, for the pictures.
pub struct Track {
    /// Variant.
    pub variant: u8,
    /// (t, N, E, D) estimates.
    pub points: Vec<(f64, f64, f64, f64)>,
}

/// A trial's rows, its variants' tracks, the truth track (t, N, E, D relative to the start)
/// and the samples its sensor's saturation clipped.
pub(super) type TrialOutcome = (
    Vec<TrialRow>,
    Vec<Track>,
    Vec<(f64, f64, f64, f64)>,
    zupt_gait_sim::imu_model::Clipped,
);

/// A trial's variants' tracks and its truth track, as in [`TrialOutcome`].
pub(super) type Tracks = (Vec<Track>, Vec<(f64, f64, f64, f64)>);

/// The walk of trial `id` within its cell: `k mod walks` with `--walks`, else its own (`k`).
pub(super) fn walk_index(e: &Experiment, id: &TrialId) -> usize {
    if e.walks > 0 {
        id.k % e.walks
    } else {
        id.k
    }
}

/// The simulation of a trial: its cell's gait, sensor and rate, its walk's and noise seeds.
pub(super) fn trial_spec(e: &Experiment, id: &TrialId) -> Result<(SimSpec, usize)> {
    let mut imu = simulate::load_imu(&id.imu)?;
    simulate::set_rate(&mut imu, id.rate)?;
    let walk_k = walk_index(e, id);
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
    .with_foot_motion(e.foot_motion)
    .with_physics(e.physics);
    if let Some(v) = id.speed {
        gait = gait.at_speed(e.gait, v).map_err(|er| er.to_string())?;
    }
    let spec = SimSpec {
        scenario: e.scenario,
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

/// Key of a cell: IMU, harshness, rate and speed (bits; `u64::MAX` for the default walk).
pub(super) type CellId = (String, u64, u64, u64);

pub(super) fn speed_bits(v: Option<f64>) -> u64 {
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
            let r = filter_noise::stance_residual(&spec, e.stance.detector(), e.filter_noise)?;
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

/// What a stance detection depends on: the detector settings, gravity (m/s²) and the sample
/// period (s).
type DetectorKey = (zupt_core::config::DetectorConfig, f64, f64);

/// A trial's simulation: its spec, walk, IMU samples, true stance and clipped samples.
pub(super) struct Simulated {
    spec: SimSpec,
    walk_k: usize,
    walk: std::sync::Arc<zupt_gait_sim::gait::Walk>,
    samples: Vec<zupt_core::ImuSample>,
    stance: Vec<bool>,
    clipped: Clipped,
}

/// Simulate trial `id`: its walk (from `walks` when trials share it) and its IMU realisation.
///
/// # Errors
/// The simulator's or the IMU model's error.
pub(super) fn simulate_trial(
    e: &Experiment,
    id: &TrialId,
    walks: Option<&walks::WalkCache>,
) -> Result<Simulated> {
    let (spec, walk_k) = trial_spec(e, id)?;
    let walk = match walks {
        Some(c) => c.walk(e, id, &spec)?,
        None => std::sync::Arc::new(simulate::walk(&spec)?),
    };
    let (samples, stance) = simulate::imu_of(&walk, &spec.imu, spec.imu_seed)?;
    let clipped = spec.imu.clipped(&samples);
    Ok(Simulated {
        spec,
        walk_k,
        walk,
        samples,
        stance,
        clipped,
    })
}

/// Run one trial: simulate, then every variant on the same samples.
pub(super) fn run_trial(
    e: &Experiment,
    cal: &Calibration,
    id: &TrialId,
    keep_tracks: bool,
    walks: Option<&walks::WalkCache>,
) -> Result<TrialOutcome> {
    let sim = simulate_trial(e, id, walks)?;
    evaluate(e, cal, id, &sim, keep_tracks)
}

/// Every variant of `e` on the samples of `sim`, trial `id`'s simulation.
pub(super) fn evaluate(
    e: &Experiment,
    cal: &Calibration,
    id: &TrialId,
    sim: &Simulated,
    keep_tracks: bool,
) -> Result<TrialOutcome> {
    let Simulated {
        spec,
        walk_k,
        walk,
        samples,
        stance,
        clipped,
    } = sim;
    let (walk_k, clipped) = (*walk_k, *clipped);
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
    // The variants share the detector settings: one detection pass serves them all, and each
    // variant's filter runs through the engine on those decisions as an external stance
    // column (`zupt run --stance file`; the outputs are each variant's own, bit for bit).
    let mut detected: Option<(DetectorKey, Vec<bool>)> = None;
    let residual = if e.filter_noise == FilterNoise::Openshoe {
        None
    } else {
        Some(
            cal.get(&(
                id.imu.clone(),
                id.harshness.to_bits(),
                id.rate.to_bits(),
                speed_bits(id.speed),
            ))
            .ok_or("no calibration for the cell")?,
        )
    };
    let ext = e.stance == McStance::Truth;
    for &v in &e.variants {
        // The engine's one configuration order, as `zupt run` on this walk's directory with
        // `--variant v --stance … --threshold … --filter-noise …` (the cell's calibration
        // measured once, not per trial).
        let cfg = crate::engine::Estimator {
            variant: Some(v),
            detector: Some(e.stance.detector()),
            threshold: Some(e.detector_threshold),
            filter_noise: Some(e.filter_noise),
            ..Default::default()
        }
        .config_with(
            std::path::Path::new("simulated walk"),
            zupt_core::io::Format::Csv,
            None,
            Some((spec, residual)),
        )
        .map_err(|er| er.to_string())?;
        let stance_in = ext.then_some(&stance[..]);
        let (cfg, labels) = if e.smooth {
            // The smoother detects over the whole record itself, as `zupt run --smooth`.
            (cfg, stance_in.map(<[bool]>::to_vec))
        } else {
            let key = (cfg.detector, cfg.gravity_m_s2, cfg.sample_period_s);
            if detected.as_ref().is_none_or(|d| d.0 != key) {
                let decided = navigator::detect(&cfg, samples, stance_in);
                detected = Some((key, decided.into_iter().map(|d| d.1).collect()));
            }
            let labels = detected.as_ref().expect("just detected").1.clone();
            let mut cfg = cfg;
            cfg.detector.kind = zupt_core::detector::DetectorKind::External;
            (cfg, Some(labels))
        };
        let out = engine_outputs(e.smooth, cfg, samples, labels)?;
        let (h, z, y) =
            crate::engine::checkpoint_errors(&out, cps).ok_or("no checkpoints after the start")?;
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
            let true_yaw =
                zupt_core::math::euler_from_dcm(&zupt_core::math::dcm_unit(tr.q_nb.quaternion())).z;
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
    Ok((rows, tracks, truth_track, clipped))
}

/// Every output of the engine ([`crate::engine::run_loaded`], as `zupt run`) over a trial's
/// samples in memory, with `stance` as the record's stance column (used when `cfg`'s detector
/// is [`zupt_core::detector::DetectorKind::External`]).
fn engine_outputs(
    smooth: bool,
    cfg: Config,
    samples: &[zupt_core::ImuSample],
    stance: Option<Vec<bool>>,
) -> Result<Vec<zupt_core::Output>> {
    use crate::engine::{Estimator, Input, Loaded, Outputs, Plan};
    let label = PathBuf::from("simulated walk");
    let record = zupt_core::io::Record {
        samples: samples.to_vec(),
        stance,
        truth_pos_m: None,
        lines: Vec::new(),
        notes: Vec::new(),
        warnings: Vec::new(),
    };
    let format = zupt_core::io::Format::Csv;
    let plan = Plan {
        estimator: Estimator {
            smooth,
            ..Default::default()
        },
        outputs: Outputs {
            keep_trajectory: true,
            ..Default::default()
        },
        // No stance-gap warning: nobody reads a trial's warnings.
        max_stance_gap_s: f64::INFINITY,
        ..Plan::new(Input::Path(label.clone()))
    };
    // `engine::prepare` of an `Input::Record`, without its copy of the samples.
    let loaded = Loaded {
        prepared: zupt_core::io::reader::Prepared::record(record, format),
        label,
        simulated: None,
    };
    Ok(crate::engine::run_loaded(&plan, &loaded, cfg)?.trajectory)
}

/// Run every trial of `e` in memory (parallel, deterministic), rows sorted by trial and variant.
///
/// # Errors
/// The first trial's error.
pub fn run_experiment(e: &Experiment) -> Result<Vec<TrialRow>> {
    let mut ids = trial_ids(e);
    let cal = calibrate(e)?;
    walks::walk_order(e, &mut ids);
    let cache = walks::WalkCache::new(e, &ids);
    let res: Result<Vec<Vec<TrialRow>>> = ids
        .par_iter()
        .map(|id| run_trial(e, &cal, id, false, Some(&cache)).map(|r| r.0))
        .collect();
    let mut rows: Vec<TrialRow> = res?.into_iter().flatten().collect();
    rows.sort_by_key(|r| (r.trial, r.variant));
    Ok(rows)
}

/// The γ grid of [`tune_threshold`]: γ = 10^(k/2) for these k.
pub const TUNE_GRID_HALF_DECADES: [i32; 9] = [4, 5, 6, 7, 8, 9, 10, 11, 12];

/// Choose γ on training walks (seeds disjoint from the evaluation's): the grid value with the
/// smallest mean eq. 20 error of variant 1. Returns γ and the table (γ, mean error).
/// The training walks come from (and go into) the walk `library` when one is given.
///
/// # Errors
/// No training walks (`trials` 0), or a trial's error.
pub fn tune_threshold(
    e: &Experiment,
    trials: usize,
    library: Option<&zupt_gait_sim::library::WalkLibrary>,
) -> Result<(f64, Vec<(f64, f64)>)> {
    if trials == 0 {
        return Err("the threshold tuner needs at least one training walk per grid point".into());
    }
    // One experiment per grid point; they differ only in γ, so their trials are the same
    // walks and IMU samples (no seed depends on γ): each is simulated once and run at every γ.
    let grid: Vec<Experiment> = TUNE_GRID_HALF_DECADES
        .iter()
        .map(|&k| Experiment {
            trials,
            variants: vec![1],
            seed: mix(e.seed, 0x7ea1_0000),
            detector_threshold: 10f64.powf(f64::from(k) / 2.0),
            stance: McStance::Shoe,
            ..e.clone()
        })
        .collect();
    let base = &grid[0];
    // The calibration walks (matched filter noise) do not depend on γ either: the residual is
    // measured with the detector's default threshold.
    let cal = calibrate(base)?;
    let mut ids = trial_ids(base);
    walks::walk_order(base, &mut ids);
    let cache = walks::WalkCache::new(base, &ids).with_library(library.cloned());
    // Per trial, its rows at each grid point.
    let per_trial: Vec<(usize, Vec<Vec<TrialRow>>)> = ids
        .par_iter()
        .map(|id| {
            let sim = simulate_trial(base, id, Some(&cache))?;
            let rows = grid
                .iter()
                .map(|t| evaluate(t, &cal, id, &sim, false).map(|o| o.0))
                .collect::<Result<Vec<_>>>()?;
            Ok((id.trial, rows))
        })
        .collect::<Result<_>>()?;
    let mut per_trial = per_trial;
    per_trial.sort_by_key(|p| p.0);
    let mut table = Vec::new();
    for (j, t) in grid.iter().enumerate() {
        // Rows in trial order, summed in that order (as `run_experiment` would give them).
        let rows: Vec<&TrialRow> = per_trial.iter().flat_map(|p| &p.1[j]).collect();
        let m = rows.iter().map(|r| r.pos_rms_m).sum::<f64>() / rows.len().max(1) as f64;
        table.push((t.detector_threshold, m));
    }
    let best = table
        .iter()
        .copied()
        .filter(|x| x.1.is_finite())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .ok_or("no finite training result")?;
    Ok((best.0, table))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A trial's variants through the engine, on one detection read back as an external
    /// stance column, give the outputs of the filter run on the detector's own decisions
    /// (`navigator::run_detected`), bit for bit: the stance column carries every decision,
    /// and the engine adds nothing to the filter.
    #[test]
    fn engine_outputs_are_the_filter_on_the_detected_stance() {
        let e = Experiment {
            trials: 1,
            scenario_params: ScenarioParams {
                strides: 2,
                ..Default::default()
            },
            ..Default::default()
        };
        let id = &trial_ids(&e)[0];
        let sim = simulate_trial(&e, id, None).unwrap();
        for v in [1, 5] {
            let cfg = crate::engine::Estimator {
                variant: Some(v),
                ..Default::default()
            }
            .config_with(
                std::path::Path::new("simulated walk"),
                zupt_core::io::Format::Csv,
                None,
                Some((&sim.spec, None)),
            )
            .unwrap();
            let decided = navigator::detect(&cfg, &sim.samples, None);
            let want = navigator::run_detected(&cfg, &decided).unwrap();
            let labels: Vec<bool> = decided.iter().map(|d| d.1).collect();
            assert!(labels.iter().any(|&z| z) && labels.iter().any(|&z| !z));
            let mut ext = cfg;
            ext.detector.kind = zupt_core::detector::DetectorKind::External;
            let got = engine_outputs(false, ext, &sim.samples, Some(labels)).unwrap();
            assert_eq!(got.len(), want.len());
            for (g, w) in got.iter().zip(&want) {
                assert_eq!(format!("{g:?}"), format!("{w:?}"), "variant {v}");
            }
        }
    }
}
