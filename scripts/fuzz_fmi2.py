"""Random FMI 2.0 call sequences against the FMUs' shared libraries (ctypes): every call must
return a status, never crash or hang the host, whatever the order, the value references, the
values (NaN, infinities, huge, denormal), the step sizes, a wrong GUID, or a serialized state
that was mutated, truncated or made of random bytes.

    cargo xtask fmu && python3 scripts/fuzz_fmi2.py est|gait SEED N

It unzips target/fmu/{ZuptEstimator,GaitSim}.fmu into a temporary directory first.
"""
import os
import tempfile
import zipfile
import ctypes as C, random, sys, re, os
which=sys.argv[1]; seed=int(sys.argv[2]); n=int(sys.argv[3])
d={'est':('est','ZuptEstimator'),'gait':('gait','GaitSim')}[which]
ROOT=os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
UNZ=tempfile.mkdtemp(prefix='zupt-fmi-fuzz-')
zipfile.ZipFile(os.path.join(ROOT,'target','fmu',d[1]+'.fmu')).extractall(os.path.join(UNZ,d[0]))
lib=C.CDLL(os.path.join(UNZ,d[0],'binaries','linux64',d[1]+'.so'))
md=open(os.path.join(UNZ,d[0],'modelDescription.xml')).read()
guid=re.search(r'guid="([^"]*)"',md).group(1)
vars=re.findall(r'<ScalarVariable[^>]*valueReference="(\d+)"[^>]*>\s*<(Real|Integer|Boolean|String|Enumeration)',md)
vrs={t:[int(v) for v,tt in vars if tt==t] for t in ('Real','Integer','Boolean','String','Enumeration')}
vrs['Integer']+=vrs['Enumeration']
LOGF=C.CFUNCTYPE(None, C.c_void_p, C.c_char_p, C.c_int, C.c_char_p, C.c_char_p)
@LOGF
def logger(env, name, status, cat, msg): pass
class CB(C.Structure):
    _fields_=[('logger',LOGF),('alloc',C.c_void_p),('free',C.c_void_p),('step',C.c_void_p),('env',C.c_void_p)]
libc=C.CDLL('libc.so.6')
cb=CB(logger, C.cast(libc.calloc,C.c_void_p), C.cast(libc.free,C.c_void_p), None, None)
lib.fmi2Instantiate.restype=C.c_void_p
lib.fmi2Instantiate.argtypes=[C.c_char_p,C.c_int,C.c_char_p,C.c_char_p,C.POINTER(CB),C.c_int,C.c_int]
uri=('file://'+os.path.join(UNZ,d[0],'resources')).encode()
random.seed(seed)
def rnd_real():
    return random.choice([0.0,1.0,-1.0,1e308,-1e308,float('nan'),float('inf'),-float('inf'),5e-324,random.uniform(-100,100),random.uniform(-1e6,1e6),0.004,1e-9,3.0,7.0])
def rnd_vr(t):
    pool=vrs[t]
    return random.choice(pool) if pool and random.random()<0.9 else random.choice([0,1,2**31,4294967295,99999,random.randrange(200)])
for it in range(n):
    c=lib.fmi2Instantiate(b'x', 1, guid.encode() if random.random()<0.97 else b'bad', uri if random.random()<0.95 else None, C.byref(cb), 0, random.choice([0,1]))
    if not c: continue
    c=C.c_void_p(c)
    states=[]
    if random.random()<0.6:
        lib.fmi2SetupExperiment(c, 0, C.c_double(0.0), C.c_double(0.0), 0, C.c_double(0.0)); lib.fmi2EnterInitializationMode(c); lib.fmi2ExitInitializationMode(c)
    for k in range(random.randint(1,60)):
        op=random.randrange(16)
        if op==0: lib.fmi2SetupExperiment(c, C.c_int(random.choice([0,1])), C.c_double(rnd_real()), C.c_double(rnd_real()), C.c_int(random.choice([0,1])), C.c_double(rnd_real()))
        elif op==1: lib.fmi2EnterInitializationMode(c)
        elif op==2: lib.fmi2ExitInitializationMode(c)
        elif op==3 or op==4:
            m=random.randint(0,5); a=(C.c_uint*max(m,1))(*[rnd_vr('Real') for _ in range(m)]); v=(C.c_double*max(m,1))(*[rnd_real() for _ in range(max(m,1))])
            (lib.fmi2SetReal if op==3 else lib.fmi2GetReal)(c,a,C.c_size_t(m),v)
        elif op==5:
            m=random.randint(0,3); a=(C.c_uint*max(m,1))(*[rnd_vr('Integer') for _ in range(m)]); v=(C.c_int*max(m,1))(*[random.choice([0,1,-1,7,99,2**31-1,-2**31,3]) for _ in range(max(m,1))])
            random.choice([lib.fmi2SetInteger,lib.fmi2GetInteger])(c,a,C.c_size_t(m),v)
        elif op==6:
            m=random.randint(0,3); a=(C.c_uint*max(m,1))(*[rnd_vr('Boolean') for _ in range(m)]); v=(C.c_int*max(m,1))(*[random.choice([0,1,2,-1]) for _ in range(max(m,1))])
            random.choice([lib.fmi2SetBoolean,lib.fmi2GetBoolean])(c,a,C.c_size_t(m),v)
        elif op==7:
            m=random.randint(0,2); a=(C.c_uint*max(m,1))(*[rnd_vr('String') for _ in range(m)])
            if random.random()<0.5:
                v=(C.c_char_p*max(m,1))(*[random.choice([b'',b'x',b'\xff\xfe',b'a'*5000,b'bmi085',b'ideal',b'straight']) for _ in range(max(m,1))])
                lib.fmi2SetString(c,a,C.c_size_t(m),v)
            else:
                v=(C.c_char_p*max(m,1))(); lib.fmi2GetString(c,a,C.c_size_t(m),v)
        elif op==8 or op==9 or op==10:
            lib.fmi2DoStep(c, C.c_double(random.choice([0.0,0.004,rnd_real(),random.uniform(0,50)])), C.c_double(random.choice([0.004,0.01,rnd_real(),1.0,100.0])), C.c_int(random.choice([0,1])))
        elif op==11:
            s=C.c_void_p(); 
            if lib.fmi2GetFMUstate(c, C.byref(s))==0 and s.value: states.append(s)
        elif op==12 and states:
            lib.fmi2SetFMUstate(c, random.choice(states))
        elif op==13:
            if states and random.random()<0.5:
                s=random.choice(states); sz=C.c_size_t(); 
                if lib.fmi2SerializedFMUstateSize(c, s, C.byref(sz))==0 and sz.value<10**7:
                    buf=(C.c_char*sz.value)(); lib.fmi2SerializeFMUstate(c, s, buf, sz)
                    b=bytearray(buf.raw)
                    for _ in range(random.randint(0,4)):
                        if b: b[random.randrange(len(b))]=random.randrange(256)
                    if random.random()<0.3: b=b[:random.randrange(len(b)+1)]
                    nb=(C.c_char*max(len(b),1)).from_buffer_copy(bytes(b) or b'\0'); ns=C.c_void_p()
                    if lib.fmi2DeSerializeFMUstate(c, nb, C.c_size_t(len(b)), C.byref(ns))==0 and ns.value:
                        states.append(ns)
            else:
                b=bytes(random.randrange(256) for _ in range(random.randint(0,300))); nb=(C.c_char*max(len(b),1)).from_buffer_copy(b or b'\0'); ns=C.c_void_p()
                if lib.fmi2DeSerializeFMUstate(c, nb, C.c_size_t(len(b)), C.byref(ns))==0 and ns.value: states.append(ns)
        elif op==14: random.choice([lib.fmi2Reset, lib.fmi2Terminate, lib.fmi2CancelStep])(c)
        elif op==15:
            st=C.c_int(); lib.fmi2GetStatus(c, C.c_int(random.randrange(-1,6)), C.byref(st)); r=C.c_double(); lib.fmi2GetRealStatus(c, C.c_int(random.randrange(-1,6)), C.byref(r)); b=C.c_int(); lib.fmi2GetBooleanStatus(c, C.c_int(random.randrange(-1,6)), C.byref(b))
    for s in states: lib.fmi2FreeFMUstate(c, C.byref(s))
    lib.fmi2FreeInstance(c)
print('ok', which, seed, n)
