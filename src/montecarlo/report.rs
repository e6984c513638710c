//! What a run writes: trials.csv, summary.{csv,json,md}, trials.jsonl, the pictures.

use super::*;

pub(super) fn cell_key(r: &TrialRow) -> CellKey {
    (
        r.imu.clone(),
        r.harshness.to_bits(),
        r.rate_hz.to_bits(),
        speed_bits(r.speed_m_s),
    )
}

/// A speed as a CSV field: empty for the default walk.
pub(super) fn speed_field(bits: u64) -> String {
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
    w += &Metric::ALL.map(Metric::name).join(",");
    w += ",speed_m_s\n";
    for r in &rows {
        w += &format!(
            "{},{},{},{},{},{}",
            r.trial, r.imu, r.harshness, r.rate_hz, r.walk, r.variant
        );
        for m in Metric::ALL {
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
            for m in Metric::ALL {
                let xs: Vec<f64> = vs.iter().map(|x| x.metric(m)).collect();
                let s = stats(&xs);
                csv += &format!(
                    "{imu},{h},{r},{v},{m},{},{},{},{},{},{},{spf}\n",
                    s.n, s.mean, s.median, s.sd, s.ci_low, s.ci_high
                );
                mj.insert(
                    m.to_string(),
                    serde_json::to_value(s).expect("stats serialise"),
                );
                if m != Metric::StanceFraction {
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
            for m in [
                Metric::PosRms,
                Metric::HeightRms,
                Metric::YawRms,
                Metric::EndError,
            ] {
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
                pj.insert(
                    m.to_string(),
                    serde_json::json!({"stats": s, "wilcoxon_p": p}),
                );
                if m != Metric::EndError {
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

/// Write `s` to `p` whole or not at all: under a temporary name beside it, moved into place
/// when complete (a signal or a full disk leaves the earlier file, never a cut one).
pub(super) fn write(p: &Path, s: &str) -> Result<()> {
    crate::outdir::write_whole(p, s.as_bytes())
}

/// The build that wrote a `trials.jsonl` ([`BUILD_KEY`] of its header): `None` for a file of
/// a zupt before the key existed.
pub(super) type Build = Option<String>;

/// The header key of the build fingerprint in `trials.jsonl`.
pub(super) const BUILD_KEY: &str = "build";

/// The first line of `trials.jsonl`: the experiment's JSON with the build that runs it under
/// [`BUILD_KEY`] (`build`: [`super::BUILD_FINGERPRINT`], or a merged file's shards' build).
///
/// # Errors
/// If the experiment does not serialise (it always does).
pub(super) fn header_line(e: &Experiment, build: &Build) -> Result<String> {
    let mut v = serde_json::to_value(e).map_err(|er| er.to_string())?;
    if let (Some(b), Some(m)) = (build, v.as_object_mut()) {
        m.insert(BUILD_KEY.into(), b.clone().into());
    }
    Ok(serde_json::to_string(&v).map_err(|er| er.to_string())? + "\n")
}

/// A `trials.jsonl` read: its experiment and the build that wrote it (`None`: an empty or
/// missing file), and its trial rows.
pub(super) type Jsonl = (Option<(Experiment, Build)>, Vec<TrialRow>);

/// A `trials.jsonl`: its experiment and the build that wrote it (from the header; `None`
/// without one), and its trial rows.
///
/// # Errors
/// A header that is no experiment, or a row that does not parse (but a cut last line),
/// naming the file and line.
pub(super) fn read_jsonl(p: &Path) -> Result<Jsonl> {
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
            let bad = |e: serde_json::Error| format!("{}:1: experiment header: {e}", p.display());
            let mut v: serde_json::Value = serde_json::from_str(l).map_err(bad)?;
            let build = match v.as_object_mut().and_then(|m| m.remove(BUILD_KEY)) {
                Some(serde_json::Value::String(b)) => Some(b),
                Some(other) => {
                    return Err(format!(
                    "{}:1: experiment header: `{BUILD_KEY}` is {other}, not a fingerprint string",
                    p.display()
                )
                    .into())
                }
                None => None,
            };
            exp = Some((serde_json::from_value::<Experiment>(v).map_err(bad)?, build));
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

pub(super) fn pictures(
    dir: &Path,
    e: &Experiment,
    cal: &Calibration,
    rows: &[TrialRow],
    first: Option<Tracks>,
) -> Result<()> {
    use crate::plot::{error_bars, lines, Pictures, Series};
    let mut pics = Pictures::default();
    let key = rows.first().map(cell_key);
    for (m, label) in [
        (Metric::PosRms, "eq. 20 position error (m)"),
        (Metric::HeightRms, "eq. 21 height error (m)"),
        (Metric::YawRms, "yaw error (deg)"),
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
                &mut pics,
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
                &mut pics,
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
    // The first trial's tracks, kept by the run; a resumed run that did not redo it runs it
    // again (the same bits).
    let (tracks, truth) = match first {
        Some(t) => t,
        None => {
            let ids = trial_ids(e);
            let cal = if cal.is_empty() { &calibrate(e)? } else { cal };
            let (_, tracks, truth, _) = run_trial(e, cal, &ids[0], true, None)?;
            (tracks, truth)
        }
    };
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
            &mut pics,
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
            &mut pics,
            &dir.join(format!("height.{ext}")),
            "height over time, trial 0",
            "time (s)",
            "height (m)",
            &series,
            false,
        )?;
    }
    pics.commit()?;
    Ok(())
}
