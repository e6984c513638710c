//! The nine PyShoe Vicon trials in `../shared/data` (one walk, eight training trials): zupt's
//! ARMSE against PyShoe's published per-trial-optimal SHOE ARMSE, for each variant, with zupt's
//! default (adaptive) detector, with PyShoe's stance labels (`--stance file`), and with the labels
//! and the smoother (`--smooth`). The same code path as `zupt run --summary-json`.
//! Prints Markdown tables.
//!
//! `cargo run --release --example pyshoe_trials [-- CONFIG.toml]` (a configuration on top of
//! each variant, as `zupt run --config`).

use std::path::{Path, PathBuf};

use zupt::engine::{self, Estimator, Input, Plan};
use zupt_core::io::Format;

fn plan(input: PathBuf, variant: u8, stance: &str, smooth: bool, config: Option<PathBuf>) -> Plan {
    Plan {
        format: Some(Format::Pyshoe),
        estimator: Estimator {
            variant: Some(variant),
            detector: Some(stance.parse().expect("a detector name")),
            config_file: config,
            smooth,
            ..Estimator::default()
        },
        ..Plan::new(Input::Path(input))
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let config = std::env::args().nth(1).map(PathBuf::from);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    let index: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(root.join("pyshoe-vicon-train/index.json"))
            .map_err(|e| e.to_string())?,
    )
    .map_err(|e| e.to_string())?;
    // (trial, file, published SHOE ARMSE m, training?)
    let mut trials = vec![(
        "2017-11-22-11-23-25".to_string(),
        root.join("pyshoe-vicon/2017-11-22-11-23-25.csv"),
        0.027,
        false,
    )];
    for (name, v) in index.as_object().ok_or("index.json: not an object")? {
        let shoe = v["published_armse_m"]["shoe"]
            .as_f64()
            .ok_or("index.json: no shoe ARMSE")?;
        trials.push((
            name.clone(),
            root.join(format!("pyshoe-vicon-train/{name}.csv")),
            shoe,
            true,
        ));
    }
    for (label, stance, smooth) in [
        ("default detector (adaptive)", "adaptive", false),
        ("PyShoe's labels (`--stance file`)", "file", false),
        (
            "PyShoe's labels, smoothed (`--stance file --smooth`)",
            "file",
            true,
        ),
    ] {
        println!("\n{label}: ARMSE ratio to PyShoe's published per-trial-optimal SHOE\n");
        let names: Vec<String> = trials
            .iter()
            .map(|t| format!("{}{}", t.0, if t.3 { "" } else { " (test)" }))
            .collect();
        println!("| variant | {} | median | worst |", names.join(" | "));
        println!("|---{}|---|---|", "|---".repeat(trials.len()));
        for v in 1..=7u8 {
            let mut ratios = Vec::new();
            for (_, path, published, _) in &trials {
                let p = plan(path.clone(), v, stance, smooth, config.clone());
                let j = engine::execute(&p)?.summary.to_json();
                ratios.push(j["armse_2d_m"].as_f64().ok_or("no ARMSE")? / published);
            }
            let cells: Vec<String> = ratios.iter().map(|r| format!("{r:.2}")).collect();
            let worst = ratios.iter().copied().fold(0.0, f64::max);
            println!(
                "| {v} | {} | {:.2} | {worst:.2} |",
                cells.join(" | "),
                zupt_core::metrics::median(ratios.clone())
            );
        }
    }
    Ok(())
}
