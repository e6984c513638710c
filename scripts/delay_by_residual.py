#!/usr/bin/env python3
"""Can a recording's gyro-to-accelerometer timing be read from the filter's own ZUPT residuals?

    cargo build --release
    python3 scripts/delay_by_residual.py target/release/zupt [--data ../shared/data] [--shifts -1,0,1]

For each shared recording and each gyro shift d (samples; scripts/channel_timing.py's
convention), zupt runs with its defaults and the script takes the velocity just before each
stance onset (the swing's drift that the first ZUPT removes): the mean of its squared
horizontal and vertical parts (mm²/s²). A per-recording choice of d by the smallest residual
(horizontal + vertical) is then compared with d = 0 on the errors scripts/channel_timing.py
reports: OpenShoe loops and Xsens walks, median horizontal / vertical end error (m); PyShoe
trials, median / worst ratio of the 2-D ARMSE to PyShoe's per-trial-optimal SHOE.
Needs only Python's standard library.
"""
import argparse
import os
import statistics
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from channel_timing import shift_csv, shift_openshoe  # noqa: E402
from default_estimate import openshoe_loops, pyshoe_trials, xsens_csvs  # noqa: E402


def residuals(zupt, path, extra, tmp):
    """The summary, and the mean squared horizontal and vertical velocity (m²/s²) of the
    samples just before each stance onset."""
    from delay_by_regression import onsets

    summary, found = onsets(zupt, path, extra, tmp)
    return (
        summary,
        statistics.mean(v[0] ** 2 + v[1] ** 2 for _, v in found),
        statistics.mean(v[2] ** 2 for _, v in found),
    )


def recording_sets(data, tmp):
    """Every shared recording: (set, path, its gyro-shifting writer, zupt flags, PyShoe's
    published ARMSE or None)."""
    sets = [("openshoe", p, shift_openshoe, [], None) for p in openshoe_loops(data)]
    sets += [("pyshoe", p, shift_csv, [], pub) for p, pub, _ in pyshoe_trials(data)]
    sets += [("xsens", p, shift_csv, ["--rate", "100", "--fill-gaps", "0.5"], None) for p in xsens_csvs(data, tmp)]
    return sets


def print_sets(chosen, label):
    """The per-set table: d = 0 against the chosen shifts (`label`), medians (and PyShoe's worst)."""
    med = statistics.median
    print()
    print(f"| set | d = 0 | {label} |")
    print("|---|---|---|")
    for kind, (zero, pick) in chosen.items():
        if kind == "pyshoe":
            f = lambda e: f"{med(x[0] for x in e):.2f} / {max(x[0] for x in e):.2f}"  # noqa: E731
        else:
            f = lambda e: f"{med(x[0] for x in e):.3f} / {med(x[1] for x in e):.3f} m"  # noqa: E731
        print(f"| {kind} | {f(zero)} | {f(pick)} |")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("zupt")
    ap.add_argument("--data", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))
    ap.add_argument("--shifts", default="-1,0,1")
    a = ap.parse_args()
    shifts = [float(x) for x in a.shifts.split(",")]
    with tempfile.TemporaryDirectory() as tmp:
        sets = recording_sets(a.data, tmp)
        print("| recording | " + " | ".join(f"d = {d:+g}: residual h / v (mm²/s²), error" for d in shifts) + " | d chosen |")
        print("|---|" + "---|" * (len(shifts) + 1))
        chosen = {"openshoe": ([], []), "pyshoe": ([], []), "xsens": ([], [])}
        for k, (kind, p, shift, extra, pub) in enumerate(sets):
            cells, by_d = [], {}
            for d in shifts:
                q = os.path.join(tmp, f"r{k}" + (".txt" if kind == "openshoe" else ".csv"))
                shift(p, q, d)
                s, rh, rv = residuals(a.zupt, q, extra, tmp)
                err = (s["armse_2d_m"] / pub,) if pub else (s["end_error_horizontal_m"], s["end_error_vertical_m"])
                by_d[d] = (rh + rv, err)
                shown = f"{err[0]:.2f}" if pub else f"{err[0]:.3f} / {err[1]:.3f} m"
                cells.append(f"{1e6 * rh:.0f} / {1e6 * rv:.0f}, {shown}")
            best = min(shifts, key=lambda d: by_d[d][0])
            chosen[kind][0].append(by_d[0.0][1])
            chosen[kind][1].append(by_d[best][1])
            print(f"| {kind} {os.path.basename(p)} | " + " | ".join(cells) + f" | {best:+g} |", flush=True)
        print_sets(chosen, "d chosen by the residual")


if __name__ == "__main__":
    main()
