#!/usr/bin/env python3
"""How high the sensor rises in the swing and what it reads at mid-swing: the simulated walk
against the PyShoe walks' Vicon truth (docs/RESULTS.md, "The simulated gait against real
walks").

    cargo build --release
    .venv/bin/python scripts/swing_shape.py target/release/zupt [--data ../shared/data] [--speed 0.8]

Per walk, the median over its swings of: the sensor's rise (its highest point in the swing
above the stance before it, that stance's 10th percentile of height, m), its largest upward speed (m/s), and |f| at mid-swing (the
mean over the middle fifth of the swing, m/s²). Real swings: between PyShoe's `zv_shoe_opt`
stance labels, the truth's height `gt_z_m` and the file's specific force; simulated swings:
`zupt simulate --scenario straight --physics single --imu ideal --speed V`, between the
truth's `contact` flags, its `pos_d_m` and `f*_m_s2`. Swings of 0.2–1.5 s only. Needs numpy.
"""
import argparse
import glob
import os
import statistics
import subprocess
import tempfile

import numpy as np


def swings(flag):
    """(stance start, swing start, swing end) sample indices of each run where `flag` is false
    between two true runs, with the start of the true run before it."""
    f = np.asarray(flag) > 0.5
    off = np.where(f[:-1] & ~f[1:])[0] + 1
    on = np.where(~f[:-1] & f[1:])[0] + 1
    return [(on[on < a][-1], a, on[on > a][0]) for a in off if (on > a).any() and (on < a).any()]


def shape(t, up, f, flag):
    """Median rise (m), upward speed (m/s) and mid-swing |f| (m/s²) over the swings."""
    v = np.gradient(up, t)
    norm = np.linalg.norm(f, axis=1)
    rise, speed, mid = [], [], []
    for s0, a, b in swings(flag):
        if not 0.2 <= t[b] - t[a] <= 1.5:
            continue
        before = np.percentile(up[s0:a], 10)
        rise.append(up[a:b].max() - before)
        speed.append(v[a:b].max())
        n = b - a
        mid.append(norm[a + 2 * n // 5 : a + 3 * n // 5 + 1].mean())
    if not rise:
        return None
    return len(rise), statistics.median(rise), statistics.median(speed), statistics.median(mid)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("zupt")
    ap.add_argument("--data", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))
    ap.add_argument("--speed", default="0.8")
    a = ap.parse_args()
    print("| walk | swings | rise (m) | upward speed (m/s) | mid-swing \\|f\\| (m/s²) |")
    print("|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "sim")
        subprocess.run(
            [a.zupt, "simulate", "--scenario", "straight", "--physics", "single", "--imu", "ideal",
             "--speed", a.speed, "--out", out],
            check=True, capture_output=True,
        )
        s = np.genfromtxt(os.path.join(out, "truth.csv"), delimiter=",", names=True)
        f = np.column_stack([s["fx_m_s2"], s["fy_m_s2"], s["fz_m_s2"]])
        r = shape(s["t_s"], -s["pos_d_m"], f, s["contact"])
        print(f"| simulated, `--speed {a.speed}` | {r[0]} | {r[1]:.3f} | {r[2]:.2f} | {r[3]:.1f} |")
    files = [os.path.join(a.data, "pyshoe-vicon", "2017-11-22-11-23-25.csv")]
    files += sorted(glob.glob(os.path.join(a.data, "pyshoe-vicon-train", "*.csv")))
    for p in files:
        d = np.genfromtxt(p, delimiter=",", names=True)
        f = np.column_stack([d["ax_mps2"], d["ay_mps2"], d["az_mps2"]])
        r = shape(d["t_s"], d["gt_z_m"], f, d["zv_shoe_opt"])
        name = os.path.basename(p)[:-4]
        if r is None:
            print(f"| {name} | 0 | – | – | – |")
        else:
            print(f"| {name} | {r[0]} | {r[1]:.3f} | {r[2]:.2f} | {r[3]:.1f} |")


if __name__ == "__main__":
    main()
