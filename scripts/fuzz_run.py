"""Mutated recordings through the release binary: `zupt run` must answer every one with a
result or an error (exit 0, 1 or 2), never a panic, a signal, a hang or unbounded memory.

    cargo build --release && python3 scripts/fuzz_run.py SEED N

Byte-level mutations: truncated and swapped lines, fields replaced by NaN, infinities, huge,
empty, non-ASCII or malformed values, decimal commas and dates, duplicated and deleted lines,
random bytes, the whole file as `;` with decimal commas; on the PyShoe walk and the OpenShoe
walk in ../shared/data, with a random choice of flags.

Structure-aware families (a third of the cases), each checked for what it must do:
- header: a column renamed, doubled or dropped, a BOM, a free-text preamble or a `//` comment
  block, thousands of extra columns;
- units: the record rewritten in g, °/s or ms, with or without the matching flag; a declared
  unit the data contradict must warn (else the case is "silent");
- time: exact repeats (a logger resending a row), one stamp with two values, a step back, a
  jump of an hour;
- vendor: an Xsens MTw export (`../shared/data/xsens-mtw`) as written, with packets lost.

Every case runs under a 2 GB address-space limit and 60 s. A failing input is kept beside the
work files and named in the output; a partial output left behind counts as a failure too.
"""
import glob
import os
import random
import resource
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
xsens=sorted(glob.glob(os.path.join(DATA,'xsens-mtw','*_?f.txt')))
G=9.80665
def scaled(lines, col_scale, time_scale=1.0):
    """The PyShoe walk (header t_s, ax.. gz first) with columns scaled: (index, factor)."""
    out=[lines[0]]
    for l in lines[1:]:
        f=l.split(',')
        try:
            f[0]=repr(float(f[0])*time_scale)
            for c,k in col_scale: f[c]=repr(float(f[c])*k)
        except (ValueError, IndexError): pass
        out.append(','.join(f))
    return out
FAMILIES=['header','units','time','vendor']
families={}
def structured(fn):
    """A structure-aware case: (lines, flags, must_warn); must_warn: exit 0 needs a warning."""
    fam=random.randrange(4)
    families[FAMILIES[fam]]=families.get(FAMILIES[fam],0)+1
    head=src[0].split(',')
    if fam==0:  # header
        op=random.randrange(6); lines=list(src)
        if op==0: head[random.randrange(len(head))]=random.choice(['t','acc','','ax ','AX','t_s'])
        elif op==1: head[random.randrange(1,len(head))]=head[random.randrange(len(head))]
        elif op==2: del head[random.randrange(len(head))]
        if op<3: lines[0]=','.join(head)
        elif op==3: lines[0]='\ufeff'+lines[0]
        elif op==4: lines=random.choice([['Acquisition frequency: 200 Hz'],['// Update Rate: 200.0Hz','// Start Time: 0'],['some words, with a comma']])+lines
        else: lines=[l+','+','.join(['c%d'%k if j==0 else '0' for k in range(random.choice([10,1000,20000]))]) for j,l in enumerate(lines[:200])]
        return lines,random.choice([[],['--skip-rows','1'],['--comment','//']]),False
    if fam==1:  # units
        op=random.randrange(4)
        if op==0: return scaled(src,[(c,1/G) for c in (1,2,3)]),random.choice([[],['--acc-unit','g'],['--acc-unit','m/s2']]),False
        if op==1: return scaled(src,[(c,57.29577951308232) for c in (4,5,6)]),random.choice([[],['--gyro-unit','deg/s']]),False
        if op==2: return scaled(src,[],1000.0),random.choice([[],['--time-unit','ms']]),False
        # the data are m/s² and rad/s: a contradicting declared unit must warn
        return list(src),random.choice([['--gyro-unit','deg/s'],['--acc-unit','g']]),True
    if fam==2:  # time
        lines=list(src); k=random.randrange(2,len(lines)-2); op=random.randrange(4)
        if op==0: lines.insert(k,lines[k])
        elif op==1:
            f=lines[k].split(','); f[1]=repr(float(f[1])+0.5); lines.insert(k+1,','.join(f))
        elif op==2:
            f=lines[k].split(','); f[0]=repr(float(f[0])-0.02); lines[k]=','.join(f)
        else:
            lines=lines[:k]+[','.join([repr(float(l.split(',')[0])+3600)]+l.split(',')[1:]) for l in lines[k:]]
        return lines,random.choice([[],['--rate','200'],['--fill-gaps','0.2']]),False
    # vendor: an Xsens export with a few packets lost
    lines=open(random.choice(xsens),encoding='latin1').read().splitlines()
    for _ in range(random.randint(0,5)):
        k=random.randrange(3,len(lines)); del lines[k:k+random.randint(1,30)]
    return lines,random.choice([[],['--format','xsens'],['--rate','100']]),False
def limit():
    resource.setrlimit(resource.RLIMIT_AS,(2_000_000_000,2_000_000_000))
bad=0
kinds={}
for i in range(int(sys.argv[2]) if len(sys.argv)>2 else 200):
    if random.random()<1/3:
        lines,fl,must_warn=structured(None)
        fn=os.path.join(WORK,'in.csv')
        open(fn,'w',encoding='utf-8').write('\n'.join(lines)+'\n')
    else:
        base = src if random.random()<0.7 else osrc
        fn=os.path.join(WORK, 'in.csv' if base is src else 'in.txt')
        lines=base
        if base is src and random.random()<0.15:
            # a European spreadsheet's export: ; between fields, decimal commas
            lines=[l.replace(',',';').replace('.',',') for l in base]
        data='\n'.join(mutate(lines))+random.choice(['\n',''])
        open(fn,'w',encoding='latin1').write(data)
        fl,must_warn=random.choice(flags),False
    out=os.path.join(WORK,'out.csv')
    if os.path.exists(out): os.remove(out)
    try:
        p=subprocess.run([zupt,'run','--input',fn,'--output',out,'--summary-json']+fl,capture_output=True,timeout=60,preexec_fn=limit)
    except subprocess.TimeoutExpired:
        print('TIMEOUT',i,fl); os.rename(fn,fn+f'.timeout{i}'); bad+=1; kinds['hang']=kinds.get('hang',0)+1; continue
    err=p.stderr.decode('latin1')
    left=[f for f in os.listdir(WORK) if '.partial' in f]
    kind=('panic' if p.returncode==101 or 'panicked' in err or 'RUST_BACKTRACE' in err else
          'signal' if p.returncode<0 or p.returncode not in (0,1,2) else
          'unbounded' if 'memory allocation' in err else
          'silent' if must_warn and p.returncode==0 and 'warning' not in err else
          'lost' if left else 'fine')
    kinds[kind]=kinds.get(kind,0)+1
    if kind!='fine':
        bad+=1; print('BAD',kind,i,p.returncode,fl,err[-400:],left); os.rename(fn,fn+f'.bad{i}')
        for f in left: os.remove(os.path.join(WORK,f))
print('done: %d bad %s; structured cases by family %s; work files in %s' % (bad, dict(sorted(kinds.items())), dict(sorted(families.items())), WORK))
sys.exit(1 if bad else 0)
