//! The simulated default walk against the real walks in `../shared/data`: mean stride
//! profiles and peak levels, as markdown tables (the README's). See `zupt::gait_validation`.
//!
//! ```sh
//! cargo run --release --example gait_validation [-- --speed 1.4]
//! ```

use std::path::Path;

use zupt::gait_validation::{compare, profile, recorded, simulated, tables};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let extra: Vec<String> = std::env::args().skip(1).collect();
    let extra: Vec<&str> = extra.iter().map(String::as_str).collect();
    let (s, st) = simulated(&extra)?;
    let sim = profile(&s, &st).ok_or("the simulated walk has no stride")?;
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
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
