#!/usr/bin/env python3
"""Write a long plain CSV for the throughput and memory measurements of `zupt run`:
OpenShoe's walk (../shared/data/openshoe-100521-44) repeated REPEATS times, time in s at
250 Hz, specific force in g and angular rate in rad/s as the logger wrote them.

    python3 scripts/big_csv.py OUT.csv [REPEATS=196]   # 196: 2,398,844 samples, 194 MB
"""
import pathlib
import sys

here = pathlib.Path(__file__).resolve().parent
walk = here / "../../shared/data/openshoe-100521-44/data_inert.txt"
out = sys.argv[1]
repeats = int(sys.argv[2]) if len(sys.argv) > 2 else 196
rows, started = [], False
for line in open(walk):
    t = line.split()
    if not t:
        continue
    if not started:
        if not t[0].startswith("0x"):
            continue
        started = True
    if len(t) >= 17:
        rows.append(",".join(t[1:7]))
with open(out, "w") as f:
    f.write("t_s,ax,ay,az,gx,gy,gz\n")
    k = 0
    for _ in range(repeats):
        for r in rows:
            f.write("%.3f,%s\n" % (k * 0.004, r))
            k += 1
print(f"{out}: {k} samples")
