//! `--plot DIR`: the pictures of a run.

use std::path::Path;

use crate::error::Result;

/// `--plot DIR`: `ground_track`, `height` and `stance` over time, each as PNG and SVG, from
/// `(t_s, position NED m, stance)` points; a non-empty directory is refused unless `force`.
///
/// # Errors
/// A message naming the directory or file.
pub fn plot_points(dir: &Path, force: bool, points: &[crate::pipeline::PlotPoint]) -> Result<()> {
    use crate::plot::{lines, Series};
    let _lock = crate::outdir::prepare_dir(dir, force, crate::outdir::DirKind::Plot)?;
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
