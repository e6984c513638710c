//! The bias estimates of variants 2–7 over time on the OpenShoe walk, with the default
//! (adaptive) detector: `docs/bias_gyro_z_openshoe.png` (gyro z, °/s) and
//! `docs/bias_acc_x_openshoe.png` (accelerometer x, m/s²), and a Markdown table of every
//! component at the end of the walk.
//!
//! `cargo run --release --example bias_figure`

use std::path::Path;

use zupt::plot::{self, Series};
use zupt_core::config::Config;
use zupt_core::io::{self, Format};
use zupt_core::navigator;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let rec = io::read(
        &root.join("../shared/data/openshoe-100521-44/data_inert.txt"),
        Format::Openshoe,
    )
    .map_err(|e| e.to_string())?;
    let mut gz = Vec::new();
    let mut ax = Vec::new();
    println!("| variant | b_a,x | b_a,y | b_a,z (m/s²) | b_ω,x | b_ω,y | b_ω,z (°/s) |");
    println!("|---|---|---|---|---|---|---|");
    for v in 2..=7u8 {
        let cfg = Config::variant(v).map_err(|e| e.to_string())?;
        let out = navigator::run(&cfg, &rec.samples, None).map_err(|e| e.to_string())?;
        gz.push(
            out.iter()
                .step_by(10)
                .map(|o| (o.t_s, o.state.bias_gyro_rad_s.z.to_degrees()))
                .collect::<Vec<_>>(),
        );
        ax.push(
            out.iter()
                .step_by(10)
                .map(|o| (o.t_s, o.state.bias_acc_m_s2.x))
                .collect::<Vec<_>>(),
        );
        let l = out.last().ok_or("no output")?.state;
        let (a, g) = (l.bias_acc_m_s2, l.bias_gyro_rad_s.map(f64::to_degrees));
        println!(
            "| {v} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} |",
            a.x, a.y, a.z, g.x, g.y, g.z
        );
    }
    let mut pics = plot::Pictures::default();
    plot::lines(
        &mut pics,
        &root.join("docs/bias_gyro_z_openshoe.png"),
        "OpenShoe walk: gyro z-bias estimate",
        "t (s)",
        "b_ω,z (°/s)",
        &series(&gz),
        false,
    )?;
    plot::lines(
        &mut pics,
        &root.join("docs/bias_acc_x_openshoe.png"),
        "OpenShoe walk: accelerometer x-bias estimate",
        "t (s)",
        "b_a,x (m/s²)",
        &series(&ax),
        false,
    )?;
    pics.commit()?;
    Ok(())
}

fn series(d: &[Vec<(f64, f64)>]) -> Vec<Series<'_>> {
    d.iter()
        .enumerate()
        .map(|(i, p)| Series {
            label: format!("variant {}", i + 2),
            points: p,
        })
        .collect()
}
