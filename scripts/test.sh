#!/usr/bin/env bash
# Every test of the workspace, with all set-up: a Python venv with pinned fmpy, libcosimpy,
# maturin and pytest, the release build (the `zupt` binary and the FMU, which the host tests load), the
# Python package `zupt` (its wheel), the Rust tests, and the Python tests. Run from anywhere: `bash scripts/test.sh`.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt
cargo build --release --workspace --bins
cargo xtask fmu
# The Python package (abi3 wheel, PyO3 + maturin) into the test venv.
rm -rf target/wheels python/zupt/fmu
mkdir -p python/zupt/fmu/fmi3
cp target/fmu/*.fmu python/zupt/fmu/
cp target/fmu/fmi3/*.fmu python/zupt/fmu/fmi3/
.venv/bin/maturin build --quiet --release -m python/Cargo.toml -o target/wheels
.venv/bin/python -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps target/wheels/zupt-*.whl
cargo test --workspace
.venv/bin/python -m pytest -q tests/python
