//! `zupt tune`: choose the filter's noise values and the detector's margin on training walks
//! with ground truth, and write them as a TOML configuration.
//!
//! **Training walks** are recordings with a reference trajectory (PyShoe's Vicon files: one
//! position per sample) or directories written by `zupt simulate` (checkpoints).
//!
//! **Error of a walk**: for a recording, PyShoe's ARMSE (heading aligned at 0.8 m, as `zupt
//! run --summary-json` reports `armse_2d_m`); for a simulated walk, eq. 20 at its checkpoints.
//! **Consistency**: the mean NEES of the position per degree of freedom, against the same
//! reference after the same alignment (2 dof, horizontal, for recordings; 3 dof at the
//! checkpoints for simulated walks); 1 for a consistent filter. Over the walks it is
//! averaged geometrically, so that one walk with a large heading error does not stand for all.
//!
//! **Criterion**, minimised: `ln(geometric mean of the walks' errors) + max(0, |ln(NEES/dof)| − ln 2)`.
//! Inside "NEES within a factor 2 of nominal" (both ways: a σ far too wide is as useless as
//! one far too narrow) only the error counts; beyond it, every factor e of excess weighs like a
//! factor e of error (a soft constraint, since on real walks with heading drift no setting may
//! reach it). The geometric mean keeps long walks from outweighing short ones.
//!
//! **Search**: coordinate descent from the variant's defaults, two passes over the knobs in
//! the order below, each knob tried at ×¼, ×½, ×1, ×2, ×4 of its current value (the margin at
//! 0, 0.25, 0.5, 0.75, 1 decade); a change is kept only if it lowers the criterion.
//! Deterministic. Knobs: `process_noise.acc_m_s2`, `process_noise.gyro_rad_s`,
//! `zupt_sigma_m_s`, `initial_sigma.gyro_bias_rad_s` (15-state variants),
//! `detector.adaptive.stance_margin_decades` (adaptive detector).

use crate::error::Result;
use std::path::{Path, PathBuf};

use clap::Args;
use nalgebra::{Rotation3, Vector3};
use zupt_core::config::Config;
use zupt_core::detector::DetectorKind;
use zupt_core::io::Format;
use zupt_core::{navigator, ImuSample};

/// Options of `zupt tune`.
#[derive(Args, Clone)]
pub struct TuneArgs {
    /// Training walks: recordings with a reference trajectory (PyShoe Vicon CSV) or `zupt
    /// simulate` directories.
    #[arg(long, required = true, num_args = 1..)]
    pub train: Vec<PathBuf>,
    /// Walks to evaluate the result on (never used for the choice).
    #[arg(long, num_args = 1..)]
    pub test: Vec<PathBuf>,
    /// The paper's variant, 1 to 7.
    #[arg(long)]
    pub variant: Option<u8>,
    /// Input format of the recordings (recognised from the contents when absent).
    #[arg(long)]
    pub format: Option<Format>,
    /// Write the configuration here.
    #[arg(long, default_value = "tuned.toml")]
    pub out: PathBuf,
    /// Overwrite `--out`.
    #[arg(long)]
    pub force: bool,
}

/// What a walk is compared with.
enum Reference {
    /// One reference position per sample (PyShoe's Vicon).
    PerSample(Vec<Vector3<f64>>),
    /// Checkpoints of a simulated walk.
    Checkpoints(Vec<zupt_gait_sim::gait::Checkpoint>),
}

/// A training or test walk, read once.
struct Walk {
    path: PathBuf,
    samples: Vec<ImuSample>,
    base: Config,
    reference: Reference,
}

/// The knobs, as absolute values.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Knobs {
    acc: f64,
    gyro: f64,
    zupt: f64,
    gyro_bias0: f64,
    margin: f64,
}

impl Knobs {
    fn of(c: &Config) -> Self {
        Knobs {
            acc: c.process_noise.acc_m_s2,
            gyro: c.process_noise.gyro_rad_s,
            zupt: c.zupt_sigma_m_s,
            gyro_bias0: c.initial_sigma.gyro_bias_rad_s,
            margin: c.detector.adaptive.stance_margin_decades,
        }
    }

    fn apply(&self, c: &mut Config) {
        c.process_noise.acc_m_s2 = self.acc;
        c.process_noise.gyro_rad_s = self.gyro;
        c.zupt_sigma_m_s = self.zupt;
        c.initial_sigma.gyro_bias_rad_s = self.gyro_bias0;
        c.detector.adaptive.stance_margin_decades = self.margin;
    }
}

fn load(path: &Path, a: &TuneArgs, variant: u8) -> Result<Walk> {
    use crate::engine::{self, Estimator, Input, Plan};
    let plan = Plan {
        format: a.format,
        estimator: Estimator::variant(Some(variant)),
        ..Plan::new(Input::classify(path, a.format))
    };
    let loaded = engine::prepare(&plan)?;
    let base = engine::config(&plan, &loaded)?;
    if base.detector.kind == DetectorKind::External {
        return Err(format!(
            "{}: zupt tune runs a detector; --stance file is not tunable",
            path.display()
        )
        .into());
    }
    let all = loaded.prepared.collect()?;
    let reference = match (loaded.simulated, all.truth_pos_m) {
        (Some((_, cps)), _) => Reference::Checkpoints(cps),
        (None, Some(truth)) => Reference::PerSample(truth),
        (None, None) => {
            return Err(format!(
                "{}: no reference trajectory (a training walk needs one: PyShoe's Vicon columns, or a `zupt simulate` directory)",
                path.display()
            )
            .into())
        }
    };
    Ok(Walk {
        path: path.to_path_buf(),
        samples: all.samples,
        base,
        reference,
    })
}

/// Error (m) and NEES per degree of freedom of one walk under `k`.
fn evaluate(w: &Walk, k: &Knobs) -> Result<(f64, f64)> {
    let mut cfg = w.base;
    k.apply(&mut cfg);
    cfg.validate()?;
    let out = navigator::run(&cfg, &w.samples, None).map_err(|source| {
        crate::error::Error::Estimator {
            path: w.path.clone(),
            source,
        }
    })?;
    match &w.reference {
        Reference::Checkpoints(cps) => {
            let (h, _, _) = crate::engine::checkpoint_errors(&out, cps)
                .ok_or_else(|| format!("{}: no checkpoint after the start", w.path.display()))?;
            let start = cps.first().ok_or("no checkpoints")?;
            let p0 = Vector3::from(start.pos_m);
            let (mut nees, mut n) = (0.0, 0.0);
            for c in cps.iter().skip(1) {
                let i = out.partition_point(|o| o.t_s < c.t_s).min(out.len() - 1);
                let o = &out[i];
                let d = o.state.pos_m - (Vector3::from(c.pos_m) - p0);
                nees += (0..3)
                    .map(|j| (d[j] / o.pos_std_m[j].max(1e-12)).powi(2))
                    .sum::<f64>();
                n += 1.0;
            }
            Ok((h, nees / n / 3.0))
        }
        Reference::PerSample(truth) => {
            let est: Vec<Vector3<f64>> = out.iter().map(|o| o.state.pos_m).collect();
            let armse = zupt_core::metrics::armse_2d(&est, truth, 0.8)
                .ok_or_else(|| format!("{}: the reference never moves 0.8 m", w.path.display()))?;
            // The same heading alignment as the ARMSE, for the NEES.
            let (e0, t0) = (est[0], truth[0]);
            let k = (0..truth.len())
                .find(|&k| (truth[k] - t0).xy().norm() >= 0.8)
                .unwrap_or(0);
            let (de, dt) = (est[k] - e0, truth[k] - t0);
            let rot =
                Rotation3::from_axis_angle(&Vector3::z_axis(), dt.y.atan2(dt.x) - de.y.atan2(de.x));
            let (mut nees, mut n) = (0.0, 0.0);
            for (o, t) in out.iter().zip(truth).step_by(10) {
                let d = rot * (o.state.pos_m - e0) - (t - t0);
                nees += (d.x / o.pos_std_m.x.max(1e-12)).powi(2)
                    + (d.y / o.pos_std_m.y.max(1e-12)).powi(2);
                n += 1.0;
            }
            Ok((armse, nees / n / 2.0))
        }
    }
}

/// Geometric-mean error, geometric-mean NEES per dof and the criterion over `walks`.
fn score(walks: &[Walk], k: &Knobs) -> Result<(f64, f64, f64)> {
    let mut log_e = 0.0;
    let mut log_n = 0.0;
    for w in walks {
        let (e, n) = evaluate(w, k)?;
        log_e += e.max(1e-9).ln();
        log_n += n.max(1e-12).ln();
    }
    let m = walks.len() as f64;
    let (g, n) = ((log_e / m).exp(), (log_n / m).exp());
    Ok((g, n, (log_e / m) + (n.ln().abs() - 2f64.ln()).max(0.0)))
}

/// Run the command.
pub fn run(a: TuneArgs) -> Result<()> {
    let variant = a.variant.unwrap_or(zupt_core::config::DEFAULT_VARIANT);
    let same = |x: &PathBuf| match (std::fs::canonicalize(x), std::fs::canonicalize(&a.out)) {
        (Ok(x), Ok(o)) => x == o,
        _ => false,
    };
    if let Some(x) = a.train.iter().chain(&a.test).find(|x| same(x)) {
        return Err(format!(
            "--out {}: is the recording {} that the tuner reads; name another file (even --force does not replace an input)",
            a.out.display(),
            x.display()
        )
        .into());
    }
    if a.out.exists() && !a.force {
        return Err(format!("{}: exists; pass --force to overwrite it", a.out.display()).into());
    }
    for (i, t) in a.train.iter().enumerate() {
        if a.train[..i].iter().any(|x| x == t) {
            return Err(format!(
                "{}: is given twice to --train; each training walk counts once",
                t.display()
            )
            .into());
        }
    }
    for t in &a.test {
        if a.train.iter().any(|x| x == t) {
            return Err(format!(
                "{}: is both a training and a test walk; a result is never judged on the data it was tuned on",
                t.display()
            ).into());
        }
    }
    let train: Vec<Walk> = a
        .train
        .iter()
        .map(|p| load(p, &a, variant))
        .collect::<Result<_, _>>()?;
    let test: Vec<Walk> = a
        .test
        .iter()
        .map(|p| load(p, &a, variant))
        .collect::<Result<_, _>>()?;
    let base = train[0].base;
    let start = Knobs::of(&base);
    let mut best = start;
    let (mut best_err, mut best_nees, mut best_j) = score(&train, &best)?;
    let (start_err, start_nees) = (best_err, best_nees);
    eprintln!(
        "tune: variant {variant}, {} training walks; start: error {best_err:.4} m, NEES/dof {best_nees:.2}",
        train.len()
    );
    let factors = [0.25, 0.5, 1.0, 2.0, 4.0];
    let margins = [0.0, 0.25, 0.5, 0.75, 1.0];
    for pass in 0..2 {
        for knob in 0..5 {
            if knob == 3 && !base.bias_states {
                continue;
            }
            if knob == 4 && base.detector.kind != DetectorKind::Adaptive {
                continue;
            }
            // The grid is around the knob's value at the start of its turn.
            let around = best;
            for i in 0..5 {
                let mut k = best;
                match knob {
                    0 => k.acc = around.acc,
                    1 => k.gyro = around.gyro,
                    2 => k.zupt = around.zupt,
                    3 => k.gyro_bias0 = around.gyro_bias0,
                    _ => {}
                }
                match knob {
                    0 => k.acc *= factors[i],
                    1 => k.gyro *= factors[i],
                    2 => k.zupt *= factors[i],
                    3 => k.gyro_bias0 *= factors[i],
                    _ => k.margin = margins[i],
                }
                if k == best {
                    continue;
                }
                let (e, n, j) = score(&train, &k)?;
                if j < best_j {
                    (best, best_err, best_nees, best_j) = (k, e, n, j);
                }
            }
        }
        eprintln!(
            "tune: pass {}: error {best_err:.4} m, NEES/dof {best_nees:.2}",
            pass + 1
        );
    }
    let mut text = format!(
        "# zupt tune, variant {variant}: trained on {} walks ({}).\n\
         # Criterion: ln(geometric-mean error) + max(0, |ln(NEES per dof)| - ln 2).\n\
         # Train: error {start_err:.4} -> {best_err:.4} m, NEES/dof {start_nees:.2} -> {best_nees:.2}.\n",
        train.len(),
        a.train
            .iter()
            .map(|p| p.file_name().unwrap_or(p.as_os_str()).to_string_lossy().into_owned())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let mut report = serde_json::json!({
        "variant": variant,
        "train": {"walks": train.len(), "error_m_before": start_err, "error_m_after": best_err,
                  "nees_per_dof_before": start_nees, "nees_per_dof_after": best_nees},
    });
    if !test.is_empty() {
        let (e0, n0, _) = score(&test, &start)?;
        let (e1, n1, _) = score(&test, &best)?;
        text += &format!(
            "# Test ({} walks, not used for the choice): error {e0:.4} -> {e1:.4} m, NEES/dof {n0:.2} -> {n1:.2}.\n",
            test.len()
        );
        report["test"] = serde_json::json!({"walks": test.len(), "error_m_before": e0,
            "error_m_after": e1, "nees_per_dof_before": n0, "nees_per_dof_after": n1});
    }
    text +=
        "# FMU parameters of the same values: zupt_sigma, process_noise_acc, process_noise_gyro,\n\
             # process_noise_acc_vertical (negative for \"acc_m_s2\"), initial_sigma_gyro_bias,\n\
             # detector_stance_margin.\n";
    text += &format!("zupt_sigma_m_s = {:?}\n\n", best.zupt);
    text += &format!(
        "[process_noise]\nacc_m_s2 = {:?}\ngyro_rad_s = {:?}\n",
        best.acc, best.gyro
    );
    // Not tuned: the base's, written so that the file means the same over any base (over
    // `zupt run`'s default, whose vertical σ is its own, too).
    text += &match base.process_noise.acc_vertical_m_s2 {
        Some(v) => format!("acc_vertical_m_s2 = {v:?}\n\n"),
        None => "acc_vertical_m_s2 = \"acc_m_s2\"\n\n".to_string(),
    };
    if base.bias_states {
        text += &format!(
            "[initial_sigma]\ngyro_bias_rad_s = {:?}\n\n",
            best.gyro_bias0
        );
    }
    if base.detector.kind == DetectorKind::Adaptive {
        text += &format!(
            "[detector.adaptive]\nstance_margin_decades = {:?}\n",
            best.margin
        );
    }
    // Written beside it and moved into place: an existing file is replaced only by a whole one.
    let mut staged = crate::outdir::Staged::default();
    let tmp = staged.path(&a.out);
    std::fs::write(&tmp, &text).map_err(|e| crate::error::Error::io(&a.out, e))?;
    staged.commit()?;
    crate::stdout::print_text(&(serde_json::to_string_pretty(&report)? + "\n"))?;
    eprintln!("tune: wrote {}", a.out.display());
    Ok(())
}
