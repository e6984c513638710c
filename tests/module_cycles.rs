//! The modules of `src/` and of `fmu/src/` import each other without cycles: each top-level
//! module's code (its comments and test modules aside) names `crate::m` or `super::m` only for
//! modules that do not name it back, directly or through others. A cycle makes two modules one
//! unit that cannot be understood or changed apart.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The top-level module a file belongs to (`engine` for `engine/mod.rs` and `engine/x.rs`).
fn top_module(root: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(root).unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy();
    first.trim_end_matches(".rs").to_string()
}

/// Module → the other top-level modules its code names.
fn graph(root: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rust_files(root, &mut files);
    let modules: BTreeSet<String> = files.iter().map(|f| top_module(root, f)).collect();
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let m = top_module(root, f);
        if m == "lib" || m == "main" || f.file_name().is_some_and(|n| n == "tests.rs") {
            continue;
        }
        let text = std::fs::read_to_string(f).unwrap();
        let code = text.split("#[cfg(test)]").next().unwrap_or_default();
        for line in code.lines().filter(|l| !l.trim_start().starts_with("//")) {
            for prefix in ["crate::", "super::"] {
                for (k, _) in line.match_indices(prefix) {
                    let name: String = line[k + prefix.len()..]
                        .chars()
                        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                        .collect();
                    if name != m && modules.contains(&name) {
                        g.entry(m.clone()).or_default().insert(name);
                    }
                }
            }
        }
    }
    g
}

/// A cycle through `start`, if there is one.
fn cycle_from(g: &BTreeMap<String, BTreeSet<String>>, start: &str) -> Option<Vec<String>> {
    let mut stack = vec![(start.to_string(), vec![start.to_string()])];
    let mut seen = BTreeSet::new();
    while let Some((m, path)) = stack.pop() {
        for d in g.get(&m).into_iter().flatten() {
            if d == start {
                return Some(path.clone());
            }
            if seen.insert(d.clone()) {
                let mut p = path.clone();
                p.push(d.clone());
                stack.push((d.clone(), p));
            }
        }
    }
    None
}

fn assert_acyclic(dir: &str) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join(dir);
    let g = graph(&root);
    assert!(g.len() > 5, "{dir}: too few modules read ({g:?})");
    for m in g.keys() {
        if let Some(c) = cycle_from(&g, m) {
            panic!(
                "{dir}: modules import each other in a circle: {} → {m}",
                c.join(" → ")
            );
        }
    }
}

/// `src/` (the `zupt` library behind the CLI and the Python package) has no module cycles.
#[test]
fn the_library_modules_have_no_cycles() {
    assert_acyclic("src");
}

/// `fmu/src/` (the FMUs) has no module cycles.
#[test]
fn the_fmu_modules_have_no_cycles() {
    assert_acyclic("fmu/src");
}
