//! The experiment of a Monte Carlo from its defaults, its `--config` TOML and its flags, each
//! value checked with the flag or the file line that gave it; and the cells and shards it
//! splits into.

use super::*;

/// The experiment from defaults, the config file and the flags.
pub fn experiment_of(a: &McArgs) -> Result<Experiment> {
    let mut e = Experiment::default();
    let mut config_text = String::new();
    if let Some(p) = &a.config {
        let text = zupt_core::toml_lines::read(p).map_err(|er| format!("{}: {er}", p.display()))?;
        config_text.clone_from(&text);
        e = toml::from_str(&text)
            .map_err(|er: toml::de::Error| zupt_core::toml_lines::describe(p, &text, &er))?;
    }
    if let Some(n) = a.trials {
        e.trials = n;
    }
    if let Some(v) = &a.variants {
        e.variants.clone_from(&v.0);
    }
    if let Some(v) = &a.imu {
        e.imu.clone_from(&v.0);
    }
    if let Some(v) = &a.harshness {
        e.harshness.clone_from(&v.0);
    }
    if let Some(v) = &a.rate {
        e.rate_hz.clone_from(&v.0);
    }
    if let Some(v) = a.scenario {
        e.scenario = v;
    }
    if let Some(v) = a.seed {
        e.seed = v;
    }
    if let Some(v) = a.stance {
        e.stance = v;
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
        e.speed_m_s.clone_from(&v.0);
    }
    if let Some(g) = a.gait {
        e.gait = g;
    }
    if let Some(m) = a.foot_motion {
        e.foot_motion = m;
    }
    if let Some(m) = a.physics {
        e.physics = m;
    }
    if let (Some(k), None) = (a.noise_seeds, a.walks) {
        return Err(format!(
            "--noise-seeds {k} needs --walks N: the IMU realisations are per walk (trials = N × {k})"
        )
        .into());
    }
    if let (Some(k), Some(w)) = (a.noise_seeds, a.walks) {
        let n = k
            .checked_mul(w)
            .ok_or_else(|| format!("--noise-seeds {k} × --walks {w}: too many trials"))?;
        if let Some(t) = a.trials.filter(|&t| t != n) {
            return Err(format!(
                "--trials {t} contradicts --noise-seeds {k} × --walks {w} = {n} trials: give --trials or the two others, not both"
            )
            .into());
        }
        e.trials = n;
    }
    if e.trials == 0
        || e.variants.is_empty()
        || e.imu.is_empty()
        || e.harshness.is_empty()
        || e.rate_hz.is_empty()
    {
        return Err("an empty experiment: trials, variants, imu, harshness and rate need at least one value each".into());
    }
    let cells = cell_count(&e);
    if e.trials.saturating_mul(cells) > MAX_TRIALS {
        return Err(format!(
            "{} trials per cell × {cells} cells: more than {MAX_TRIALS} trials in one experiment (each is a simulated walk, and their list and results are held in memory); run several experiments with other seeds, or fewer cells",
            e.trials
        )
        .into());
    }
    // Where a value came from, for its message: the flag, or the experiment TOML's line.
    let origin = |flag: &str, given: bool, key: &str| match &a.config {
        Some(p) if !given => format!(
            "{}:{}: {key}",
            p.display(),
            zupt_core::config::find_key_line(&config_text, key)
        ),
        _ => format!("--{flag}"),
    };
    for v in &e.variants {
        Config::variant(*v).map_err(|er| {
            format!(
                "{} {v}: {er}",
                origin("variants", a.variants.is_some(), "variants")
            )
        })?;
    }
    for i in &e.imu {
        let imu = simulate::load_imu(i)?;
        for &r in &e.rate_hz {
            let mut m = imu.clone();
            simulate::set_rate(&mut m, r)
                .map_err(|er| format!("{}: {er}", origin("rate", a.rate.is_some(), "rate_hz")))?;
        }
    }
    // Everything a trial needs is checked here, before any file is written.
    for &h in &e.harshness {
        GaitParams {
            harshness: h,
            ..Default::default()
        }
        .validate()
        .map_err(|er| {
            format!(
                "{} {h}: {er}",
                origin("harshness", a.harshness.is_some(), "harshness")
            )
        })?;
    }
    for &v in &e.speed_m_s {
        GaitParams::default().at_speed(e.gait, v).map_err(|er| {
            format!(
                "{} {v}: {er}",
                origin("speed", a.speed.is_some(), "speed_m_s")
            )
        })?;
    }
    // The walk of every cell (scenario, strides, pauses, duration), planned but not simulated.
    for id in trial_ids(&e).iter().filter(|t| t.k == 0) {
        let (spec, _) = trial_spec(&e, id)?;
        simulate::check_walk(&spec).map_err(|er| match &a.config {
            Some(p) if config_text.contains("scenario_params") => format!(
                "{}:{}: scenario_params ({}): {er}",
                p.display(),
                zupt_core::config::find_key_line(&config_text, "scenario_params")
                    .max(section_line(&config_text, "scenario_params")),
                id.cell_label()
            ),
            _ => format!("{}: {er}", id.cell_label()),
        })?;
    }
    Ok(e)
}

/// 1-based line of the `[name]` section header in `text` (or 1).
pub(super) fn section_line(text: &str, name: &str) -> usize {
    text.lines()
        .position(|l| l.trim() == format!("[{name}]"))
        .map_or(1, |i| i + 1)
}

/// Cells of an experiment: IMU × harshness × rate × speed.
pub(super) fn cell_count(e: &Experiment) -> usize {
    [
        e.imu.len(),
        e.harshness.len(),
        e.rate_hz.len(),
        e.speed_m_s.len().max(1),
    ]
    .iter()
    .fold(1usize, |a, &b| a.saturating_mul(b))
}

/// Most trials of one experiment, over all its cells: each is a simulated walk (about a
/// second of CPU), and the trial list and every trial's rows are held in memory.
pub const MAX_TRIALS: usize = 1_000_000;
