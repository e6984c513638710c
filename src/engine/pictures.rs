//! `--plot DIR`: the pictures of a run, of one foot or of both in one picture.

use std::path::Path;

use crate::error::Result;
use crate::pipeline::PlotPoint;
use crate::plot::{lines, Pictures, Series};
use zupt_core::strides::Stride;

/// One track in the pictures: its legend, its `(t_s, position NED m, stance)` points and its
/// strides.
#[derive(Debug, Clone, Copy)]
pub struct Track<'a> {
    /// The legend (`estimate`, or the foot).
    pub label: &'a str,
    /// The thinned outputs.
    pub points: &'a [PlotPoint],
    /// Every stride.
    pub strides: &'a [Stride],
}

/// `--plot DIR`: `ground_track`, `height`, `stance`, `stride_length` and `stride_speed` (each
/// stride at its end), each as PNG and SVG, every track in each picture; a non-empty
/// directory is refused unless `force` (and a directory of other files even with it).
///
/// # Errors
/// A message naming the directory or file.
pub fn plot_tracks(dir: &Path, force: bool, tracks: &[Track<'_>]) -> Result<()> {
    let _lock = crate::outdir::prepare_dir(dir, force, crate::outdir::DirKind::Plot)?;
    let of = |f: &dyn Fn(&PlotPoint) -> (f64, f64)| -> Vec<Vec<(f64, f64)>> {
        tracks
            .iter()
            .map(|t| t.points.iter().map(f).collect())
            .collect()
    };
    let per_stride = |f: fn(&Stride) -> f64| -> Vec<Vec<(f64, f64)>> {
        tracks
            .iter()
            .map(|t| t.strides.iter().map(|s| (s.t_end_s, f(s))).collect())
            .collect()
    };
    let pictures = [
        (
            "ground_track",
            "ground track",
            "east (m)",
            "north (m)",
            of(&|o| (o.1.y, o.1.x)),
            true,
        ),
        (
            "height",
            "height over time",
            "time (s)",
            "height (m)",
            of(&|o| (o.0, -o.1.z)),
            false,
        ),
        (
            "stance",
            "stance (1) over time",
            "time (s)",
            "stance",
            of(&|o| (o.0, o.2 as u8 as f64)),
            false,
        ),
        (
            "stride_length",
            "stride length",
            "time (s)",
            "stride length (m)",
            per_stride(|s| s.length_m),
            false,
        ),
        (
            "stride_speed",
            "stride speed",
            "time (s)",
            "speed (m/s)",
            per_stride(|s| s.speed_m_s),
            false,
        ),
    ];
    let mut pics = Pictures::default();
    for ext in ["png", "svg"] {
        for (name, title, x, y, data, equal) in &pictures {
            let series: Vec<Series> = tracks
                .iter()
                .zip(data)
                .map(|(t, points)| Series {
                    label: t.label.into(),
                    points,
                })
                .collect();
            lines(
                &mut pics,
                &dir.join(format!("{name}.{ext}")),
                title,
                x,
                y,
                &series,
                *equal,
            )?;
        }
    }
    pics.commit()
}
