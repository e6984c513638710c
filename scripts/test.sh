#!/usr/bin/env bash
# Every test of the workspace, with all set-up: a Python venv with pinned fmpy, libcosimpy,
# maturin and pytest, the release build (the `zupt` binary and the FMU, which the host tests load), the
# Python package `zupt` (its wheel), the Rust tests, and the Python tests. Run from anywhere: `bash scripts/test.sh`.
set -euo pipefail
cd "$(dirname "$0")/.."
# Each step's wall time, on stderr: where the time of a CI run goes.
t0=$SECONDS
took() { echo "[scripts/test.sh] $1: $((SECONDS - t0)) s" >&2; t0=$SECONDS; }
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
# The venv's packages download and unpack while the release build compiles (network and disk
# against CPU); cargo-zigbuild, which the FMU step needs, is one of them.
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r tests/python/requirements.txt &
pip_pid=$!
cargo build --release --workspace --bins
took "release build"
wait "$pip_pid"
took "test venv (what was left of it)"
cargo xtask fmu
took "FMUs (every platform)"
# The Python package (abi3 wheel, PyO3 + maturin) into the test venv.
rm -rf target/wheels python/zupt/fmu
mkdir -p python/zupt/fmu/fmi3
cp target/fmu/*.fmu python/zupt/fmu/
cp target/fmu/fmi3/*.fmu python/zupt/fmu/fmi3/
.venv/bin/maturin build --quiet --release -m python/Cargo.toml -o target/wheels
.venv/bin/python -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps target/wheels/zupt-*.whl
took "Python wheel"
cargo test --workspace
took "Rust tests (build and run)"
.venv/bin/python -m pytest -q tests/python
took "Python tests"
