//! The simulator's build fingerprint for the walk library (`library::SIMULATOR_FINGERPRINT`):
//! a 64-bit FNV-1a hash over the sources a walk depends on (this crate's `src`, the estimator
//! core's `src`), the workspace's `Cargo.lock` (rapier's and nalgebra's versions) and the
//! target triple. A stored walk of another build is then stale, never served.

use std::path::{Path, PathBuf};

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(rd) = std::fs::read_dir(dir) else {
        return;
    };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn main() {
    let here = PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let roots = [
        here.join("src"),
        here.join("../core/src"),
        here.join("../Cargo.lock"),
    ];
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut feed = |bytes: &[u8]| {
        for &b in bytes {
            h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    };
    for root in &roots {
        println!("cargo:rerun-if-changed={}", root.display());
        let mut list = Vec::new();
        if root.is_dir() {
            files(root, &mut list);
        } else {
            list.push(root.clone());
        }
        list.sort();
        for p in list {
            let rel = p.strip_prefix(&here).unwrap_or(&p);
            feed(rel.to_string_lossy().as_bytes());
            feed(&std::fs::read(&p).unwrap_or_default());
        }
    }
    feed(std::env::var("TARGET").unwrap_or_default().as_bytes());
    println!("cargo:rustc-env=ZUPT_SIM_FINGERPRINT={h:016x}");
}
