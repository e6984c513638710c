#!/usr/bin/env python3
"""What a gap of lost samples costs, over many positions in a walk, with and without the noise
zupt adds over filled samples (`[filled_samples]`, docs/DESIGN.md "Lost samples").

    cargo build --release
    python3 scripts/big_csv.py walk.csv 1
    python3 scripts/lost_positions.py target/release/zupt walk.csv [--config FILE ...]

For N = 4, 10 and 25 samples removed at 23 places (every 397th line from line 2003 on: stance
and swing alike), zupt runs the walk with `--rate 250 --fill-gaps 0.5` and the script takes how
far the end position moves against the intact walk (horizontal and vertical, median and mean
over the places, mm). Each `--config` is one row (`-` for the defaults; a file with
`[filled_samples] bandwidth_hz = 0` for no added noise). Needs only Python's standard library.
"""
import argparse
import json
import math
import os
import statistics
import subprocess
import tempfile


def end(zupt, args):
    r = subprocess.run([zupt, "run", "--summary-json"] + args, capture_output=True, text=True)
    if r.returncode != 0:
        raise SystemExit(f"zupt failed: {r.stderr[-400:]}")
    return json.loads(r.stdout)["end_position_ned_m"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("zupt")
    ap.add_argument("walk")
    ap.add_argument("--config", action="append", default=None)
    a = ap.parse_args()
    lines = open(a.walk).read().splitlines(keepends=True)
    print("| configuration | lost samples | horizontal: median / mean (mm) | vertical: median / mean (mm) |")
    print("|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        cut = os.path.join(tmp, "lost.csv")
        for cfg in a.config or ["-"]:
            extra = [] if cfg == "-" else ["--config", cfg]
            ref = end(a.zupt, ["--input", a.walk, "--rate", "250"] + extra)
            for n in (4, 10, 25):
                hs, vs = [], []
                for line in range(2003, 11000, 397):
                    with open(cut, "w") as f:
                        f.writelines(lines[: line - 1] + lines[line - 1 + n :])
                    e = end(a.zupt, ["--input", cut, "--rate", "250", "--fill-gaps", "0.5"] + extra)
                    hs.append(math.hypot(e[0] - ref[0], e[1] - ref[1]))
                    vs.append(abs(e[2] - ref[2]))
                med, mean = statistics.median, statistics.mean
                name = "defaults" if cfg == "-" else os.path.basename(cfg)
                print(
                    f"| {name} | {n} | {1e3 * med(hs):.1f} / {1e3 * mean(hs):.1f} | {1e3 * med(vs):.1f} / {1e3 * mean(vs):.1f} |"
                )


if __name__ == "__main__":
    main()
