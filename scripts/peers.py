#!/usr/bin/env python3
"""zupt and gaitmap's RtsKalman side by side on the shared recordings.

    python3 -m venv /tmp/peers && /tmp/peers/bin/pip install gaitmap==2.6.0
    cargo build --release
    /tmp/peers/bin/python scripts/peers.py target/release/zupt [--data ../shared/data]

Closed loops (the OpenShoe walks: start = end): horizontal / vertical end error (m).
PyShoe trials (Vicon): 2-D ARMSE (m; PyShoe's metric: the estimate's heading aligned on the
truth's direction to the first point 0.8 m from the start) and its ratio to PyShoe's published
per-trial-optimal SHOE. Both tools are run on their defaults; gaitmap is given what it does not
do itself: a gravity-aligned initial orientation (from the first 0.5 s, at rest), m/s² and °/s.
Its `level_walking` constraint (height pulled to 0 at every ZUPT) is off for the
"gaitmap" column and on for "gaitmap level"; zupt's `--height-hold level` is the same idea.
Prints a Markdown table and, per tool, the medians. It is a check, not a target: nothing in
zupt was fitted to these files but the PyShoe training trials (docs/DESIGN.md).
"""
import argparse
import glob
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

G = 9.80665


def openshoe(path):
    """(t_s, acc m/s² (N×3), gyro rad/s (N×3)) of an OpenShoe data_inert.txt."""
    acc, gyr = [], []
    for line in open(path):
        t = line.split()
        if len(t) >= 17 and t[0].startswith("0x"):
            try:
                v = [float(x) for x in t[1:7]]
            except ValueError:
                continue
            acc.append([x * G for x in v[:3]])
            gyr.append(v[3:6])
    n = len(acc)
    return np.arange(n) / 250.0, np.array(acc), np.array(gyr)


def pyshoe(path):
    d = np.genfromtxt(path, delimiter=",", names=True)
    acc = np.c_[d["ax_mps2"], d["ay_mps2"], d["az_mps2"]]
    gyr = np.c_[d["gx_rps"], d["gy_rps"], d["gz_rps"]]
    truth = np.c_[d["gt_x_m"], d["gt_y_m"], d["gt_z_m"]]
    return d["t_s"], acc, gyr, truth


def gaitmap_track(acc, gyr, rate_hz, level):
    import pandas as pd
    from gaitmap.trajectory_reconstruction import RtsKalman
    from scipy.spatial.transform import Rotation

    n0 = int(0.5 * rate_hz)
    rest = acc[:n0].mean(axis=0)
    rot, _ = Rotation.align_vectors([[0.0, 0.0, 1.0]], [rest / np.linalg.norm(rest)])
    df = pd.DataFrame(
        np.c_[acc, np.rad2deg(gyr)],
        columns=["acc_x", "acc_y", "acc_z", "gyr_x", "gyr_y", "gyr_z"],
    )
    k = RtsKalman(initial_orientation=rot, level_walking=level)
    k.estimate(df, sampling_rate_hz=rate_hz)
    p = k.position_.to_numpy()
    p = p - p[0]
    # gaitmap's world frame is z up; as zupt's tracks here: north = x, east = −y, up = z
    # (the PyShoe truth's x, y are zupt's north and east: docs/RESULTS.md).
    return np.c_[p[:, 0], -p[:, 1], p[:, 2]]


def zupt_track(zupt, path, extra):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "track.csv")
        r = subprocess.run(
            [zupt, "run", "--input", path, "--output", out, "--summary-json"] + extra,
            capture_output=True,
            text=True,
        )
        if r.returncode != 0:
            sys.exit(f"zupt failed on {path}: {r.stderr}")
        t = np.genfromtxt(out, delimiter=",", names=True)
    p = np.c_[t["pos_n_m"], t["pos_e_m"], -t["pos_d_m"]]  # n, e, up
    return p, json.loads(r.stdout)


def end_errors(p):
    e = p[-1] - p[0]
    return float(np.hypot(e[0], e[1])), float(abs(e[2]))


def armse_2d(est, truth, align_m=0.8):
    """PyShoe's compute_error, as zupt's `armse_2d_m`: both tracks from their start, the
    estimate rotated so that its direction to the first truth point `align_m` from the start
    matches the truth's, then the mean over samples of the per-axis RMS of the error."""
    n = min(len(est), len(truth))
    est, truth = est[:n, :2] - est[0, :2], truth[:n, :2] - truth[0, :2]
    k = int(np.argmax(np.linalg.norm(truth, axis=1) >= align_m))
    a = np.arctan2(truth[k, 1], truth[k, 0]) - np.arctan2(est[k, 1], est[k, 0])
    c, s = np.cos(a), np.sin(a)
    rot = est @ np.array([[c, s], [-s, c]])
    return float(np.mean(np.sqrt(np.sum((rot - truth) ** 2, axis=1) / 2.0)))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("zupt")
    ap.add_argument("--data", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))
    a = ap.parse_args()
    D = a.data
    loops = [os.path.join(D, "openshoe-100521-44", "data_inert.txt")] + sorted(
        glob.glob(os.path.join(D, "openshoe-loops", "*.txt"))
    )
    tools = ["zupt", "zupt --height-hold level", "gaitmap", "gaitmap level"]
    rows, res = [], {t: [] for t in tools}
    print("| closed loop (OpenShoe sensor) | " + " | ".join(f"{t}: h / v (m)" for t in tools) + " |")
    print("|---" * (len(tools) + 1) + "|")
    for p in loops:
        _, acc, gyr = openshoe(p)
        tr = {
            "zupt": zupt_track(a.zupt, p, [])[0],
            "zupt --height-hold level": zupt_track(a.zupt, p, ["--height-hold", "level"])[0],
            "gaitmap": gaitmap_track(acc, gyr, 250.0, False),
            "gaitmap level": gaitmap_track(acc, gyr, 250.0, True),
        }
        cells = []
        for t in tools:
            h, v = end_errors(tr[t])
            res[t].append((h, v))
            cells.append(f"{h:.3f} / {v:.3f}")
        name = os.path.basename(os.path.dirname(p)) if p.endswith("data_inert.txt") else os.path.basename(p)
        print(f"| {name} | " + " | ".join(cells) + " |")
    print("| **median** | " + " | ".join(
        f"**{np.median([x[0] for x in res[t]]):.3f} / {np.median([x[1] for x in res[t]]):.3f}**" for t in tools
    ) + " |")
    print()
    idx = json.load(open(os.path.join(D, "pyshoe-vicon-train", "index.json")))
    trials = [(os.path.join(D, "pyshoe-vicon", "2017-11-22-11-23-25.csv"), 0.027)] + [
        (os.path.join(D, "pyshoe-vicon-train", k + ".csv"), v["published_armse_m"]["shoe"])
        for k, v in sorted(idx.items())
    ]
    tools = ["zupt", "gaitmap"]
    ratios = {t: [] for t in tools}
    print("| PyShoe trial | " + " | ".join(f"{t}: ARMSE (m) / ratio" for t in tools) + " |")
    print("|---" * (len(tools) + 1) + "|")
    for p, pub in trials:
        t_s, acc, gyr, truth = pyshoe(p)
        z, summary = zupt_track(a.zupt, p, [])
        if abs(armse_2d(z, truth) - summary["armse_2d_m"]) > 1e-6:
            sys.exit(f"{p}: this script's ARMSE {armse_2d(z, truth)} is not zupt's {summary['armse_2d_m']}")
        g = gaitmap_track(acc, gyr, 200.0, False)
        cells = []
        for t, tr in (("zupt", z), ("gaitmap", g)):
            e = armse_2d(tr, truth)
            ratios[t].append(e / pub)
            cells.append(f"{e:.3f} / {e / pub:.2f}")
        print(f"| {os.path.basename(p)[:-4]} | " + " | ".join(cells) + " |")
    print("| **median / worst ratio** | " + " | ".join(
        f"**{np.median(ratios[t]):.2f} / {max(ratios[t]):.2f}**" for t in tools
    ) + " |")


if __name__ == "__main__":
    main()
