"""GaitSim.fmu stepped through a whole walk of N strides in fmpy, nothing recorded: the
samples, the simulated and wall time. Run under `/usr/bin/time -v` for the peak memory:

    /usr/bin/time -v .venv/bin/python examples/gaitsim_memory.py 500
"""
import pathlib
import sys
import time

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

FMU = pathlib.Path(__file__).resolve().parents[1] / "target" / "fmu" / "GaitSim.fmu"


def main(strides):
    md = read_model_description(str(FMU))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    ts = float(md.defaultExperiment.stepSize)
    s = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(FMU)), modelIdentifier="GaitSim", instanceName="g")
    s.instantiate()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setInteger([vr["strides"]], [strides])
    s.exitInitializationMode()
    t0, k = time.time(), 0
    try:
        while True:
            s.doStep(k * ts, ts)
            k += 1
    except FMICallException:  # the end of the walk: Discard, terminate
        pass
    wall = time.time() - t0
    print(f"{strides} strides: {k + 1} samples, {k * ts:.1f} s simulated in {wall:.1f} s wall "
          f"({k * ts / wall:.1f}x real time)")
    s.terminate()
    s.freeInstance()


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 10)
