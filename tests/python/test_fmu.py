"""The FMU in two external hosts: fmpy (validation and simulation) and libcosimpy (libcosim).

Each host runs the FMU on the OpenShoe walk; the trajectory must equal `zupt run` on the same
file (bit for bit in fmpy, to 1e-9 m in libcosim). The FMU's outputs lag its inputs (detector look-ahead, alignment): output
`samples` = n means the outputs are those of `zupt run`'s n-th row.
"""
import pathlib

import numpy as np
import pytest
from conftest import TS, zupt_run


def test_fmu_binary_loads_on_glibc_2_28(fmu_path, tmp_path):
    """The packed Linux binary needs no glibc symbol newer than 2.28 (RHEL 8, Ubuntu 20.04,
    Debian 11): `cargo xtask fmu` links it with cargo-zigbuild (pinned in requirements.txt)."""
    import re
    import subprocess
    import zipfile

    so = tmp_path / "ZuptEstimator.so"
    so.write_bytes(zipfile.ZipFile(fmu_path).read("binaries/linux64/ZuptEstimator.so"))
    syms = subprocess.run(["objdump", "-T", str(so)], check=True, capture_output=True, text=True).stdout
    versions = {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+)", syms)}
    assert versions and max(versions) <= (2, 28), sorted(versions)[-3:]


def test_validate_fmu_reports_no_problems(fmu_path):
    from fmpy.validation import validate_fmu

    assert validate_fmu(fmu_path) == []


def input_array(samples):
    names = ["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"]
    dt = np.dtype([("time", np.float64)] + [(n, np.float64) for n in names])
    sig = np.zeros(len(samples), dtype=dt)
    sig["time"] = np.arange(len(samples)) * TS
    for i, n in enumerate(names):
        sig[n] = samples[:, i]
    return sig


# The FMU's parameters that give `zupt run`'s default estimate (README, "Co-simulation").
CLI_DEFAULT = {"zupt_lever_arm": 0.1, "process_noise_acc": 1.5, "process_noise_acc_vertical": 0.5,
               "force_attitude": 1}


@pytest.mark.parametrize("variant", [1, 4, None])
def test_fmpy_simulate_equals_zupt_run(fmu_path, openshoe, tmp_path, variant):
    """The FMU in fmpy gives `zupt run --variant N`'s track bit for bit, and with the four
    parameters of `CLI_DEFAULT` (variant None) `zupt run`'s default estimate's."""
    from fmpy import simulate_fmu

    n = len(openshoe)
    res = simulate_fmu(
        fmu_path,
        fmi_type="CoSimulation",
        start_time=0.0,
        stop_time=n * TS,
        output_interval=TS,
        input=input_array(openshoe),
        start_values={"variant": variant} if variant is not None else CLI_DEFAULT,
        output=["pos_n", "pos_e", "pos_d", "samples"],
    )
    ref = zupt_run(variant, tmp_path)
    k = res["samples"].astype(int)
    have = k > 0
    assert have.sum() > n - 30
    got = np.stack([res["pos_n"], res["pos_e"], res["pos_d"]], axis=1)[have]
    want = ref[k[have] - 1]
    # bit for bit: the same code, and the CLI's shortest round-trip numbers read back exactly
    assert np.array_equal(got, want), np.max(np.abs(got - want))
    # the whole walk came through: ~42 s and tens of metres
    assert np.max(np.abs(want[:, 0])) > 3.0


def test_libcosimpy_equals_zupt_run(fmu_path, openshoe, tmp_path):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    ex = CosimExecution.from_step_size(step_size=int(round(TS * 1e9)))
    slave = CosimLocalSlave(fmu_path=fmu_path, instance_name="zupt")
    idx = ex.add_local_slave(local_slave=slave)
    assert idx >= 0
    manip = CosimManipulator.create_override()
    assert ex.add_manipulator(manipulator=manip)
    obs = CosimObserver.create_last_value()
    assert ex.add_observer(observer=obs)
    vars_ = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    inp = [vars_[n] for n in ["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"]]
    outp = [vars_[n] for n in ["pos_n", "pos_e", "pos_d"]]
    ex.integer_initial_value(idx, vars_["variant"], 4)
    ref = zupt_run(4, tmp_path)
    n_checked = 0
    for k in range(2000):
        assert manip.slave_real_values(idx, inp, [float(v) for v in openshoe[k]])
        assert ex.step()
        m = obs.last_integer_values(idx, [vars_["samples"]])[0]
        if m > 0:
            got = np.array(obs.last_real_values(idx, outp))
            assert np.max(np.abs(got - ref[m - 1])) <= 1e-9, (k, m)
            n_checked += 1
    assert n_checked > 1900


CONTINUE = r'''
import json, sys
import numpy as np
from fmpy import read_model_description, extract
from fmpy.fmi2 import FMU2Slave
sys.path.insert(0, sys.argv[3])
from conftest import read_openshoe, TS
fmu, blob = sys.argv[1], bytes.fromhex(open(sys.argv[2]).read())
md = read_model_description(fmu)
d = extract(fmu)
s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier="ZuptEstimator", instanceName="other")
s.instantiate()
st = s.deSerializeFMUstate(blob)
s.setFMUstate(st)
u = read_openshoe()
vr = {v.name: v.valueReference for v in md.modelVariables}
out = []
for k in range(1000, 1500):
    s.setReal([vr[n] for n in ["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"]], list(u[k]))
    s.doStep(k * TS, TS)
    out.append([x.hex() for x in s.getReal([vr["pos_n"], vr["pos_e"], vr["pos_d"], vr["yaw"]])])
print(json.dumps(out))
'''


def test_serialized_state_continues_identically_in_another_process(fmu_path, openshoe, tmp_path):
    import json
    import pathlib
    import subprocess
    import sys

    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(fmu_path)
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu_path), modelIdentifier="ZuptEstimator", instanceName="one")
    vr = {v.name: v.valueReference for v in md.modelVariables}
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setInteger([vr["variant"]], [5])
    s.exitInitializationMode()
    ins = [vr[n] for n in ["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"]]
    for k in range(1000):
        s.setReal(ins, list(openshoe[k]))
        s.doStep(k * TS, TS)
    blob = s.serializeFMUstate(s.getFMUstate())
    here = []
    for k in range(1000, 1500):
        s.setReal(ins, list(openshoe[k]))
        s.doStep(k * TS, TS)
        here.append([x.hex() for x in s.getReal([vr["pos_n"], vr["pos_e"], vr["pos_d"], vr["yaw"]])])
    f = tmp_path / "state.hex"
    f.write_text(bytes(blob).hex())
    there = subprocess.run([sys.executable, "-c", CONTINUE, fmu_path, str(f), str(pathlib.Path(__file__).parent)], check=True, capture_output=True, text=True).stdout
    assert json.loads(there) == here
    assert float.fromhex(here[-1][0]) != 0.0


def test_fmpy_stops_at_a_nan_input_instead_of_retrying_for_ever(fmu_path, openshoe):
    """A NaN sample is discarded with fmi2Terminated true: fmpy ends the simulation at the last
    successful time instead of retrying the same step for ever (a hang before)."""
    import signal

    from fmpy import simulate_fmu

    samples = openshoe[:400].copy()
    samples[100, 4] = np.nan
    signal.alarm(120)  # a hang fails the test instead of blocking CI
    try:
        res = simulate_fmu(
            fmu_path,
            fmi_type="CoSimulation",
            start_time=0.0,
            stop_time=400 * TS,
            output_interval=TS,
            input=input_array(samples),
            output=["pos_n", "samples"],
        )
    finally:
        signal.alarm(0)
    t_end = res["time"][-1]
    assert abs(t_end - 100 * TS) < 1.5 * TS, t_end


GAITSIM = str(pathlib.Path(__file__).resolve().parents[2] / "target" / "fmu" / "GaitSim.fmu")


def test_gaitsim_validates_and_equals_zupt_simulate(tmp_path):
    """GaitSim.fmu passes fmpy's checker, and fmpy's run of it at its defaults gives the samples
    of `zupt simulate --scenario straight --rate 250` bit for bit, with the same stance truth."""
    from fmpy.validation import validate_fmu

    from conftest import gaitsim_equals_zupt_simulate

    assert validate_fmu(GAITSIM) == []
    gaitsim_equals_zupt_simulate(GAITSIM, tmp_path)


def test_gaitsim_stairs_equals_zupt_simulate(tmp_path):
    """GaitSim's scenario 5 is `zupt simulate --scenario stairs`, bit for bit."""
    from conftest import gaitsim_equals_zupt_simulate

    gaitsim_equals_zupt_simulate(GAITSIM, tmp_path, "stairs", 5)


def test_gaitsim_corridor_equals_zupt_simulate(tmp_path):
    """GaitSim's scenario 6 is `zupt simulate --scenario corridor` (out, a U-turn on the spot,
    back), bit for bit."""
    from conftest import gaitsim_equals_zupt_simulate

    gaitsim_equals_zupt_simulate(GAITSIM, tmp_path, "corridor", 6)


def test_ssp_chain_runs_in_fmpy_and_libcosim():
    """ZuptChain.ssp runs in fmpy and libcosim (examples/ssp_chain.py); libcosim applies the
    parameter sets itself (variant 4). Neither hands the estimator GaitSim's first sample (fmpy:
    a zero in its place), so the end position is within 5 cm of `zupt run` on the same walk,
    not equal to it (about 1 cm off)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location(
        "ssp_chain", pathlib.Path(__file__).resolve().parents[2] / "examples" / "ssp_chain.py")
    chain = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(chain)
    ref = np.array(chain.zupt_reference())
    res = chain.fmpy_run()
    # the connection carries GaitSim's sample into the estimator's input
    assert np.array_equal(res["ZuptEstimator.acc_z"], res["GaitSim.acc_z"])
    r = res[-1]
    got = np.array([r["ZuptEstimator.pos_n"], r["ZuptEstimator.pos_e"], r["ZuptEstimator.pos_d"]])
    assert np.linalg.norm(got[:2] - ref[:2]) < 0.05, (got, ref)
    pos, n, variant = chain.libcosim_run()
    assert variant == 4 and n > 3700, (variant, n)
    assert np.linalg.norm(np.array(pos[:2]) - ref[:2]) < 0.05, (pos, ref)
