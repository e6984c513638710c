"""Mutated recordings through the release binary: `zupt run` must answer every one with a
result or an error (exit 0, 1 or 2), never a panic, a signal or a hang.

    cargo build --release && python3 scripts/fuzz_run.py SEED N

Mutations: truncated and swapped lines, fields replaced by NaN, infinities, huge, empty,
non-ASCII or malformed values, decimal commas and dates, duplicated and deleted lines, random
bytes, the whole file as `;` with decimal commas; on the PyShoe walk
and the OpenShoe walk in ../shared/data, with a random choice of flags. A failing input is
kept beside the work files and named in the output.
"""
import os
import random
import subprocess
import sys
import tempfile
random.seed(int(sys.argv[1]) if len(sys.argv)>1 else 1)
ROOT=os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
zupt=os.path.join(ROOT,'target','release','zupt')
DATA=os.path.join(ROOT,'..','shared','data')
WORK=tempfile.mkdtemp(prefix='zupt-fuzz-')
src=open(os.path.join(DATA,'pyshoe-vicon','2017-11-22-11-23-25.csv')).read().splitlines()[:3000]
osrc=open(os.path.join(DATA,'openshoe-100521-44','data_inert.txt')).read().splitlines()[:3000]
toks=['nan','inf','-inf','1e308','-1e308','','  ',',',';','\t','\x00','\xef\xbb\xbf','0x1f','1e-320','9'*400,'-0','+5','1_0','"3"','\r','é',
      '0,005','1.234,5','2024-03-01 12:00:00.005','2024-02-30 00:00:00','9999-12-31T23:59:59.999999999999999999+23:59','0000-01-01 00:00:00','2024-03-01T12:00:00Z ']
def mutate(lines):
    lines=list(lines)
    for _ in range(random.randint(1,6)):
        k=random.randrange(len(lines)); op=random.randrange(7)
        if op==0: lines[k]=lines[k][:random.randrange(len(lines[k])+1)]
        elif op==1:
            f=lines[k].split(','); 
            if f: f[random.randrange(len(f))]=random.choice(toks); lines[k]=','.join(f)
        elif op==2: del lines[k]
        elif op==3: lines.insert(k, lines[random.randrange(len(lines))])
        elif op==4: lines[k]=lines[k]+random.choice(toks)
        elif op==5:
            a=random.randrange(len(lines)); lines[a],lines[k]=lines[k],lines[a]
        else:
            b=bytearray(lines[k].encode()); 
            if b: b[random.randrange(len(b))]=random.randrange(256)
            lines[k]=b.decode('latin1')
    return lines
flags=[[],['--variant','4'],['--stance','shoe'],['--smooth'],['--rate','200'],['--strict'],['--acc-unit','g'],['--time-unit','ms'],['--stance','file'],['--variant','7','--smooth'],
       ['--rate','100','--fill-gaps','0.5'],['--rate','1e6','--fill-gaps','1'],['--rate','200','--fill-gaps','2','--smooth']]
bad=0
for i in range(int(sys.argv[2]) if len(sys.argv)>2 else 200):
    base = src if random.random()<0.7 else osrc
    fn=os.path.join(WORK, 'in.csv' if base is src else 'in.txt')
    lines=base
    if base is src and random.random()<0.15:
        # a European spreadsheet's export: ; between fields, decimal commas
        lines=[l.replace(',',';').replace('.',',') for l in base]
    data='\n'.join(mutate(lines))+random.choice(['\n',''])
    open(fn,'w',encoding='latin1').write(data)
    fl=random.choice(flags)
    out=os.path.join(WORK,'out.csv')
    if os.path.exists(out): os.remove(out)
    try:
        p=subprocess.run([zupt,'run','--input',fn,'--output',out,'--summary-json']+fl,capture_output=True,timeout=60)
    except subprocess.TimeoutExpired:
        print('TIMEOUT',i,fl); os.rename(fn,fn+f'.timeout{i}'); bad+=1; continue
    err=p.stderr.decode('latin1')
    if p.returncode not in (0,1,2) or 'panicked' in err or 'RUST_BACKTRACE' in err:
        bad+=1; print('BAD',i,p.returncode,fl,err[-400:]); os.rename(fn,fn+f'.bad{i}')
print('done: %d bad; work files in %s' % (bad, WORK))
sys.exit(1 if bad else 0)
