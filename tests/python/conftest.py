"""Shared fixtures: paths to the built FMU, the `zupt` binary and the OpenShoe walk."""
import csv
import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
FMU = ROOT / "target" / "fmu" / "ZuptEstimator.fmu"
ZUPT = ROOT / "target" / "release" / "zupt"
OPENSHOE = ROOT.parent / "shared" / "data" / "openshoe-100521-44" / "data_inert.txt"
G0 = 9.80665  # OpenShoe's accelerometer unit, m/s^2 per g
TS = 0.004


def read_openshoe():
    """Samples of the OpenShoe walk as (N, 6) SI array: acc (m/s^2), gyro (rad/s)."""
    rows = []
    for line in OPENSHOE.read_text().splitlines():
        t = line.split()
        if t and t[0].startswith("0x"):
            rows.append([float(v) for v in t[1:7]])
    a = np.array(rows)
    a[:, :3] *= G0
    return a


@pytest.fixture(scope="session", autouse=True)
def _scratch_in_pytest_basetemp(tmp_path_factory):
    """The hosts' own scratch files (fmpy's, libcosim's and Ecos's unpacked FMUs and SSPs, the
    doctests' directories) go under pytest's base directory, which keeps the last three runs,
    instead of piling up in the system's temporary directory."""
    import tempfile

    scratch = tmp_path_factory.mktemp("scratch")
    old_dir, old_env = tempfile.tempdir, os.environ.get("TMPDIR")
    tempfile.tempdir = str(scratch)
    os.environ["TMPDIR"] = str(scratch)
    yield
    tempfile.tempdir = old_dir
    if old_env is None:
        os.environ.pop("TMPDIR", None)
    else:
        os.environ["TMPDIR"] = old_env


@pytest.fixture(scope="session")
def fmu_path():
    assert FMU.exists(), f"{FMU} missing: run `cargo xtask fmu` first"
    return str(FMU)


@pytest.fixture(scope="session")
def openshoe():
    return read_openshoe()


def zupt_run(variant, tmp):
    """`zupt run` on the OpenShoe walk (`--variant variant`, or its default estimate for
    `None`): rows of (pos_n, pos_e, pos_d) per processed sample."""
    out = pathlib.Path(tmp) / f"traj{variant}.csv"
    which = [] if variant is None else ["--variant", str(variant)]
    subprocess.run([str(ZUPT), "run", "--input", str(OPENSHOE)] + which + ["--output", str(out), "--force"], check=True)
    with open(out) as f:
        r = list(csv.DictReader(f))
    return np.array([[float(x["pos_n_m"]), float(x["pos_e_m"]), float(x["pos_d_m"])] for x in r])


IMU_NAMES = ["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"]


def gaitsim_equals_zupt_simulate(fmu, tmp, scenario="straight", number=1):
    """Run `fmu` (a GaitSim build) in fmpy at its defaults but `scenario` (its `number`) and
    `zupt simulate --scenario NAME --rate 250`; assert the samples are the same bits and the
    stance truth the same."""
    from fmpy import simulate_fmu

    out = pathlib.Path(tmp) / "sim"
    subprocess.run([str(ZUPT), "simulate", "--scenario", scenario, "--rate", "250", "--out", str(out)],
                   check=True, capture_output=True)
    imu = np.genfromtxt(out / "imu.csv", delimiter=",", names=True)
    n = len(imu)
    res = simulate_fmu(str(fmu), fmi_type="CoSimulation", start_time=0.0, stop_time=(n - 1) * TS,
                       output_interval=TS, output=IMU_NAMES + ["true_stance"],
                       start_values={} if number == 1 else {"scenario": number})
    assert len(res) == n
    got = np.stack([res[k] for k in IMU_NAMES], axis=1)
    want = np.stack([imu[k] for k in ["ax", "ay", "az", "gx", "gy", "gz"]], axis=1)
    assert np.array_equal(got, want), np.max(np.abs(got - want))
    assert np.array_equal(res["true_stance"], imu["stance"].astype(bool))
