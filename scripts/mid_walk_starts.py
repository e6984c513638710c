#!/usr/bin/env python3
"""Records that start mid-walk: each PyShoe trial in ../shared/data cut at its first swing
(|omega| > 4 rad/s) after 5 s and after 15 s, run through `zupt run --summary-json`, against
the whole trial. A markdown table on stdout (docs/RESULTS.md).

    python3 scripts/mid_walk_starts.py target/release/zupt
"""
import glob, json, math, os, subprocess, sys, tempfile
Z=sys.argv[1]
DATA=os.path.join(os.path.dirname(os.path.abspath(__file__)),'..','..','shared','data')
files=sorted(glob.glob(os.path.join(DATA,'pyshoe-vicon','*.csv'))+glob.glob(os.path.join(DATA,'pyshoe-vicon-train','*.csv')))
print("| trial | whole: ARMSE (m) | cut at | cut: ARMSE (m) | stance | aligned at (s) |")
print("|---|---|---|---|---|---|")
def run(path):
    out=subprocess.run([Z,'run','--input',path,'--variant','1','--summary-json'],capture_output=True,text=True)
    return json.loads(out.stdout)
for f in files:
    lines=open(f).read().splitlines()
    whole=run(f)
    for after in (5.0, 15.0):
        k=None
        for i,l in enumerate(lines[1:],1):
            x=l.split(',')
            t=float(x[0])
            if t-float(lines[1].split(',')[0])<after: continue
            g=math.sqrt(sum(float(v)**2 for v in x[4:7]))
            if g>4: k=i; break
        if k is None: continue
        p=os.path.join(tempfile.gettempdir(),'zupt_mid_walk_cut.csv')
        open(p,'w').write("\n".join([lines[0]]+lines[k:])+"\n")
        d=run(p)
        name=f.split('/')[-1][:-4]
        print(f"| {name} | {whole.get('armse_2d_m',float('nan')):.3f} | {lines[k].split(',')[0]} s | {d.get('armse_2d_m',float('nan')):.3f} | {d['stance_fraction']:.2f} | {d['checks'].get('aligned_at_s','-')} |")
