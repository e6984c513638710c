#!/usr/bin/env python3
"""How the default estimate depends on the timing of the gyro against the accelerometer.

    cargo build --release
    python3 scripts/channel_timing.py target/release/zupt [--data ../shared/data] [--shifts -2,-1,0,1,2]

Each shared recording is rewritten with its gyro columns moved by d samples against its
accelerometer columns (linear interpolation; d > 0 pairs the accelerometer sample of row i
with the gyro of row i + d, as if the recorded gyro lagged by d samples) and run with
`zupt run`'s defaults. Columns: the five OpenShoe closed loops (median horizontal / vertical
end error, m), the eight PyShoe training trials and all nine (median / worst ratio of the
2-D ARMSE to PyShoe's published per-trial-optimal SHOE), the stride length against the Vicon
truth over all nine (median of the per-trial median signed error, and of the median |error|,
%), and the six Xsens walks (median end errors, m). d = 0 is the recording as it is.
Needs only Python's standard library.
"""
import argparse
import bisect
import csv
import os
import statistics
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
from default_estimate import openshoe_loops, pyshoe_trials, run, xsens_csvs  # noqa: E402


def shifted(values, d):
    """values[i + d] by linear interpolation, held at the ends."""
    n = len(values)
    out = []
    for i in range(n):
        x = min(max(i + d, 0.0), n - 1.0)
        k = min(int(x), n - 2)
        f = x - k
        out.append(values[k] * (1.0 - f) + values[k + 1] * f)
    return out


def shift_rows(rows, cols, d):
    for c in cols:
        col = shifted([float(r[c]) for r in rows], d)
        for r, v in zip(rows, col):
            r[c] = repr(v)
    return rows


def shift_csv(src, dst, d):
    with open(src) as f:
        lines = f.read().splitlines()
    head, rows = lines[0], [l.split(",") for l in lines[1:] if l]
    shift_rows(rows, (4, 5, 6), d)
    with open(dst, "w") as g:
        g.write(head + "\n" + "\n".join(",".join(r) for r in rows) + "\n")


def shift_openshoe(src, dst, d):
    with open(src) as f:
        lines = f.read().split("\n")
    idx = [k for k, l in enumerate(lines) if len(l.split()) == 17 and l.split()[0].startswith("0x")]
    rows = shift_rows([lines[k].split() for k in idx], (4, 5, 6), d)
    for k, r in zip(idx, rows):
        lines[k] = " ".join(r)
    with open(dst, "w") as g:
        g.write("\n".join(lines))


def stride_errors(zupt, path, tmp):
    """Per-stride signed relative length errors against the Vicon truth of `path`."""
    s_csv = os.path.join(tmp, "strides.csv")
    subprocess.run([zupt, "run", "--input", path, "--strides", s_csv, "--force"], capture_output=True, check=True)
    with open(path) as f:
        truth = list(csv.DictReader(f))
    t = [float(r["t_s"]) for r in truth]

    def pos(ts):
        r = truth[min(bisect.bisect_left(t, ts), len(t) - 1)]
        return float(r["gt_x_m"]), float(r["gt_y_m"])

    rel = []
    with open(s_csv) as f:
        for s in csv.DictReader(f):
            a, b = pos(float(s["t_start_s"])), pos(float(s["t_end_s"]))
            length = ((a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2) ** 0.5
            rel.append((float(s["length_m"]) - length) / length)
    return rel


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("zupt")
    ap.add_argument("--data", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))
    ap.add_argument("--shifts", default="-2,-1,-0.5,0,0.5,1,2")
    a = ap.parse_args()
    D = a.data
    openshoe = openshoe_loops(D)
    pyshoe = pyshoe_trials(D)
    med = statistics.median
    print(
        "| gyro shift d (samples) | OpenShoe loops: median h / v (m) | PyShoe training: median / worst ratio "
        "| all 9 PyShoe: median / worst | stride length: signed / abs error (%) | Xsens: median h / v (m) |"
    )
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        xsens = xsens_csvs(D, tmp)
        for d in [float(x) for x in a.shifts.split(",")]:
            h, v = [], []
            for k, p in enumerate(openshoe):
                q = os.path.join(tmp, f"os{k}.txt")
                shift_openshoe(p, q, d)
                s = run(a.zupt, q, [])
                h.append(s["end_error_horizontal_m"])
                v.append(s["end_error_vertical_m"])
            train, alls, signed, absolute = [], [], [], []
            for k, (p, pub, test) in enumerate(pyshoe):
                q = os.path.join(tmp, f"py{k}.csv")
                shift_csv(p, q, d)
                ratio = run(a.zupt, q, [])["armse_2d_m"] / pub
                alls.append(ratio)
                if not test:
                    train.append(ratio)
                rel = stride_errors(a.zupt, q, tmp)
                signed.append(med(rel))
                absolute.append(med([abs(x) for x in rel]))
            xh, xv = [], []
            for k, p in enumerate(xsens):
                q = os.path.join(tmp, f"xs{k}.csv")
                shift_csv(p, q, d)
                s = run(a.zupt, q, ["--rate", "100", "--fill-gaps", "0.5"])
                xh.append(s["end_error_horizontal_m"])
                xv.append(s["end_error_vertical_m"])
            print(
                f"| {d:+g} | {med(h):.3f} / {med(v):.3f} | {med(train):.2f} / {max(train):.2f} | "
                f"{med(alls):.2f} / {max(alls):.2f} | {100 * med(signed):+.1f} / {100 * med(absolute):.1f} | "
                f"{med(xh):.3f} / {med(xv):.3f} |",
                flush=True,
            )


if __name__ == "__main__":
    main()
