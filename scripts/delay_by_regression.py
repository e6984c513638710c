#!/usr/bin/env python3
"""Can a recording's gyro-to-accelerometer timing be estimated from the ZUPTs, as a time-offset
state of the filter would estimate it?

    cargo build --release
    python3 scripts/delay_by_regression.py target/release/zupt [--data ../shared/data] [--step 0.5]

A time offset δt between the gyro and the accelerometer rotates the specific force by δt·ω, so
over a swing it adds a velocity error J·δt that the next ZUPT sees (∂v̇/∂δt = R_nb (ω × f)). A
filter with δt as a state would estimate it by regressing the velocities just before the stance
onsets on J. This script does that regression outside the filter, with J measured through the
whole estimator: each recording runs with its gyro columns moved by +step and −step samples
(scripts/channel_timing.py's convention) and J of each stance onset is the difference of the
velocity just before it, over 2·step. The least-squares offset d* (samples) minimises
Σ |e₀ + J d|² over the onsets, with e₀ the velocity before each onset as recorded; it is
computed on the vertical component (the height's drift) and on all three. Then each recording
runs at its own d* (vertical), rounded to 0.5 samples and held within ±2, and the errors are
compared with d = 0: OpenShoe loops and Xsens walks, median horizontal / vertical end error
(m); PyShoe trials, median / worst ratio of the 2-D ARMSE to PyShoe's per-trial-optimal SHOE.
Needs only Python's standard library.
"""
import argparse
import bisect
import csv
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from delay_by_residual import print_sets, recording_sets  # noqa: E402

# Onsets of two runs within this much (s) are the same stance.
PAIR_S = 0.05


def onsets(zupt, path, extra, tmp):
    """The summary, and (time s, velocity NED m/s) of the sample just before each stance onset."""
    out = os.path.join(tmp, "track.csv")
    r = subprocess.run(
        [zupt, "run", "--input", path, "--output", out, "--force", "--summary-json"] + extra,
        capture_output=True,
        text=True,
    )
    if r.returncode != 0:
        sys.exit(f"zupt failed on {path}: {r.stderr[-400:]}")
    prev, found = None, []
    with open(out) as f:
        for row in csv.DictReader(f):
            stance = row["stance"] == "1"
            v = tuple(float(row[c]) for c in ("vel_n_m_s", "vel_e_m_s", "vel_d_m_s"))
            if stance and prev is not None and not prev[0]:
                found.append(prev[1])
            prev = (stance, (float(row["t_s"]), v))
    return json.loads(r.stdout), found


def paired(a, b):
    """The onsets of `a` with the one of `b` nearest in time (within PAIR_S)."""
    tb = [t for t, _ in b]
    out = []
    for t, v in a:
        k = bisect.bisect_left(tb, t)
        near = [j for j in (k - 1, k) if 0 <= j < len(b)]
        if near:
            j = min(near, key=lambda j: abs(tb[j] - t))
            if abs(tb[j] - t) <= PAIR_S:
                out.append((t, v, b[j][1]))
    return out


def regress(e0, plus, minus, step, axes):
    """Least-squares d over the onsets present in all three runs, on the given axes."""
    up = {round(t, 3): v for t, _, v in paired(e0, plus)}
    down = {round(t, 3): v for t, _, v in paired(e0, minus)}
    num = den = 0.0
    n = 0
    for t, v in e0:
        k = round(t, 3)
        if k not in up or k not in down:
            continue
        j = [(up[k][i] - down[k][i]) / (2.0 * step) for i in range(3)]
        num += sum(j[i] * v[i] for i in axes)
        den += sum(j[i] * j[i] for i in axes)
        n += 1
    return (-num / den if den > 0 else 0.0), n


def error(kind, s, pub):
    return (s["armse_2d_m"] / pub,) if pub else (s["end_error_horizontal_m"], s["end_error_vertical_m"])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("zupt")
    ap.add_argument("--data", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))
    ap.add_argument("--step", type=float, default=0.5)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        sets = recording_sets(a.data, tmp)
        print("| recording | onsets | d* vertical (samples) | d* 3-D | error at d = 0 | error at d* vertical |")
        print("|---|---|---|---|---|---|")
        chosen = {"openshoe": ([], []), "pyshoe": ([], []), "xsens": ([], [])}
        for k, (kind, p, shift, extra, pub) in enumerate(sets):
            q = os.path.join(tmp, f"r{k}" + (".txt" if kind == "openshoe" else ".csv"))

            def at(d):
                shift(p, q, d)
                return onsets(a.zupt, q, extra, tmp)

            s0, e0 = at(0.0)
            _, plus = at(a.step)
            _, minus = at(-a.step)
            dv, n = regress(e0, plus, minus, a.step, (2,))
            d3, _ = regress(e0, plus, minus, a.step, (0, 1, 2))
            d = max(-2.0, min(2.0, round(2.0 * dv) / 2.0))
            sd, _ = at(d)
            e_zero, e_d = error(kind, s0, pub), error(kind, sd, pub)
            chosen[kind][0].append(e_zero)
            chosen[kind][1].append(e_d)
            show = (lambda e: f"{e[0]:.2f}") if pub else (lambda e: f"{e[0]:.3f} / {e[1]:.3f} m")
            print(
                f"| {kind} {os.path.basename(p)} | {n} | {dv:+.2f} (runs at {d:+g}) | {d3:+.2f} "
                f"| {show(e_zero)} | {show(e_d)} |",
                flush=True,
            )
        print_sets(chosen, "d* vertical")


if __name__ == "__main__":
    main()
