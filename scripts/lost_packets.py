#!/usr/bin/env python3
"""A logger that loses packets and resends the row after each loss (x-io's NGIMU), written from
a walk in zupt's CSV (g, rad/s; `scripts/big_csv.py walk.csv 1`), as in
tests/vendor_exports.rs (`a_logger_that_loses_packets_reads_without_flags`): from 2 s on,
every 173 samples, 1 to 4 samples lost and the next row sent twice.

    python3 scripts/lost_packets.py walk.csv raw.csv dedup.csv

raw.csv has the repeats, dedup.csv the same rows without them; both in NGIMU's columns
(Time (s), gyro °/s, accelerometer g) at 250 Hz stamps. Prints the samples lost and the gaps.
"""
import math
import sys


def main():
    src, raw_path, dedup_path = sys.argv[1:4]
    rows = [l.strip().split(",") for l in open(src).read().splitlines()[1:]]
    head = "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g),Barometer (hPa)\n"

    def row(k):
        r = rows[k]
        a = [float(x) for x in r[1:4]]
        w = [math.degrees(float(x)) for x in r[4:7]]
        return f"{k * 0.004:.6f},{w[0]},{w[1]},{w[2]},{a[0]},{a[1]},{a[2]},1013.2\n"

    raw, dedup = [head], [head]
    k = lost = gaps = 0
    while k < len(rows):
        r = row(k)
        raw.append(r)
        dedup.append(r)
        if k > 500 and k % 173 == 100 and k + 5 < len(rows):
            n = 1 + (k // 173) % 4
            nxt = row(k + n + 1)
            raw += [nxt, nxt]
            dedup.append(nxt)
            lost, gaps, k = lost + n, gaps + 1, k + n + 2
        else:
            k += 1
    open(raw_path, "w").write("".join(raw))
    open(dedup_path, "w").write("".join(dedup))
    print(f"{lost} samples lost in {gaps} gaps")


if __name__ == "__main__":
    main()
