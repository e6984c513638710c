#!/usr/bin/env python3
"""The default estimate on the shared recordings made to look like other sensors.

    cargo build --release
    .venv/bin/python scripts/sensor_robustness.py target/release/zupt [--data ../shared/data] [rate|bias|stand ...]

Three experiments (all by default; about 2 minutes together), each a table of RESULTS.md,
"Other rates, gyro biases, and the gyro at rest":

- `rate`: the nine PyShoe trials averaged over k = 1, 2, 3, 4 consecutive samples (200, 100,
  66.7 and 50 Hz, as a sensor's decimation filter does), written in PyShoe's layout without its
  stance labels: median / worst 2-D ARMSE ratio to PyShoe's published per-trial SHOE.
- `bias`: the same trials with a constant gyro bias (deg/s, body axes) and accelerometer bias
  (m/s²) added, as an uncalibrated consumer sensor would read; with the defaults and with
  `zupt run --gyro-bias stand`.
- `stand`: every recording with the mean gyro rate of its initial stand subtracted (the stand:
  from the start until a 0.1 s window's RMS rate first exceeds 0.1 rad/s, used when it lasts
  at least 0.5 s): does the rate at rest predict the walk's gyro bias? With each recording's
  initial and final stand (the same rule from the end) and their mean rates.

Needs numpy (in the test venv).
"""
import argparse
import os
import statistics
import sys
import tempfile

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from default_estimate import openshoe_loops, pyshoe_trials, run, xsens_csvs  # noqa: E402

END = {}  # recording -> (mean rate, length) of its final stand
PYSHOE_COLUMNS = 10  # t, acc, gyro, truth; the stance label has no mean over samples


def pyshoe(path):
    with open(path) as f:
        head = f.readline().strip().split(",")[:PYSHOE_COLUMNS]
    return head, np.genfromtxt(path, delimiter=",", skip_header=1)[:, :PYSHOE_COLUMNS]


def write_csv(path, head, a):
    np.savetxt(path, a, delimiter=",", header=",".join(head), comments="", fmt="%.10g")


def ratios(zupt, tmp, transform, args=()):
    out = []
    for k, (p, pub, _) in enumerate(pyshoe_trials(DATA)):
        head, a = pyshoe(p)
        q = os.path.join(tmp, f"py{k}.csv")
        write_csv(q, head, transform(a))
        out.append(run(zupt, q, list(args))["armse_2d_m"] / pub)
    return out


def rate(zupt, tmp):
    print("| samples averaged | rate (Hz) | all 9 PyShoe: median / worst ratio |")
    print("|---|---|---|")
    for k in (1, 2, 3, 4):
        def decimate(a, k=k):
            n = len(a) // k * k
            return a[:n].reshape(-1, k, a.shape[1]).mean(axis=1)

        r = ratios(zupt, tmp, decimate)
        print(f"| {k} | {200 / k:.1f} | {statistics.median(r):.2f} / {max(r):.2f} |", flush=True)


def bias(zupt, tmp):
    print("| gyro bias x, y, z (deg/s) | acc bias x, y, z (m/s²) | all 9 PyShoe: median / worst ratio | with `--gyro-bias stand` |")
    print("|---|---|---|---|")
    for gb in ((0, 0, 0), (0, 0, 0.5), (0.5, 0.5, 0.5), (1, -1, 2)):
        for ab in ((0, 0, 0), (0.1, 0.1, 0.1)):
            def add(a, gb=gb, ab=ab):
                a = a.copy()
                a[:, 1:4] += ab
                a[:, 4:7] += np.radians(gb)
                return a

            r = ratios(zupt, tmp, add)
            st = ratios(zupt, tmp, add, ["--gyro-bias", "stand"])
            print(
                f"| {gb} | {ab} | {statistics.median(r):.2f} / {max(r):.2f} | {statistics.median(st):.2f} / {max(st):.2f} |",
                flush=True,
            )


def stand_mean(gyro, hz, threshold=0.1):
    """The mean rate (rad/s) of the initial stand and its length (s)."""
    w = max(1, int(0.1 * hz))
    rms = np.sqrt(np.convolve((gyro**2).sum(axis=1), np.ones(w) / w, "valid"))
    moving = rms > threshold
    end = max(0, (int(np.argmax(moving)) if moving.any() else len(rms)) - w)
    return (gyro[:end].mean(axis=0) if end else np.zeros(3)), end / hz


MODES = {
    "none": "as recorded",
    "start": "initial stand's mean subtracted",
    "start-z": "initial stand's mean, z only",
    "end": "final stand's mean subtracted (not causal)",
}
MIN_STAND_S = 0.5


def offset(mode, m, s, m_end, s_end):
    """The rate (rad/s) subtracted in `mode` from the initial stand (m, s) and the final one."""
    if mode in ("start", "start-z") and s >= MIN_STAND_S:
        return m * (np.array([0.0, 0.0, 1.0]) if mode == "start-z" else 1.0)
    if mode == "end" and s_end >= MIN_STAND_S:
        return m_end
    return np.zeros(3)


def stand(zupt, tmp):
    def openshoe(p, q, fix):
        lines = open(p).read().split("\n")
        idx = [k for k, l in enumerate(lines) if len(l.split()) == 17 and l.split()[0].startswith("0x")]
        g = np.array([[float(x) for x in lines[k].split()[4:7]] for k in idx])
        m, s = stand_mean(g, 250.0)
        END[os.path.basename(p)] = stand_mean(g[::-1], 250.0)
        b = offset(fix, m, s, *END[os.path.basename(p)])
        for k in idx:
            r = lines[k].split()
            r[4:7] = [repr(float(r[4 + c]) - float(b[c])) for c in range(3)]
            lines[k] = " ".join(r)
        open(q, "w").write("\n".join(lines))
        return np.degrees(m), s

    def plain(p, q, fix):
        with open(p) as f:
            head = f.readline().strip().split(",")
        a = np.genfromtxt(p, delimiter=",", skip_header=1)
        hz = 1.0 / np.median(np.diff(a[:, 0]))
        m, s = stand_mean(a[:, 4:7], hz)
        END[os.path.basename(p)] = stand_mean(a[::-1, 4:7], hz)
        a[:, 4:7] -= offset(fix, m, s, *END[os.path.basename(p)])
        write_csv(q, head, a)
        return np.degrees(m), s

    med = statistics.median
    xs = xsens_csvs(DATA, tmp)
    print("| gyro | OpenShoe loops: median h / v (m) | all 9 PyShoe: median / worst ratio | Xsens: median h / v (m) |")
    print("|---|---|---|---|")
    rows = []
    for fix in MODES:
        h, v, py, xh, xv = [], [], [], [], []
        for k, p in enumerate(openshoe_loops(DATA)):
            q = os.path.join(tmp, f"os{k}.txt")
            m, s = openshoe(p, q, fix)
            rows.append((os.path.basename(p), s, m)) if fix == "none" else None
            j = run(zupt, q, [])
            h.append(j["end_error_horizontal_m"])
            v.append(j["end_error_vertical_m"])
        for k, (p, pub, _) in enumerate(pyshoe_trials(DATA)):
            q = os.path.join(tmp, f"py{k}.csv")
            m, s = plain(p, q, fix)
            rows.append((os.path.basename(p), s, m)) if fix == "none" else None
            py.append(run(zupt, q, [])["armse_2d_m"] / pub)
        for k, p in enumerate(xs):
            q = os.path.join(tmp, f"xs{k}.csv")
            m, s = plain(p, q, fix)
            rows.append((os.path.basename(p), s, m)) if fix == "none" else None
            j = run(zupt, q, ["--rate", "100", "--fill-gaps", "0.5"])
            xh.append(j["end_error_horizontal_m"])
            xv.append(j["end_error_vertical_m"])
        name = MODES[fix]
        print(
            f"| {name} | {med(h):.3f} / {med(v):.3f} | {med(py):.2f} / {max(py):.2f} | {med(xh):.3f} / {med(xv):.3f} |",
            flush=True,
        )
    print()
    print("| recording | initial stand (s) | its mean rate x, y, z (deg/s) | final stand (s) | its mean rate (deg/s) |")
    print("|---|---|---|---|---|")
    for name, s, m in rows:
        e, es = END[name]
        e = np.degrees(e)
        print(
            f"| {name} | {s:.2f} | {m[0]:+.2f}, {m[1]:+.2f}, {m[2]:+.2f} | {es:.2f} | {e[0]:+.2f}, {e[1]:+.2f}, {e[2]:+.2f} |"
        )


def main():
    global DATA
    ap = argparse.ArgumentParser()
    ap.add_argument("zupt")
    ap.add_argument("--data", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))
    ap.add_argument("which", nargs="*", default=["rate", "bias", "stand"])
    a = ap.parse_args()
    DATA = a.data
    with tempfile.TemporaryDirectory() as tmp:
        for w in a.which:
            {"rate": rate, "bias": bias, "stand": stand}[w](a.zupt, tmp)
            print()


if __name__ == "__main__":
    main()
