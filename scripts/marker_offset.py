#!/usr/bin/env python3
"""Is the PyShoe trials' stride-length error the estimate's, or the truth's marker offset?

    cargo build --release
    python3 scripts/marker_offset.py target/release/zupt [--data ../shared/data] [-- ZUPT RUN FLAGS]

The Vicon truth follows a marker, not the IMU. A marker a lateral distance δ off the sensor
(in the foot's frame) moves between two stances by the IMU's displacement plus (R₂ − R₁) δ,
which for a heading change Δψ adds about δ·Δψ to the stride length (a forward offset adds a
sideways part, second order in the length). These walks turn by about 55° a stride, nearly
always the same way, so such an offset looks like a scale error of the track. The two can be
told apart by regressing each stride's length error e (m; zupt's `--strides` length against
the truth's positions at the same `t_start_s` and `t_end_s`, linearly interpolated) on its
turn Δψ (rad, zupt's `turn_deg`) and its true length L:

    e = δ·Δψ (+ s·L)

fitted by least squares on the eight training trials only (every stride). The script prints
the fits, then per trial the median |e|/L as measured and with the truth moved by the
training trials' δ, and the median over the trials. Needs only Python's standard library.
"""
import bisect
import csv
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from strides_truth import parse_args  # noqa: E402

TEST = "2017-11-22-11-23-25"


def truth_at(ts, xy, t):
    """The truth's horizontal position at time t (s), linearly interpolated."""
    i = min(max(bisect.bisect_left(ts, t), 1), len(ts) - 1)
    w = (t - ts[i - 1]) / (ts[i] - ts[i - 1])
    return [xy[i - 1][k] + w * (xy[i][k] - xy[i - 1][k]) for k in range(2)]


def strides(zupt, path, extra, tmp):
    """(turn Δψ in rad, true length L in m, length error e in m) of each of zupt's strides."""
    rows = list(csv.DictReader(open(path)))
    ts = [float(r["t_s"]) for r in rows]
    xy = [(float(r["gt_x_m"]), float(r["gt_y_m"])) for r in rows]
    out = os.path.join(tmp, "strides.csv")
    subprocess.run(
        [zupt, "run", "--input", path, "--strides", out, "--force"] + extra,
        capture_output=True,
        text=True,
        check=True,
    )
    found = []
    for s in csv.DictReader(open(out)):
        a = truth_at(ts, xy, float(s["t_start_s"]))
        b = truth_at(ts, xy, float(s["t_end_s"]))
        true_len = math.hypot(b[0] - a[0], b[1] - a[1])
        found.append((math.radians(float(s["turn_deg"])), true_len, float(s["length_m"]) - true_len))
    return found


def least_squares(cols, y):
    """The coefficients minimising |y − Σ cᵢ colsᵢ|² (normal equations, a few columns)."""
    k = len(cols)
    a = [[sum(p * q for p, q in zip(cols[i], cols[j])) for j in range(k)] for i in range(k)]
    b = [sum(p * q for p, q in zip(cols[i], y)) for i in range(k)]
    for i in range(k):
        for j in range(i + 1, k):
            f = a[j][i] / a[i][i]
            a[j] = [u - f * v for u, v in zip(a[j], a[i])]
            b[j] -= f * b[i]
    x = [0.0] * k
    for i in reversed(range(k)):
        x[i] = (b[i] - sum(a[i][m] * x[m] for m in range(i + 1, k))) / a[i][i]
    return x


def main():
    zupt, data, extra = parse_args(sys.argv[1:])
    train = sorted(json.load(open(os.path.join(data, "pyshoe-vicon-train", "index.json"))))
    trials = [(TEST, os.path.join(data, "pyshoe-vicon", TEST + ".csv"))]
    trials += [(k, os.path.join(data, "pyshoe-vicon-train", k + ".csv")) for k in train]
    with tempfile.TemporaryDirectory() as tmp:
        per = {name: strides(zupt, path, extra, tmp) for name, path in trials}
    fit = [s for name in train for s in per[name]]
    turn, length, err = ([s[i] for s in fit] for i in range(3))
    (delta,) = least_squares([turn], err)
    d2, scale = least_squares([turn, length], err)
    (scale_only,) = least_squares([length], err)
    print(f"Fitted on the {len(train)} training trials ({len(fit)} strides):")
    print(f"- e = δ·Δψ: δ = {delta * 100:.1f} cm")
    print(f"- e = δ·Δψ + s·L: δ = {d2 * 100:.1f} cm, s = {scale * 100:+.2f} %")
    print(f"- e = s·L alone: s = {scale_only * 100:+.2f} %")
    print()
    print("| trial | strides | median turn (°) | median \\|e\\|/L as measured | with the truth moved by δ | signed, moved |")
    print("|---|---|---|---|---|---|")
    raw_med, cor_med = [], []
    for name, _ in trials:
        s = per[name]
        raw = statistics.median(abs(e) / l for _, l, e in s)
        cor = statistics.median(abs(e - delta * t) / l for t, l, e in s)
        signed = statistics.median((e - delta * t) / l for t, l, e in s)
        turn_med = statistics.median(math.degrees(t) for t, _, _ in s)
        raw_med.append(raw)
        cor_med.append(cor)
        label = f"{name} (test)" if name == TEST else name
        print(f"| {label} | {len(s)} | {turn_med:+.0f} | {raw * 100:.1f} % | {cor * 100:.1f} % | {signed * 100:+.1f} % |")
    print(f"| **median over trials** | | | **{statistics.median(raw_med) * 100:.1f} %** | **{statistics.median(cor_med) * 100:.1f} %** | |")


if __name__ == "__main__":
    main()
