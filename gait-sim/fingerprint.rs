//! A build fingerprint over source trees: a 64-bit FNV-1a hash of every file's path (relative
//! to the package) and bytes, in sorted order. Shared by the build scripts of `zupt-gait-sim`
//! (the walk library's `SIMULATOR_FINGERPRINT`) and `zupt` (the Monte Carlo's
//! `BUILD_FINGERPRINT`) through `#[path]`; each tells cargo to rerun on a change of its roots.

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

/// The FNV-1a hash over `roots` (directories or files, relative to the package directory
/// `here`), then `extra`; prints `cargo:rerun-if-changed` for each root.
pub fn fingerprint(here: &Path, roots: &[&str], extra: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut feed = |bytes: &[u8]| {
        for &b in bytes {
            h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    };
    for root in roots {
        let root = here.join(root);
        println!("cargo:rerun-if-changed={}", root.display());
        let mut list = Vec::new();
        if root.is_dir() {
            files(&root, &mut list);
        } else {
            list.push(root.clone());
        }
        list.sort();
        for p in list {
            let rel = p.strip_prefix(here).unwrap_or(&p);
            feed(rel.to_string_lossy().as_bytes());
            feed(&std::fs::read(&p).unwrap_or_default());
        }
    }
    feed(extra);
    h
}
