//! PNG and SVG line plots with plotters; text uses the DejaVu Sans font of the system
//! (Debian's fonts-dejavu-core), loaded once at run time.

use crate::error::Result;
use std::path::Path;

use plotters::prelude::*;

/// Pictures drawn under temporary names beside their final ones and moved into place
/// together ([`crate::outdir::Staged::commit`]): an earlier set of pictures is replaced only by a complete
/// one, and a failed or interrupted drawing (a signal removes the temporary files) leaves
/// nothing behind.
pub type Pictures = crate::outdir::Staged;

/// One line: label and points.
pub struct Series<'a> {
    /// Legend label.
    pub label: String,
    /// Points (x, y).
    pub points: &'a [(f64, f64)],
}

const FONT_PATHS: [&str; 2] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
];

fn register_font() -> Result<()> {
    use std::sync::OnceLock;
    static DONE: OnceLock<std::result::Result<(), String>> = OnceLock::new();
    DONE.get_or_init(|| {
        let bytes = FONT_PATHS
            .iter()
            .find_map(|p| std::fs::read(p).ok())
            .ok_or_else(|| {
                format!(
                    "no font for plot text: install fonts-dejavu-core ({})",
                    FONT_PATHS.join(" or ")
                )
            })?;
        let leaked: &'static [u8] = Box::leak(bytes.into_boxed_slice());
        plotters::style::register_font("sans-serif", FontStyle::Normal, leaked)
            .map_err(|_| "font not usable".to_string())
    })
    .clone()
    .map_err(crate::error::Error::from)
}

fn bounds(series: &[Series], equal: bool) -> ((f64, f64), (f64, f64)) {
    let mut xr = (f64::INFINITY, f64::NEG_INFINITY);
    let mut yr = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(x, y) in s.points {
            if x.is_finite() && y.is_finite() {
                xr = (xr.0.min(x), xr.1.max(x));
                yr = (yr.0.min(y), yr.1.max(y));
            }
        }
    }
    if !xr.0.is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |r: (f64, f64)| {
        let d = (r.1 - r.0).max(1e-9) * 0.05;
        (r.0 - d, r.1 + d)
    };
    let (mut xr, mut yr) = (pad(xr), pad(yr));
    if equal {
        let (cx, cy) = (0.5 * (xr.0 + xr.1), 0.5 * (yr.0 + yr.1));
        let h = 0.5 * (xr.1 - xr.0).max(yr.1 - yr.0);
        xr = (cx - h, cx + h);
        yr = (cy - h, cy + h);
    }
    (xr, yr)
}

/// Draw `series` as lines into `path` (PNG or SVG by extension).
///
/// # Errors
/// A message naming the file when it cannot be drawn or written.
pub fn lines(
    pics: &mut Pictures,
    path: &Path,
    title: &str,
    xlabel: &str,
    ylabel: &str,
    series: &[Series],
    equal_axes: bool,
) -> Result<()> {
    register_font()?;
    let size = if equal_axes { (800, 800) } else { (1000, 500) };
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let svg = path.extension().is_some_and(|e| e == "svg");
    macro_rules! draw {
        ($root:expr) => {{
            let root = $root.into_drawing_area();
            root.fill(&WHITE).map_err(|e| err(&e))?;
            let ((x0, x1), (y0, y1)) = bounds(series, equal_axes);
            let mut chart = ChartBuilder::on(&root)
                .caption(title, ("sans-serif", 20))
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(x0..x1, y0..y1)
                .map_err(|e| err(&e))?;
            chart
                .configure_mesh()
                .x_desc(xlabel)
                .y_desc(ylabel)
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(|e| err(&e))?;
            for (i, s) in series.iter().enumerate() {
                let c = Palette99::pick(i).to_rgba();
                chart
                    .draw_series(LineSeries::new(s.points.iter().copied(), c.stroke_width(2)))
                    .map_err(|e| err(&e))?
                    .label(s.label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(|e| err(&e))?;
            root.present().map_err(|e| err(&e))?;
        }};
    }
    let tmp = pics.path_keeping_extension(path);
    if svg {
        draw!(SVGBackend::new(&tmp, size));
    } else {
        draw!(BitMapBackend::new(&tmp, size));
    }
    Ok(())
}

/// Error bars: per category a mean with a lower and upper bound (e.g. a 95 % interval).
///
/// # Errors
/// A message naming the file.
pub fn error_bars(
    pics: &mut Pictures,
    path: &Path,
    title: &str,
    ylabel: &str,
    cats: &[(String, f64, f64, f64)],
) -> Result<()> {
    register_font()?;
    let err = |e: &dyn std::fmt::Display| format!("{}: {e}", path.display());
    let svg = path.extension().is_some_and(|e| e == "svg");
    let ymax = cats.iter().map(|c| c.3).fold(0.0f64, f64::max).max(1e-9) * 1.15;
    macro_rules! draw {
        ($root:expr) => {{
            let root = $root.into_drawing_area();
            root.fill(&WHITE).map_err(|e| err(&e))?;
            let n = cats.len();
            let mut chart = ChartBuilder::on(&root)
                .caption(title, ("sans-serif", 18))
                .margin(10)
                .x_label_area_size(50)
                .y_label_area_size(60)
                .build_cartesian_2d(-0.5f64..(n as f64 - 0.5), 0.0..ymax)
                .map_err(|e| err(&e))?;
            let labels: Vec<String> = cats.iter().map(|c| c.0.clone()).collect();
            chart
                .configure_mesh()
                .y_desc(ylabel)
                .x_labels(n)
                .x_label_formatter(&|x| {
                    labels
                        .get(x.round() as usize)
                        .filter(|_| (x - x.round()).abs() < 1e-6)
                        .cloned()
                        .unwrap_or_default()
                })
                .label_style(("sans-serif", 13))
                .draw()
                .map_err(|e| err(&e))?;
            for (i, c) in cats.iter().enumerate() {
                let x = i as f64;
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(x, c.2), (x, c.3)],
                        BLACK.stroke_width(2),
                    )))
                    .map_err(|e| err(&e))?;
                chart
                    .draw_series(std::iter::once(Circle::new((x, c.1), 5, BLUE.filled())))
                    .map_err(|e| err(&e))?;
            }
            root.present().map_err(|e| err(&e))?;
        }};
    }
    let tmp = pics.path_keeping_extension(path);
    if svg {
        draw!(SVGBackend::new(&tmp, (900, 450)));
    } else {
        draw!(BitMapBackend::new(&tmp, (900, 450)));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn partials(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.contains(".partial-"))
            .collect()
    }

    /// Pictures replace earlier ones only when the whole set is drawn: a set dropped before
    /// its commit (a failed drawing) keeps the earlier files and leaves no temporary file; a
    /// committed one replaces them, and the backend saw the format's extension.
    #[test]
    fn pictures_are_written_whole_or_not_at_all() {
        let dir = std::env::temp_dir().join(format!("zupt-plot-whole-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let (a, b) = (dir.join("height.png"), dir.join("height.svg"));
        std::fs::write(&a, b"earlier").unwrap();
        std::fs::write(&b, b"earlier").unwrap();
        let pts = [(0.0, 0.0), (1.0, 2.0)];
        let series = [Series {
            label: "a".into(),
            points: &pts,
        }];
        if register_font().is_err() {
            return;
        }
        {
            let mut pics = Pictures::default();
            lines(&mut pics, &a, "t", "x", "y", &series, false).unwrap();
            // dropped before the second picture and the commit
        }
        assert_eq!(std::fs::read(&a).unwrap(), b"earlier");
        assert!(partials(&dir).is_empty(), "{:?}", partials(&dir));
        let mut pics = Pictures::default();
        lines(&mut pics, &a, "t", "x", "y", &series, false).unwrap();
        lines(&mut pics, &b, "t", "x", "y", &series, false).unwrap();
        assert_eq!(
            std::fs::read(&a).unwrap(),
            b"earlier",
            "not before the commit"
        );
        pics.commit().unwrap();
        assert_eq!(&std::fs::read(&a).unwrap()[1..4], b"PNG");
        assert!(std::fs::read_to_string(&b).unwrap().contains("<svg"));
        assert!(partials(&dir).is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
