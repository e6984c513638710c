#!/usr/bin/env bash
# Every test of the workspace, with all set-up: a Python venv with pinned fmpy, libcosimpy and
# pytest, the release build (the `zupt` binary and the FMU, which the host tests load), the
# Rust tests, and the Python host tests. Run from anywhere: `bash scripts/test.sh`.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt
cargo build --release --workspace --bins
cargo xtask fmu
cargo test --workspace
.venv/bin/python -m pytest -q tests/python
