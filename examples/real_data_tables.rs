//! Prints the real-data tables of docs/RESULTS.md: the seven variants on the OpenShoe walk (end-point
//! errors) and on the PyShoe walk (ARMSE), and each detector at its best threshold on PyShoe.
//!
//! Run: `cargo run --release --example real_data_tables`

use std::path::Path;

use nalgebra::Vector3;
use zupt_core::config::Config;
use zupt_core::detector::DetectorKind;
use zupt_core::io::{self, Format};
use zupt_core::{metrics, navigator};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    let os = io::read(
        &root.join("openshoe-100521-44/data_inert.txt"),
        Format::Openshoe,
    )?;
    let ps = io::read(
        &root.join("pyshoe-vicon/2017-11-22-11-23-25.csv"),
        Format::Pyshoe,
    )?;
    let truth = ps.truth_pos_m.clone().expect("PyShoe truth");
    let pyshoe_cfg = |v: u8| -> Config {
        let mut c = Config::variant(v).unwrap();
        c.gravity_m_s2 = 9.8029;
        c.sample_period_s = 1.0 / 200.0;
        c
    };
    let armse = |cfg: &Config, stance: Option<&[bool]>| -> Result<f64, zupt_core::Error> {
        let out = navigator::run(cfg, &ps.samples, stance)?;
        let est: Vec<Vector3<f64>> = out.iter().map(|o| o.state.pos_m).collect();
        Ok(metrics::armse_2d(&est, &truth, 0.8).unwrap_or(f64::NAN))
    };

    println!("| variant | OpenShoe end error, horizontal (m) | OpenShoe end error, vertical (m) | PyShoe ARMSE, zv_shoe_opt (m) |");
    println!("|---|---|---|---|");
    for v in 1..=7u8 {
        let mut cfg = Config::variant(v)?;
        cfg.detector.kind = DetectorKind::Shoe; // OpenShoe's fixed detector
        let out = navigator::run(&cfg, &os.samples, None)?;
        let (h, z) = metrics::end_error(&out[0].state.pos_m, &out.last().unwrap().state.pos_m);
        let mut pc = pyshoe_cfg(v);
        pc.detector.kind = DetectorKind::External;
        let a = armse(&pc, ps.stance.as_deref())?;
        println!("| {v} | {h:.4} | {z:.4} | {a:.4} |");
    }
    let mut cfg = Config::variant(2)?;
    cfg.detector.kind = DetectorKind::Shoe;
    cfg.openshoe_bias_zeroing = true;
    let out = navigator::run(&cfg, &os.samples, None)?;
    let (h, z) = metrics::end_error(&out[0].state.pos_m, &out.last().unwrap().state.pos_m);
    println!("| 2 with OpenShoe's bias zeroing | {h:.4} | {z:.4} | |");

    println!();
    println!("| detector (W = 5) | best threshold γ | PyShoe ARMSE, variant 1 (m) | variant 4 at that γ (m) | stance fraction |");
    println!("|---|---|---|---|---|");
    for kind in [
        DetectorKind::Shoe,
        DetectorKind::Are,
        DetectorKind::Mv,
        DetectorKind::Mag,
    ] {
        let mut best = (f64::INFINITY, 0.0);
        for k in 0..=48 {
            let gamma = 10f64.powf(k as f64 / 4.0);
            let mut c = pyshoe_cfg(1);
            c.detector.kind = kind;
            c.detector.window = 5;
            c.detector.threshold = gamma;
            if let Ok(a) = armse(&c, None) {
                if a < best.0 {
                    best = (a, gamma);
                }
            }
        }
        let mut c4 = pyshoe_cfg(4);
        c4.detector.kind = kind;
        c4.detector.window = 5;
        c4.detector.threshold = best.1;
        let a4 = armse(&c4, None)?;
        let out = navigator::run(&c4, &ps.samples, None)?;
        let sf = out.iter().filter(|o| o.stance).count() as f64 / out.len() as f64;
        println!(
            "| {kind:?} | {:.3e} | {:.4} | {a4:.4} | {sf:.3} |",
            best.1, best.0
        );
    }
    let sf =
        ps.stance.as_ref().unwrap().iter().filter(|b| **b).count() as f64 / ps.samples.len() as f64;
    println!("| zv_shoe_opt (PyShoe's own) | | see above | | {sf:.3} |");
    Ok(())
}
