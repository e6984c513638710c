//! The simulated default walk against the real walks in `../shared/data`: mean stride
//! profiles and peak levels, as markdown tables (the README's). See `zupt::gait_validation`.
//!
//! ```sh
//! cargo run --release --example gait_validation [-- --speed 1.4]
//! cargo run --release --example gait_validation -- --real-reference
//! ```
//!
//! `--real-reference` puts the PyShoe walk in the simulated walk's place: the training trials
//! against a real walk, the level a simulated walk could reach by these measures.
//! `--tilt-of-real` simulates the sensor at the PyShoe walk's mounting tilt, measured from its
//! first 0.5 s at rest (`mount_tilt_of`), and prints it on stderr.

use std::path::Path;

use clap::Parser;
use zupt::gait_validation::{compare, mount_tilt_of, profile, recorded, simulated, tables};
use zupt::simulate::MountTilt;
use zupt_gait_sim::gait::{FootMotion, GaitKind, GaitParams, Physics};

/// The example's flags: the simulated walk's gait, or a real reference.
#[derive(Parser)]
struct Flags {
    /// Gait speed (m/s) of the simulated walk (`zupt simulate --speed`).
    #[arg(long)]
    speed: Option<f64>,
    /// Walk or run, with `--speed`.
    #[arg(long, default_value = "walk")]
    gait: GaitKind,
    /// Out-of-plane foot motion (`zupt simulate --foot-motion`).
    #[arg(long, default_value = "planar")]
    foot_motion: FootMotion,
    /// How the world is stepped (`zupt simulate --physics`): multi-rate or single.
    #[arg(long, default_value = "multi-rate")]
    physics: Physics,
    /// The sensor's tilt on the shoe, deg (`zupt simulate --mount-tilt`).
    #[arg(long, value_name = "ROLL,PITCH,YAW", allow_hyphen_values = true)]
    mount_tilt: Option<MountTilt>,
    /// The PyShoe walk in the simulated walk's place.
    #[arg(long)]
    real_reference: bool,
    /// Simulate the sensor at the PyShoe walk's mounting tilt.
    #[arg(long)]
    tilt_of_real: bool,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let f = Flags::parse();
    let mut gait = GaitParams::default().with_foot_motion(f.foot_motion);
    if let Some(v) = f.speed {
        gait = gait.at_speed(f.gait, v)?;
    }
    if let Some(MountTilt(t)) = f.mount_tilt {
        gait.mount_tilt_deg = t;
    }
    let mut gait = gait.with_physics(f.physics);
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    let test = std::fs::read_dir(data.join("pyshoe-vicon"))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|x| x == "csv"))
        .ok_or("no PyShoe walk in ../shared/data/pyshoe-vicon")?;
    if f.tilt_of_real {
        let (r, _) = recorded(&test)?;
        let t = mount_tilt_of(&r).ok_or("the PyShoe walk is shorter than 0.5 s")?;
        eprintln!(
            "the PyShoe walk's mounting tilt: roll {:.1}°, pitch {:.1}°",
            t[0], t[1]
        );
        gait.mount_tilt_deg = t;
    }
    let (s, st) = if f.real_reference {
        recorded(&test)?
    } else {
        simulated(gait)?
    };
    let sim = profile(&s, &st).ok_or("the reference walk has no stride")?;
    let mut files: Vec<_> = std::fs::read_dir(data.join("pyshoe-vicon"))?
        .chain(std::fs::read_dir(data.join("pyshoe-vicon-train"))?)
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    files.sort();
    let mut rows = Vec::new();
    for f in files {
        let (r, rst) = recorded(&f)?;
        let Some(real) = profile(&r, &rst) else {
            eprintln!("{}: no stride of plausible duration", f.display());
            continue;
        };
        let c = compare(&sim, &real);
        let name = f
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        rows.push((name, real, c));
    }
    print!("{}", tables(&sim, &rows));
    Ok(())
}
