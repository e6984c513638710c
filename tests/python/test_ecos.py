"""The FMUs in a third host, Ecos (ecospy, pinned in requirements.txt; its library needs
Debian's libtbb12).

The estimator, in both FMI versions, steps through the OpenShoe walk and must equal `zupt run`
bit for bit; GaitSim must equal `zupt simulate`; and ZuptChain.ssp, with its parameter set
applied by name, must put the foot where libcosim puts it, bit for bit.
"""
import os
import pathlib

import numpy as np
import pytest
from conftest import FMU, IMU_NAMES, ROOT, TS, ZUPT, zupt_run

FMU3 = ROOT / "target" / "fmu" / "fmi3" / "ZuptEstimator.fmu"
GAITSIM = ROOT / "target" / "fmu" / "GaitSim.fmu"
GAITSIM3 = ROOT / "target" / "fmu" / "fmi3" / "GaitSim.fmu"


def ecospy():
    """The ecospy module; without its shared library's dependencies a skip that names the fix
    (a failure under CI's ZUPT_REQUIRE_ALL_HOSTS=1)."""
    try:
        import ecospy as e
    except OSError as err:
        msg = f"Ecos cannot load ({err}): install Debian's libtbb12"
        if os.environ.get("ZUPT_REQUIRE_ALL_HOSTS"):
            pytest.fail(msg)
        pytest.skip(msg)
    return e


@pytest.mark.parametrize("fmu", [FMU, FMU3], ids=["fmi2", "fmi3"])
def test_ecos_estimator_equals_zupt_run(fmu, openshoe, tmp_path):
    e = ecospy()
    ss = e.EcosSimulationStructure()
    ss.add_model("zupt", str(fmu))
    ss.add_parameter_set("init", {"zupt::variant": 4})
    ref = zupt_run(4, tmp_path)
    got, rows = [], []
    with e.EcosSimulation(structure=ss, step_size=TS) as sim:
        sim.init(parameter_set="init")
        assert sim.get_integer("zupt::variant") == 4
        for k in range(3000):
            for i, n in enumerate(IMU_NAMES):
                sim.set_real("zupt::" + n, float(openshoe[k, i]))
            sim.step()
            m = sim.get_integer("zupt::samples")
            if m > 0:
                got.append([sim.get_real(f"zupt::pos_{c}") for c in "ned"])
                rows.append(m - 1)
        sim.terminate()
    assert len(rows) > 2900
    # bit for bit: the same code, and the CLI's shortest round-trip numbers read back exactly
    assert np.array_equal(np.array(got), ref[rows]), np.max(np.abs(np.array(got) - ref[rows]))


@pytest.mark.parametrize("fmu", [GAITSIM, GAITSIM3], ids=["fmi2", "fmi3"])
def test_ecos_gaitsim_equals_zupt_simulate(fmu, tmp_path):
    import subprocess

    e = ecospy()
    out = pathlib.Path(tmp_path) / "sim"
    subprocess.run([str(ZUPT), "simulate", "--scenario", "straight", "--rate", "250", "--out", str(out)],
                   check=True, capture_output=True)
    imu = np.genfromtxt(out / "imu.csv", delimiter=",", names=True)
    want = np.stack([imu[k] for k in ["ax", "ay", "az", "gx", "gy", "gz"]], axis=1)
    ss = e.EcosSimulationStructure()
    ss.add_model("sim", str(fmu))
    got = []
    with e.EcosSimulation(structure=ss, step_size=TS) as sim:
        sim.init()
        # the outputs after initialisation are the first sample, after step k sample k + 1
        got.append([sim.get_real("sim::" + n) for n in IMU_NAMES])
        for _ in range(len(want) - 1):
            sim.step()
            got.append([sim.get_real("sim::" + n) for n in IMU_NAMES])
        sim.terminate()
    assert np.array_equal(np.array(got), want), np.max(np.abs(np.array(got) - want))


def test_ssp_chain_in_ecos_equals_libcosim():
    """Ecos applies the SSP's parameter set by its name (`ZuptChain`, carried by both
    components' .ssv files): variant 4, as in libcosim, and the same end position bit for bit
    (both hosts hand the estimator each sample one step late)."""
    import importlib.util

    ecospy()
    spec = importlib.util.spec_from_file_location(
        "ssp_chain", pathlib.Path(__file__).resolve().parents[2] / "examples" / "ssp_chain.py")
    chain = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(chain)
    pos, n, variant = chain.ecos_run()
    assert variant == 4 and n > 3700, (variant, n)
    want, n_cosim, _ = chain.libcosim_run()
    assert n == n_cosim
    assert pos == list(want), (pos, want)
    ref = np.array(chain.zupt_reference())
    assert np.linalg.norm(np.array(pos[:2]) - ref[:2]) < 0.05, (pos, ref)
