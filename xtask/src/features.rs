//! The members built alone share the workspace's dependency builds: a test that
//! `workspace-hack/` still turns on every feature some member turns on in a shared dependency.
//!
//! Cargo compiles a dependency once per feature set. `cargo build --release --workspace` (the
//! CLI, `scripts/test.sh`) resolves the union over every member; `cargo run --release` (the
//! README's first command), maturin (the wheel) and `cargo xtask` build one member and resolve
//! only its own graph. Where the two differ, nalgebra, rapier and the estimator are compiled
//! again, minutes on two cores. A new dependency or feature in one member makes them differ
//! without a word; this test says which crate and which features to add to the hack.

#[cfg(test)]
mod tests {
    use std::collections::{BTreeMap, BTreeSet};
    use std::process::Command;

    /// `name version` → its feature sets (one for the target, one for the host where the two
    /// resolve apart), for every normal and build dependency of the selection.
    fn features(selection: &[&str]) -> BTreeMap<String, BTreeSet<String>> {
        let root = crate::root();
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let out = Command::new(cargo)
            .args([
                "tree",
                "--offline",
                "-e",
                "normal,build",
                "--prefix",
                "none",
            ])
            .args(["-f", "{p}|{f}"])
            .args(selection)
            .current_dir(&root)
            .output()
            .expect("cargo tree");
        assert!(
            out.status.success(),
            "cargo tree {selection:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut map: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        let text = String::from_utf8(out.stdout).expect("UTF-8");
        for (p, f) in text.lines().filter_map(|l| l.split_once('|')) {
            // Path dependencies are the members themselves.
            if p.contains('(') {
                continue;
            }
            let f = f.trim_end_matches(" (*)").trim_end_matches(" (proc-macro)");
            map.entry(p.trim().to_string())
                .or_default()
                .insert(f.to_string());
        }
        map
    }

    /// Each member built alone sees every shared dependency with the workspace's features.
    #[test]
    fn members_built_alone_resolve_the_workspace_features() {
        let all = features(&["--workspace"]);
        let mut differ = Vec::new();
        for member in ["zupt", "zupt-py", "xtask"] {
            for (krate, f) in features(&["-p", member]) {
                match all.get(&krate) {
                    Some(w) if *w != f => {
                        differ.push(format!("{member}: {krate} has {f:?}, the workspace {w:?}"))
                    }
                    _ => {}
                }
            }
        }
        assert!(
            differ.is_empty(),
            "add the workspace's features to workspace-hack/Cargo.toml (a build dependency for a proc macro's):\n{}",
            differ.join("\n")
        );
    }
}
