"""Run the ZuptEstimator FMU in fmpy on the OpenShoe walk and plot its ground track.

    cargo xtask fmu
    .venv/bin/python examples/fmpy_openshoe.py --out docs/fmpy_openshoe.png

Refuses to overwrite an existing picture unless given --force.
"""
import argparse
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from fmpy import simulate_fmu  # noqa: E402

ROOT = pathlib.Path(__file__).resolve().parents[1]
DATA = ROOT.parent / "shared" / "data" / "openshoe-100521-44" / "data_inert.txt"
TS = 0.004  # OpenShoe's sample period, s
G0 = 9.80665  # the file's accelerometer unit (g), m/s^2


def read_openshoe(path):
    rows = [[float(v) for v in line.split()[1:7]] for line in path.read_text().splitlines() if line.split()[:1] and line.split()[0].startswith("0x")]
    a = np.array(rows)
    a[:, :3] *= G0
    return a


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--fmu", default=str(ROOT / "target" / "fmu" / "ZuptEstimator.fmu"))
    ap.add_argument("--variants", default="1,4", help="comma-separated variants to run (1-7)")
    ap.add_argument("--out", default="fmpy_openshoe.png")
    ap.add_argument("--force", action="store_true")
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    if out.exists() and not a.force:
        sys.exit(f"{out}: exists; pass --force to overwrite it")
    u = read_openshoe(DATA)
    names = ["acc_x", "acc_y", "acc_z", "gyro_x", "gyro_y", "gyro_z"]
    sig = np.zeros(len(u), dtype=[("time", "f8")] + [(n, "f8") for n in names])
    sig["time"] = np.arange(len(u)) * TS
    for i, n in enumerate(names):
        sig[n] = u[:, i]
    fig, ax = plt.subplots(figsize=(8, 4.8))
    for v in [int(x) for x in a.variants.split(",")]:
        r = simulate_fmu(a.fmu, fmi_type="CoSimulation", stop_time=len(u) * TS, output_interval=TS, input=sig, start_values={"variant": v}, output=["pos_n", "pos_e", "pos_d"])
        ax.plot(r["pos_e"], r["pos_n"], label=f"variant {v}: end {np.hypot(r['pos_n'][-1], r['pos_e'][-1]):.3f} m from start")
        print(f"variant {v}: end point N {r['pos_n'][-1]:.4f} m, E {r['pos_e'][-1]:.4f} m, D {r['pos_d'][-1]:.4f} m")
    ax.plot([0], [0], "ko", label="start = end (truth)")
    ax.set_xlabel("east (m)")
    ax.set_ylabel("north (m)")
    ax.set_aspect("equal")
    ax.grid(True)
    ax.legend(loc="best", fontsize=8)
    ax.set_title("OpenShoe walk through the ZuptEstimator FMU in fmpy")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print(out)


if __name__ == "__main__":
    main()
