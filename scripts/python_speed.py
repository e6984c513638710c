#!/usr/bin/env python3
"""The Python package's speed: `zupt.run` on a recording held in memory (a DataFrame in
gaitmap's sensor-frame names) and on its file, against gaitmap's `RtsKalman.estimate()` on the
same DataFrame. Needs the wheel and gaitmap==2.6.0 in one venv.

    python scripts/python_speed.py [REPEATS=20]   # the OpenShoe walk repeated: 244,780 samples

The Rust side of the same work (the engine with the trajectory kept in memory):
`cargo run --release --example engine_in_memory -- FILE`.
"""
import pathlib
import sys
import tempfile
import time

import numpy as np
import pandas as pd

import zupt

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from peers import gaitmap_track, openshoe  # noqa: E402

repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 20
_, acc, gyr = openshoe(HERE / "../../shared/data/openshoe-100521-44/data_inert.txt")
acc, gyr = np.tile(acc, (repeats, 1)), np.tile(gyr, (repeats, 1))
n = len(acc)
df = pd.DataFrame(np.c_[acc, np.rad2deg(gyr)],
                  columns=["acc_x", "acc_y", "acc_z", "gyr_x", "gyr_y", "gyr_z"])
path = pathlib.Path(tempfile.mkdtemp()) / "walk.csv"
with open(path, "w") as f:
    f.write("t_s,ax,ay,az,gx,gy,gz\n")
    for k in range(n):
        a, w = acc[k].tolist(), gyr[k].tolist()
        f.write(f"{k / 250.0!r},{a[0]!r},{a[1]!r},{a[2]!r},{w[0]!r},{w[1]!r},{w[2]!r}\n")


def best(f, times=3):
    b = float("inf")
    for _ in range(times):
        t = time.perf_counter()
        f()
        b = min(b, time.perf_counter() - t)
    return b


t_df = best(lambda: zupt.run(df, rate_hz=250.0))
t_file = best(lambda: zupt.run(path))
gaitmap_track(acc[:2500], gyr[:2500], 250.0, False)  # numba compiles on the first call
t0 = time.perf_counter()
gaitmap_track(acc, gyr, 250.0, False)
t_gm = time.perf_counter() - t0
print(f"{n} samples; file {path}")
print(f"zupt.run(DataFrame): {t_df:.3f} s; zupt.run(file): {t_file:.3f} s; "
      f"gaitmap RtsKalman.estimate(DataFrame): {t_gm:.3f} s; gaitmap / zupt = {t_gm / t_df:.1f}")
