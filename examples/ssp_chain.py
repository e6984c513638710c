"""Run target/fmu/ZuptChain.ssp (GaitSim's IMU samples into ZuptEstimator) in fmpy, libcosim
and Ecos, and print where each puts the foot at the end against `zupt run` on the same walk.

    cargo xtask fmu && cargo build --release
    .venv/bin/python examples/ssp_chain.py

The hosts copy the connections after the components have stepped, so the estimator sees
[0, u0, u1, ...]: one sample late, with a first sample of zero. libcosim applies the SSP's
parameter bindings (resources/*.ssv: variant 4, the simulator's gravity) itself; Ecos applies
them by their set's name, `ZuptChain`, given to init(); fmpy's simulate_ssp does not read them,
so this script passes them to it.
"""
import json
import os
import pathlib
import subprocess
import tempfile
import zipfile

ROOT = pathlib.Path(__file__).resolve().parents[1]
SSP = ROOT / "target" / "fmu" / "ZuptChain.ssp"
ZUPT = ROOT / "target" / "release" / "zupt"
TS, STOP = 0.004, 14.9


def fmpy_run():
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssv

    d = tempfile.mkdtemp()
    zipfile.ZipFile(SSP).extractall(d)
    ps = ParameterSet()
    for comp in ["GaitSim", "ZuptEstimator"]:
        for p in read_ssv(os.path.join(d, "resources", comp + ".ssv")).parameters:
            ps.parameters.append(Parameter(name=comp + "." + p.name, type=p.type, value=p.value))
    return simulate_ssp(str(SSP), stop_time=STOP, step_size=TS, parameter_set=ps)


def libcosim_run():
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.ERROR)
    ex = CosimExecution.from_ssp_file(ssp_path=str(SSP), step_size=int(round(TS * 1e9)))
    idx = [s.index for s in ex.slave_infos() if s.name.decode() == "ZuptEstimator"][0]
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    ex.simulate_until(target_time=int(round(STOP * 1e9)))
    vr = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    pos = obs.last_real_values(slave_index=idx, variable_references=[vr["pos_n"], vr["pos_e"], vr["pos_d"]])
    n, variant = obs.last_integer_values(slave_index=idx, variable_references=[vr["samples"], vr["variant"]])
    return pos, n, variant


def ecos_run():
    from ecospy import EcosSimulation

    with EcosSimulation(ssp_path=str(SSP), step_size=TS) as sim:
        sim.init(parameter_set="ZuptChain")
        sim.step_until(STOP)
        pos = [sim.get_real(f"ZuptEstimator::pos_{c}") for c in "ned"]
        n, variant = (sim.get_integer(f"ZuptEstimator::{v}") for v in ["samples", "variant"])
        sim.terminate()
    return pos, n, variant


def zupt_reference():
    d = tempfile.mkdtemp()
    sim = os.path.join(d, "sim")
    subprocess.run([str(ZUPT), "simulate", "--scenario", "straight", "--rate", "250", "--out", sim],
                   check=True, capture_output=True)
    out = subprocess.run([str(ZUPT), "run", "--input", sim, "--variant", "4", "--summary-json"],
                         check=True, capture_output=True, text=True).stdout
    return json.loads(out)["end_position_ned_m"]


if __name__ == "__main__":
    ref = zupt_reference()
    r = fmpy_run()[-1]
    print("zupt run  ", ref)
    print("fmpy      ", [r["ZuptEstimator.pos_n"], r["ZuptEstimator.pos_e"], r["ZuptEstimator.pos_d"]])
    pos, n, variant = libcosim_run()
    print("libcosim  ", pos, f"({n} samples, variant {variant})")
    pos, n, variant = ecos_run()
    print("Ecos      ", pos, f"({n} samples, variant {variant})")
