"""The FMI 3.0 builds (`target/fmu/fmi3/`) in fmpy: they validate, and they give what the FMI 2.0
builds and the CLI give, bit for bit."""
import pathlib
import signal
import zipfile

import numpy as np
from conftest import TS, gaitsim_equals_zupt_simulate, zupt_run
from test_fmu import input_array

FMU_DIR = pathlib.Path(__file__).resolve().parents[2] / "target" / "fmu"
EST3 = str(FMU_DIR / "fmi3" / "ZuptEstimator.fmu")
GAIT3 = str(FMU_DIR / "fmi3" / "GaitSim.fmu")


def test_fmi3_fmus_validate_and_carry_the_fmi2_binary():
    """fmpy's checker finds no problem, the model descriptions say FMI 3.0, and the binary under
    binaries/x86_64-linux is the FMI 2.0 FMU's (one library exports both APIs; the glibc bound
    is tested on it in test_fmu.py)."""
    from fmpy import read_model_description
    from fmpy.validation import validate_fmu

    for fmu, ident in [(EST3, "ZuptEstimator"), (GAIT3, "GaitSim")]:
        assert validate_fmu(fmu) == [], fmu
        md = read_model_description(fmu)
        assert md.fmiVersion == "3.0" and md.coSimulation.modelIdentifier == ident
        b3 = zipfile.ZipFile(fmu).read(f"binaries/x86_64-linux/{ident}.so")
        b2 = zipfile.ZipFile(FMU_DIR / f"{ident}.fmu").read(f"binaries/linux64/{ident}.so")
        assert b3 == b2


def test_fmi3_estimator_equals_zupt_run(openshoe, tmp_path):
    from fmpy import simulate_fmu

    n = len(openshoe)
    res = simulate_fmu(EST3, fmi_type="CoSimulation", start_time=0.0, stop_time=n * TS, output_interval=TS,
                       input=input_array(openshoe), start_values={"variant": 4, "detector": 5},
                       output=["pos_n", "pos_e", "pos_d", "samples"])
    ref = zupt_run(4, tmp_path)
    k = res["samples"].astype(int)
    have = k > 0
    assert have.sum() > n - 30
    got = np.stack([res["pos_n"], res["pos_e"], res["pos_d"]], axis=1)[have]
    assert np.array_equal(got, ref[k[have] - 1])


def test_fmi3_gaitsim_equals_zupt_simulate(tmp_path):
    gaitsim_equals_zupt_simulate(GAIT3, tmp_path)


def test_fmi3_nan_input_ends_the_simulation(openshoe):
    """A NaN sample is discarded (fmi3Discard, terminateSimulation true, lastSuccessfulTime at
    the sample): fmpy's FMI 3.0 loop raises on the discard at once instead of retrying the step
    (its FMI 2.0 loop stops at the last successful time instead, test_fmu.py)."""
    import pytest
    from fmpy import simulate_fmu
    from fmpy.fmi1 import FMICallException

    samples = openshoe[:400].copy()
    samples[100, 1] = np.nan
    logged = []
    signal.alarm(120)  # a hang fails the test instead of blocking CI
    try:
        with pytest.raises(FMICallException) as e:
            simulate_fmu(EST3, fmi_type="CoSimulation", start_time=0.0, stop_time=400 * TS, output_interval=TS,
                         input=input_array(samples), output=["pos_n", "samples"],
                         logger=lambda *a: logged.append(a[-1]))
    finally:
        signal.alarm(0)
    assert e.value.function == "fmi3DoStep" and e.value.status == 2
    msg = [m.decode() if isinstance(m, bytes) else str(m) for m in logged]
    assert any("t = 0.4" in m and "terminateSimulation" in m for m in msg), msg
