#!/usr/bin/env python3
"""How the default estimate was chosen: zupt over every shared recording, per configuration.

    cargo build --release
    python3 scripts/default_estimate.py target/release/zupt [--data ../shared/data] [--grid]

Columns: the five OpenShoe closed loops (median horizontal / vertical end error and the worst
vertical, m), the eight PyShoe training trials (median and worst ratio of the 2-D ARMSE to
PyShoe's published per-trial-optimal SHOE; the only files anything was fitted on), their
vertical RMSE against the Vicon truth (the height, which the 2-D ARMSE cannot see), the two together per trial (3-D:
the hypotenuse of its 2-D ARMSE and its vertical RMSE, m), the same
over all nine with the test walk, and the six Xsens MTw out-and-back walks (median end
errors, m; the end is near the start by protocol, not surveyed). Without --grid: the paper's
settings and the default; with --grid also the fitting grid of docs/DESIGN.md.
Needs only Python's standard library.
"""
import argparse
import csv
import glob
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile


def run(zupt, path, args):
    r = subprocess.run(
        [zupt, "run", "--input", path, "--summary-json"] + args, capture_output=True, text=True
    )
    if r.returncode != 0:
        sys.exit(f"zupt failed on {path} {args}: {r.stderr[-400:]}")
    return json.loads(r.stdout)


def vertical_rmse(zupt, path, args, tmp):
    """RMS over the trial of the height error against the Vicon truth (m): the estimate's
    height -(d - d0) against the truth's z - z0 (z up), sample by sample."""
    out = os.path.join(tmp, "vertical.csv")
    r = subprocess.run(
        [zupt, "run", "--input", path, "--output", out, "--force"] + args, capture_output=True, text=True
    )
    if r.returncode != 0:
        sys.exit(f"zupt failed on {path} {args}: {r.stderr[-400:]}")
    with open(path) as f:
        truth = {round(float(row["t_s"]), 5): float(row["gt_z_m"]) for row in csv.DictReader(f)}
    with open(out) as f:
        est = [(round(float(row["t_s"]), 5), float(row["pos_d_m"])) for row in csv.DictReader(f)]
    z0, d0 = truth[est[0][0]], est[0][1]
    e = [-(d - d0) - (truth[t] - z0) for t, d in est]
    return math.sqrt(sum(x * x for x in e) / len(e))


def xsens_csvs(data, tmp):
    """The Xsens exports as plain CSVs (their preamble line dropped, PacketCounter / 100 Hz as
    the time): zupt does not read MT Manager's text export yet."""
    out = []
    for p in sorted(glob.glob(os.path.join(data, "xsens-mtw", "*_?f.txt"))):
        q = os.path.join(tmp, os.path.basename(p)[:-4] + ".csv")
        with open(p) as f, open(q, "w") as g:
            lines = f.read().splitlines()[2:]
            g.write("t_s,ax,ay,az,gx,gy,gz\n")
            for line in lines:
                t = line.split("\t")
                if len(t) >= 7:
                    g.write(f"{float(t[0]) / 100:.4f}," + ",".join(t[1:7]) + "\n")
        out.append(q)
    return out


def openshoe_loops(data):
    """The five OpenShoe closed loops: the shared walk, then `openshoe-loops`."""
    return [os.path.join(data, "openshoe-100521-44", "data_inert.txt")] + sorted(
        glob.glob(os.path.join(data, "openshoe-loops", "*.txt"))
    )


def pyshoe_trials(data):
    """(path, published per-trial-optimal SHOE ARMSE in m, is the test walk) of the nine
    PyShoe trials: the test walk, then the eight training trials."""
    idx = json.load(open(os.path.join(data, "pyshoe-vicon-train", "index.json")))
    return [(os.path.join(data, "pyshoe-vicon", "2017-11-22-11-23-25.csv"), 0.027, True)] + [
        (os.path.join(data, "pyshoe-vicon-train", k + ".csv"), v["published_armse_m"]["shoe"], False)
        for k, v in sorted(idx.items())
    ]


def evaluate(zupt, sets, args):
    r = {}
    with tempfile.TemporaryDirectory() as tmp:
        vert = [vertical_rmse(zupt, p, args, tmp) for p, _, test in sets["py"] if not test]
    r["os"] = [run(zupt, p, args) for p in sets["os"]]
    r["py"] = [(run(zupt, p, args), pub, test) for p, pub, test in sets["py"]]
    r["xs"] = [run(zupt, p, ["--rate", "100", "--fill-gaps", "0.5"] + args) for p in sets["xs"]]
    med = statistics.median
    h = [s["end_error_horizontal_m"] for s in r["os"]]
    v = [s["end_error_vertical_m"] for s in r["os"]]
    train = [s["armse_2d_m"] / pub for s, pub, test in r["py"] if not test]
    alls = [s["armse_2d_m"] / pub for s, pub, _ in r["py"]]
    # 3-D: the 2-D ARMSE and the vertical RMSE of each training trial together (m).
    d3 = [math.hypot(s["armse_2d_m"], z) for (s, _, test), z in zip([x for x in r["py"] if not x[2]], vert)]
    xh = [s["end_error_horizontal_m"] for s in r["xs"]]
    xv = [s["end_error_vertical_m"] for s in r["xs"]]
    return (
        f"{med(h):.3f} / {med(v):.3f} | {max(v):.3f} | {med(train):.2f} / {max(train):.2f} | "
        f"{med(vert):.3f} / {max(vert):.3f} | {med(d3):.3f} | {med(alls):.2f} / {max(alls):.2f} | {med(xh):.3f} / {med(xv):.3f}"
    )


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("zupt")
    ap.add_argument("--data", default=os.path.join(os.path.dirname(__file__), "..", "..", "shared", "data"))
    ap.add_argument("--grid", action="store_true")
    a = ap.parse_args()
    D = a.data
    with tempfile.TemporaryDirectory() as tmp:
        sets = {"os": openshoe_loops(D), "py": pyshoe_trials(D), "xs": xsens_csvs(D, tmp)}

        def cfg(text):
            p = os.path.join(tmp, f"c{abs(hash(text))}.toml")
            with open(p, "w") as f:
                f.write(text)
            return ["--config", p]

        rows = [
            ("paper: `--variant 1 --stance shoe --threshold 3e4`", ["--variant", "1", "--stance", "shoe", "--threshold", "3e4"]),
            ("`--variant 1` (adaptive detector, OpenShoe's noise)", ["--variant", "1"]),
            ("default (`zupt run`, no flag)", []),
            ("default, isotropic acc noise (`acc_vertical_m_s2 = 1.5`)", cfg("[process_noise]\nacc_vertical_m_s2 = 1.5\n")),
            ("default `--smooth` (RTS smoother)", ["--smooth"]),
            ("default `--height-hold level`", ["--height-hold", "level"]),
            ("default `--height-hold auto`", ["--height-hold", "auto"]),
            ("default `--gyro-bias stand`", ["--gyro-bias", "stand"]),
            ("default, OpenShoe's `force_attitude = \"end\"`", cfg('force_attitude = "end"\n')),
            ("default, continuous propagation, Heun", cfg('propagation = "continuous"\nintegrator = "heun"\n')),
        ]
        if a.grid:
            for acc in [0.5, 1.0, 1.5, 2.0, 3.0, 5.0]:
                for lever in [0.0, 0.1]:
                    rows.append(
                        (
                            f"`--variant 1`, zupt_lever_arm_m = {lever}, acc_m_s2 = {acc}",
                            ["--variant", "1"] + cfg(f"zupt_lever_arm_m = {lever}\n[process_noise]\nacc_m_s2 = {acc}\n"),
                        )
                    )
            for m in [0.25, 0.75, 1.0]:
                rows.append((f"default, stance_margin_decades = {m}", cfg(f"[detector.adaptive]\nstance_margin_decades = {m}\n")))
            for g in [0.05, 0.1, 0.25, 0.35, 1.0, 2.0]:
                rows.append(
                    (
                        f"default, gyro noise {g} °/s",
                        cfg(f"[process_noise]\nacc_m_s2 = 1.5\ngyro_rad_s = {math.radians(g)}\n"),
                    )
                )
            for v in [0.05, 0.1, 0.2, 0.3, 0.75, 1.0, 1.5]:
                rows.append((f"default, acc_vertical_m_s2 = {v}", cfg(f"[process_noise]\nacc_vertical_m_s2 = {v}\n")))
            # The vertical noise's fit, made with OpenShoe's end rule.
            for v in [0.05, 0.1, 0.2, 0.3, 0.5, 0.75, 1.0, 1.5]:
                rows.append(
                    (
                        f"default, `force_attitude = \"end\"`, acc_vertical_m_s2 = {v}",
                        cfg(f'force_attitude = "end"\n[process_noise]\nacc_vertical_m_s2 = {v}\n'),
                    )
                )
            for acc in [1.0, 1.5, 2.0, 3.0]:
                for lever in [0.1, 0.2]:
                    rows.append(
                        (
                            f"default, zupt_lever_arm_m = {lever}, acc_m_s2 = {acc}",
                            cfg(f"zupt_lever_arm_m = {lever}\n[process_noise]\nacc_m_s2 = {acc}\n"),
                        )
                    )
            for z in [0.005, 0.02, 0.05]:
                rows.append((f"default, zupt_sigma_m_s = {z}", cfg(f"zupt_sigma_m_s = {z}\n")))
        print("| configuration | OpenShoe loops: median h / v (m) | worst v (m) | PyShoe training: median / worst ratio | PyShoe training: vertical RMSE median / worst (m) | PyShoe training: 3-D median (m) | all 9 PyShoe: median / worst | Xsens: median h / v (m) |")
        print("|---|---|---|---|---|---|---|---|")
        for name, args in rows:
            print(f"| {name} | {evaluate(a.zupt, sets, args)} |", flush=True)


if __name__ == "__main__":
    main()
