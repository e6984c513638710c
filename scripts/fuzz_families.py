#!/usr/bin/env python3
"""Hostile input by family, through the release binary: headers, units and rates, archives,
configurations, outputs and signals, each case generated here with random sizes and values.

    cargo build --release && python3 scripts/fuzz_families.py SEED N     # ZUPT_BIN=… for another binary

Every case runs under `timeout` (20 s) and an address-space limit (2 GB) and is classified:

- panic (exit 101), abort or signal, hang (timeout), unbounded (the memory limit hit);
- silent: a case that must warn or fail ran with exit 0 and no warning;
- lost: a file the user gave changed, or a partial file was left behind;
- unclear: an error whose message names neither the file nor the flag it is about;
- fine: everything else.

Prints the counts per family and kind, and each bad case with its command. Needs only Python's
standard library and the shared PyShoe walk (../shared/data).
"""
import hashlib
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import zipfile

seed = int(sys.argv[1]) if len(sys.argv) > 1 else 1
n_cases = int(sys.argv[2]) if len(sys.argv) > 2 else 60
rng = random.Random(seed)
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ZUPT = os.environ.get("ZUPT_BIN") or os.path.join(ROOT, "target", "release", "zupt")
DATA = os.path.join(ROOT, "..", "shared", "data")
WORK = tempfile.mkdtemp(prefix="zupt-families-")
LIMIT_KB = 2_000_000
walk = open(os.path.join(DATA, "pyshoe-vicon", "2017-11-22-11-23-25.csv")).read().splitlines()
B = ["t_s,ax,ay,az,gx,gy,gz"] + [",".join(l.split(",")[:7]) for l in walk[1:]]


def path(name):
    return os.path.join(WORK, name)


def write(name, text, mode="w"):
    p = path(name)
    with open(p, mode) as f:
        f.write(text)
    return p


def digest(p):
    if os.path.isdir(p):
        return sorted(os.listdir(p))
    with open(p, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def run(args, guard=(), must_warn=False, sig=None, names=(), must_fail=False):
    """Run zupt `args`; classify. `guard`: user files that must not change; `names`: what an
    error must name (any one of them)."""
    before = {g: digest(g) for g in guard}
    cmd = ["bash", "-c", f"ulimit -v {LIMIT_KB}; exec \"$0\" \"$@\"", ZUPT] + args
    t0 = time.time()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=WORK)
    if sig is not None:
        time.sleep(sig[1])
        p.send_signal(sig[0])
    try:
        out, err = p.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        p.kill()
        p.communicate()
        return "hang", ""
    err = err.decode("utf-8", "replace")
    rc = p.returncode
    if rc == 101 or "panicked" in err:
        return "panic", err[-300:]
    if "memory allocation" in err or rc == -6 or rc == 134:
        return "unbounded", err[-300:]
    if rc < 0 and sig is None:
        return "abort or signal", f"signal {-rc}"
    for g, d in before.items():
        # A run that finished before its signal replaced its --force output, as asked.
        if os.path.exists(g) and digest(g) != d and not (sig is not None and rc == 0):
            return "lost", f"{g} changed"
    partial = [f for f in os.listdir(WORK) if ".partial-" in f]
    for d in os.listdir(WORK):
        if os.path.isdir(path(d)):
            partial += [f for f in os.listdir(path(d)) if ".partial-" in f]
    if partial:
        for f in partial:
            for base in (WORK, *[path(d) for d in os.listdir(WORK) if os.path.isdir(path(d))]):
                try:
                    os.remove(os.path.join(base, f))
                except OSError:
                    pass
        return "lost", f"partial files left: {partial}"
    if sig is not None:
        return ("fine", "") if rc in (0, 130, 1) else ("abort or signal", f"exit {rc}")
    if rc == 0 and must_warn and "warning" not in err:
        return "silent", "exit 0 without a warning"
    if rc == 0 and must_fail:
        return "silent", "exit 0 on a value that is refused elsewhere"
    if rc != 0 and names and not any(n in err for n in names):
        return "unclear", err.strip().splitlines()[-1][:200] if err.strip() else "(no message)"
    if rc not in (0, 1, 2):
        return "abort or signal", f"exit {rc}"
    return "fine", ""


def headers():
    k = rng.randrange(6)
    if k == 0:  # many columns without t_s
        n = rng.choice([10**3, 10**4, 10**5])
        p = write("wide.csv", ",".join(f"c{i}" for i in range(n)) + "\n1\n")
        return ["run", "--input", p], dict(names=("wide.csv",))
    if k == 1:  # a duplicated column name
        h = "t_s,ax,ax,az,gx,gy,gz"
        p = write("dup.csv", "\n".join([h] + B[1:200]) + "\n")
        return ["run", "--input", p], dict(names=("dup.csv",))
    if k == 2:  # UTF-16
        p = path("u16.csv")
        open(p, "wb").write("\n".join(B[:300]).encode("utf-16"))
        return ["run", "--input", p], dict(names=("u16.csv",))
    if k == 3:  # CR-only line ends
        p = write("cr.csv", "\r".join(B[:300]) + "\r")
        return ["run", "--input", p], dict(names=("cr.csv",))
    if k == 4:  # a line of a random length without an end
        n = rng.choice([10**5, 10**6, 10**7, 10**8])
        p = path("longline.csv")
        with open(p, "wb") as f:
            f.write(b"t_s,ax,ay,az,gx,gy,gz\n")
            f.write(bytes([rng.randrange(32, 127)]) * n)
        return ["run", "--input", p], dict(names=("longline.csv",))
    p = write("noheader.csv", "\n".join(B[1:300]) + "\n")  # no header at all
    return ["run", "--input", p], dict(names=("noheader.csv",))


def units():
    p = write("B.csv", "\n".join(B) + "\n")
    k = rng.randrange(5)
    if k == 0:
        return ["run", "--input", p, "--gyro-unit", "deg/s"], dict(guard=[p], must_warn=True, names=("--gyro-unit",))
    if k == 1:
        return ["run", "--input", p, "--acc-unit", "g"], dict(guard=[p], must_warn=True, names=("--acc-unit",))
    if k == 2:
        r = rng.choice([50, 100, 400, 1000])
        return ["run", "--input", p, "--rate", str(r)], dict(guard=[p], must_warn=True, names=("--rate",))
    if k == 3:
        return ["run", "--input", p, "--time-unit", rng.choice(["ms", "us", "ns"])], dict(guard=[p], must_warn=True, names=("--time-unit",))
    c = write("period.toml", f"sample_period_s = {rng.choice([1, 0.1, 0.001, 1e-6])}\n")
    return ["run", "--input", p, "--config", c], dict(guard=[p, c], must_warn=True, names=("sample_period_s", "period.toml"))


def archives():
    z = path("rec.zip")
    k = rng.randrange(4)
    n = 400
    rows = lambda f: "\n".join(["time,seconds_elapsed,z,y,x"] + [f"{i * 10_000_000},{i * 0.01},{f(i)}" for i in range(n)]) + "\n"
    with zipfile.ZipFile(z, "w", zipfile.ZIP_DEFLATED) as a:
        if k == 0:  # a member that inflates far beyond its archive
            a.writestr("Gyroscope.csv", "time,seconds_elapsed,z,y,x\n" + "0" * (rng.choice([2, 5]) * 10**8))
            a.writestr("TotalAcceleration.csv", rows(lambda i: "9.8,0,0"))
        elif k == 1:  # two recordings
            for d in ("a/", "b/"):
                a.writestr(d + "Gyroscope.csv", rows(lambda i: "0,0,0"))
                a.writestr(d + "TotalAcceleration.csv", rows(lambda i: "9.8,0,0"))
        elif k == 2:  # a NaN
            a.writestr("Gyroscope.csv", rows(lambda i: "nan,0,0" if i == 50 else "0,0,0"))
            a.writestr("TotalAcceleration.csv", rows(lambda i: "9.8,0,0"))
        else:  # a name that climbs out
            a.writestr("../escape.csv", "x\n")
            a.writestr("Gyroscope.csv", rows(lambda i: "0,0,0"))
    return ["run", "--input", z], dict(guard=[z], names=("rec.zip", "Gyroscope", "TotalAcceleration", "escape"))


def configs():
    k = rng.randrange(4)
    if k == 0:
        c = write("types.toml", "[detector]\nwindow = 3.5\n")
        return ["run", "--input", write("B.csv", "\n".join(B[:2000]) + "\n"), "--config", c], dict(names=("types.toml:2",))
    if k == 1:
        n = rng.choice([10**4, 10**5, 10**6])
        c = write("keys.toml", "".join(f"k{i} = {i}\n" for i in range(n)))
        return ["run", "--input", write("B.csv", "\n".join(B[:2000]) + "\n"), "--config", c], dict(names=("keys.toml",))
    if k == 2:
        c = write("sim.toml", f"[scenario_params]\nstrides = {rng.choice([0, -1, 10**12, 10**6])}\n")
        return ["montecarlo", "--config", c, "--trials", "1", "--out", path("mcdir"), "--force"], dict(names=("sim.toml",), must_fail=True)
    c = write("bad.toml", rng.choice(["[process_noise\nacc_m_s2 = 1\n", "zupt_sigma_m_s = -1\n", "variant = 9\n", "\x00\x01\x02"]))
    return ["run", "--input", write("B.csv", "\n".join(B[:2000]) + "\n"), "--config", c], dict(names=("bad.toml",))


def outputs():
    p = write("B.csv", "\n".join(B) + "\n")
    k = rng.randrange(5)
    if k == 0:
        return ["run", "--input", p, "--output", p, "--force"], dict(guard=[p], names=("--output",))
    if k == 1:
        mine = path("mine")
        os.makedirs(mine, exist_ok=True)
        write("mine/notes.txt", "precious")
        cmd = rng.choice([["simulate", "--scenario", "straight", "--strides", "1"], ["montecarlo", "--trials", "1"]])
        return cmd + ["--force", "--out", mine], dict(guard=[path("mine/notes.txt")], names=("mine",))
    if k == 2:
        y = write("y.csv", "keep\n")
        f = write("plotfile.txt", "x\n")
        return ["run", "--input", p, "--output", y, "--force", "--plot", f], dict(guard=[y, f], names=("--plot",))
    if k == 3:
        x = write("X.csv", "\n".join(B) + "\n")
        return ["tune", "--train", x, "--out", x, "--force"], dict(guard=[x], names=("--out",))
    d = path("notmc")
    os.makedirs(d, exist_ok=True)
    write("notmc/summary.md", "mine")
    return ["montecarlo", "--trials", "1", "--resume", "--force", "--out", d], dict(guard=[path("notmc/summary.md")], names=("notmc",))


def signals():
    big = path("long.csv")
    if not os.path.exists(big):
        with open(big, "w") as f:
            f.write(B[0] + "\n")
            n = len(B) - 1
            for r in range(100):
                for k, l in enumerate(B[1:]):
                    t = (r * n + k) * 0.005
                    f.write(f"{t:.6f}," + l.split(",", 1)[1] + "\n")
    y = write("y.csv", "keep\n")
    s = rng.choice([signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
    return ["run", "--input", big, "--output", y, "--force"], dict(guard=[y], sig=(s, rng.uniform(0.05, 0.6)))


FAMILIES = {"headers": headers, "units": units, "archives": archives, "configs": configs, "outputs": outputs, "signals": signals}
counts = {f: {} for f in FAMILIES}
bad = []
names = list(FAMILIES)
for i in range(n_cases):
    fam = names[i % len(names)]
    args, kw = FAMILIES[fam]()
    kind, why = run(args, **kw)
    counts[fam][kind] = counts[fam].get(kind, 0) + 1
    if kind != "fine":
        bad.append((fam, kind, why, " ".join(args)))
kinds = ["fine", "panic", "abort or signal", "hang", "unbounded", "silent", "lost", "unclear"]
print("| family | " + " | ".join(kinds) + " |")
print("|---|" + "---|" * len(kinds))
for f in names:
    print(f"| {f} | " + " | ".join(str(counts[f].get(k, 0)) for k in kinds) + " |")
print("| **all** | " + " | ".join(str(sum(counts[f].get(k, 0) for f in names)) for k in kinds) + " |")
for b in bad:
    print(f"- {b[0]}, {b[1]}: {b[2]}\n  zupt {b[3]}")
shutil.rmtree(WORK, ignore_errors=True)
sys.exit(1 if any(k in ("panic", "abort or signal", "hang", "unbounded", "lost") for _, k, _, _ in bad) else 0)
