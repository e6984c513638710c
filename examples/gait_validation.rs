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

use std::path::Path;

use zupt::gait_validation::{compare, profile, recorded, simulated, tables};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let extra: Vec<String> = std::env::args().skip(1).collect();
    let real_reference = extra.iter().any(|a| a == "--real-reference");
    let extra: Vec<&str> = extra
        .iter()
        .map(String::as_str)
        .filter(|a| *a != "--real-reference")
        .collect();
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    let (s, st) = if real_reference {
        let test = std::fs::read_dir(data.join("pyshoe-vicon"))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .find(|p| p.extension().is_some_and(|x| x == "csv"))
            .ok_or("no PyShoe walk in ../shared/data/pyshoe-vicon")?;
        recorded(&test)?
    } else {
        simulated(&extra)?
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
