#!/usr/bin/env python3
"""Per-stride parameters against the Vicon truth of the shared PyShoe trials.

    cargo build --release
    python3 scripts/strides_truth.py target/release/zupt [--data ../shared/data] [-- ZUPT RUN FLAGS]

For each trial: zupt's strides (`zupt run --summary-json`, its `strides` object) and, from
the truth's positions at the same strides' `t_start_s` and `t_end_s`, the median stride
length, the median |length error| (m and relative) and the median |height-change error|.
"labels' phases": the trial's `zv_shoe_opt` column (PyShoe's per-trial best detector) merged
as zupt's stride tracker merges its own (gaps under 0.15 s joined, phases under 0.03 s
dropped), a reference for the stance count. Needs only Python's standard library.
"""
import csv
import json
import os
import subprocess
import sys


def parse_args(argv):
    """`ZUPT [--data DIR] [-- ZUPT RUN FLAGS]`: the binary, the data directory and the flags
    passed on to `zupt run` (also scripts/marker_offset.py's command line)."""
    args, extra = argv, []
    if "--" in args:
        i = args.index("--")
        args, extra = args[:i], args[i + 1 :]
    here = os.path.dirname(__file__)
    data = args[args.index("--data") + 1] if "--data" in args else os.path.join(here, "..", "..", "shared", "data")
    return args[0], data, extra


def label_phases(path, min_swing_s=0.15, min_stance_s=0.03):
    """Stance phases of the trial's `zv_shoe_opt` labels, merged as `core/src/strides.rs` does."""
    with open(path) as f:
        rows = [(float(r["t_s"]), r["zv_shoe_opt"] == "1") for r in csv.DictReader(f)]
    phases = []
    for k, (t, stance) in enumerate(rows):
        if not stance:
            continue
        if phases and phases[-1][2] == k - 1:
            phases[-1][1:] = [t, k]
        elif phases and t - phases[-1][1] < min_swing_s:
            phases[-1][1:] = [t, k]
        else:
            phases.append([t, t, k])
    return sum(1 for a, b, _ in phases if b - a >= min_stance_s)


def main():
    zupt, data, extra = parse_args(sys.argv[1:])
    trials = [os.path.join(data, "pyshoe-vicon", "2017-11-22-11-23-25.csv")] + [
        os.path.join(data, "pyshoe-vicon-train", k + ".csv")
        for k in sorted(json.load(open(os.path.join(data, "pyshoe-vicon-train", "index.json"))))
    ]
    print("| trial | strides | stance phases (detector's) | labels' phases | true length median (m) | abs. length error median (m) | rel. length error median | abs. height-change error median (m) |")
    print("|---|---|---|---|---|---|---|---|")
    rels = []
    for p in trials:
        r = subprocess.run([zupt, "run", "--input", p, "--summary-json"] + extra, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(r.stderr)
        j = json.loads(r.stdout)
        s, t = j["strides"], j["strides"]["truth"]
        rels.append(t["length_rel_error_median"])
        name = os.path.basename(p)[:-4] + (" (test)" if "pyshoe-vicon/" in p else "")
        print(
            f"| {name} | {s['count']} | {s['stance_phases']} ({j['stance_count']}) | {label_phases(p)} | {t['length_median_m']:.3f} | "
            f"{t['length_abs_error_median_m']:.3f} | {100 * t['length_rel_error_median']:.1f} % | {t['height_change_abs_error_median_m']:.3f} |"
        )
    rels.sort()
    print(f"| **median over trials** | | | | | | **{100 * rels[len(rels) // 2]:.1f} %** | |")


if __name__ == "__main__":
    main()
