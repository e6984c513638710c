"""Random FMI 3.0 call sequences against the FMUs' shared libraries (ctypes): every call must
return a status, never crash or hang the host, whatever the order, the value references, the
array lengths, the values (NaN, infinities, huge, denormal), the step sizes, a wrong
instantiation token, the interfaces and functions the FMU does not provide, or a serialized
state that was mutated, truncated or made of random bytes.

    cargo xtask fmu && python3 scripts/fuzz_fmi3.py est|gait SEED N

It unzips target/fmu/fmi3/{ZuptEstimator,GaitSim}.fmu into a temporary directory first. A
status outside fmi3OK..fmi3Fatal, or a NULL where a state was promised, stops the run with the
case's seed, iteration and call.
"""
import ctypes as C
import os
import random
import re
import sys
import tempfile
import zipfile

which, seed, n = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
name = {'est': 'ZuptEstimator', 'gait': 'GaitSim'}[which]
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
UNZ = tempfile.mkdtemp(prefix='zupt-fmi3-fuzz-')
zipfile.ZipFile(os.path.join(ROOT, 'target', 'fmu', 'fmi3', name + '.fmu')).extractall(UNZ)
lib = C.CDLL(os.path.join(UNZ, 'binaries', 'x86_64-linux', name + '.so'))
md = open(os.path.join(UNZ, 'modelDescription.xml')).read()
token = re.search(r'instantiationToken="([^"]*)"', md).group(1)
vars = re.findall(r'<(Float64|Int32|Int64|Boolean|Enumeration)\s[^>]*valueReference="(\d+)"', md)
vrs = {t: [int(v) for tt, v in vars if tt == t] for t in ('Float64', 'Int32', 'Int64', 'Boolean', 'Enumeration')}
vrs['Int64'] += vrs['Enumeration']

LOG = C.CFUNCTYPE(None, C.c_void_p, C.c_int, C.c_char_p, C.c_char_p)


@LOG
def logger(env, status, cat, msg):
    pass


P, B, D, SZ, U32 = C.c_void_p, C.c_uint8, C.c_double, C.c_size_t, C.c_uint32
lib.fmi3InstantiateCoSimulation.restype = P
lib.fmi3InstantiateCoSimulation.argtypes = [C.c_char_p, C.c_char_p, C.c_char_p, B, B, B, B, P, SZ, P, LOG, P]
lib.fmi3InstantiateModelExchange.restype = P
lib.fmi3InstantiateModelExchange.argtypes = [C.c_char_p, C.c_char_p, C.c_char_p, B, B, P, LOG]
lib.fmi3EnterInitializationMode.argtypes = [P, B, D, D, B, D]
lib.fmi3DoStep.argtypes = [P, D, D, B, P, P, P, P]
for f in ('fmi3ExitInitializationMode', 'fmi3Terminate', 'fmi3Reset', 'fmi3EnterEventMode',
          'fmi3EnterStepMode', 'fmi3EnterConfigurationMode', 'fmi3ExitConfigurationMode',
          'fmi3EvaluateDiscreteStates', 'fmi3EnterContinuousTimeMode'):
    getattr(lib, f).argtypes = [P]
lib.fmi3SetDebugLogging.argtypes = [P, B, SZ, P]
for f in ('fmi3GetFMUState', 'fmi3FreeFMUState'):
    getattr(lib, f).argtypes = [P, P]
lib.fmi3SetFMUState.argtypes = [P, P]
lib.fmi3SerializedFMUStateSize.argtypes = [P, P, P]
lib.fmi3SerializeFMUState.argtypes = [P, P, P, SZ]
lib.fmi3DeserializeFMUState.argtypes = [P, P, SZ, P]
TYPES = {'Float64': C.c_double, 'Int32': C.c_int32, 'Int64': C.c_int64, 'Boolean': C.c_uint8}
for t, ct in TYPES.items():
    for op in ('Get', 'Set'):
        getattr(lib, f'fmi3{op}{t}').argtypes = [P, P, SZ, P, SZ]
for f in ('fmi3GetFloat32', 'fmi3GetUInt8', 'fmi3GetUInt64', 'fmi3GetString',
          'fmi3SetFloat32', 'fmi3SetUInt8', 'fmi3SetUInt64', 'fmi3SetString'):
    getattr(lib, f).argtypes = [P, P, SZ, P, SZ]
random.seed(seed)
uri = ('file://' + os.path.join(UNZ, 'resources') + '/').encode()


def real():
    return random.choice([0.0, 1.0, -1.0, 1e308, -1e308, float('nan'), float('inf'), -float('inf'), 5e-324,
                          random.uniform(-100, 100), random.uniform(-1e6, 1e6), 0.004, 1e-9, 3.0, 7.0])


def integer(bits):
    return random.choice([0, 1, -1, 2, 3, 7, 99, 2 ** (bits - 1) - 1, -2 ** (bits - 1)])


def vr(t):
    pool = vrs[t]
    if pool and random.random() < 0.85:
        return random.choice(pool)
    return random.choice([1000, 0, 1, 2 ** 31, 4294967295, 99999, random.randrange(200)])


seen = {}


def check(s, where):
    if s not in range(0, 5):
        sys.exit(f'seed {seed}: {where} returned status {s}')
    op = where.split(' op ')[-1]
    seen[(op, s)] = seen.get((op, s), 0) + 1
    return s


for it in range(n):
    if random.random() < 0.03:
        if lib.fmi3InstantiateModelExchange(b'x', token.encode(), uri, 0, 0, None, logger):
            sys.exit(f'seed {seed}: iteration {it}: a Model Exchange instance from a Co-Simulation FMU')
    c = lib.fmi3InstantiateCoSimulation(
        b'x', token.encode() if random.random() < 0.97 else random.choice([b'bad', b'', None]),
        uri if random.random() < 0.95 else None, 0, random.choice([0, 1]),
        0 if random.random() < 0.97 else 1, random.choice([0, 1]), None, 0, None, logger, None)
    if not c:
        continue
    c = C.c_void_p(c)
    states = []
    if random.random() < 0.6:
        lib.fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0)
        lib.fmi3ExitInitializationMode(c)
    for k in range(random.randint(1, 60)):
        op = random.randrange(17)
        where = f'iteration {it} call {k} op {op}'
        if op == 0:
            check(lib.fmi3EnterInitializationMode(c, random.choice([0, 1]), real(), real(), random.choice([0, 1]), real()), where)
        elif op == 1:
            check(lib.fmi3ExitInitializationMode(c), where)
        elif op in (2, 3, 4, 5):
            t = random.choice(list(TYPES))
            m = random.randint(0, 5)
            nv = m if random.random() < 0.9 else random.randint(0, 6)
            a = (C.c_uint32 * max(m, 1))(*[vr(t) for _ in range(m)])
            ct = TYPES[t]
            if t == 'Float64':
                vals = [real() for _ in range(max(nv, 1))]
            elif t == 'Boolean':
                vals = [random.choice([0, 1, 2, 255]) for _ in range(max(nv, 1))]
            else:
                vals = [integer(32 if t == 'Int32' else 64) for _ in range(max(nv, 1))]
            v = (ct * max(nv, 1))(*vals)
            fn = getattr(lib, f"fmi3{'Set' if op in (2, 3) else 'Get'}{t}")
            null = random.random() < 0.03
            check(fn(c, None if null else a, m, v, nv), where)
        elif op in (6, 7, 8):
            h = random.choice([0.004, 0.01, real(), 1.0, 100.0, -0.004])
            t0 = random.choice([0.0, 0.004, real(), random.uniform(0, 50)])
            outs = [C.c_uint8(), C.c_uint8(), C.c_uint8(), C.c_double()]
            ptrs = [C.byref(x) for x in outs]
            if random.random() < 0.03:
                ptrs[random.randrange(4)] = None
            check(lib.fmi3DoStep(c, t0, h, random.choice([0, 1]), *ptrs), where)
        elif op == 9:
            s = C.c_void_p()
            if check(lib.fmi3GetFMUState(c, C.byref(s)), where) == 0:
                if not s.value:
                    sys.exit(f'seed {seed}: {where}: fmi3GetFMUState OK with a NULL state')
                states.append(s)
        elif op == 10 and states:
            check(lib.fmi3SetFMUState(c, random.choice(states)), where)
        elif op == 11:
            if states and random.random() < 0.5:
                s = random.choice(states)
                sz = C.c_size_t()
                if lib.fmi3SerializedFMUStateSize(c, s, C.byref(sz)) == 0 and sz.value < 10 ** 7:
                    buf = (C.c_uint8 * max(sz.value, 1))()
                    check(lib.fmi3SerializeFMUState(c, s, buf, sz.value), where)
                    b = bytearray(bytes(buf)[:sz.value])
                    for _ in range(random.randint(0, 4)):
                        if b:
                            b[random.randrange(len(b))] = random.randrange(256)
                    if random.random() < 0.3:
                        b = b[:random.randrange(len(b) + 1)]
                    nb = (C.c_uint8 * max(len(b), 1)).from_buffer_copy(bytes(b) or b'\0')
                    ns = C.c_void_p()
                    if check(lib.fmi3DeserializeFMUState(c, nb, len(b), C.byref(ns)), where) == 0 and ns.value:
                        states.append(ns)
            else:
                b = bytes(random.randrange(256) for _ in range(random.randint(0, 300)))
                nb = (C.c_uint8 * max(len(b), 1)).from_buffer_copy(b or b'\0')
                ns = C.c_void_p()
                if check(lib.fmi3DeserializeFMUState(c, nb, len(b), C.byref(ns)), where) == 0 and ns.value:
                    states.append(ns)
        elif op == 12:
            check(random.choice([lib.fmi3Reset, lib.fmi3Terminate])(c), where)
        elif op == 13:
            f = random.choice(['fmi3EnterEventMode', 'fmi3EnterStepMode', 'fmi3EnterConfigurationMode',
                               'fmi3ExitConfigurationMode', 'fmi3EvaluateDiscreteStates', 'fmi3EnterContinuousTimeMode'])
            check(getattr(lib, f)(c), where)
        elif op == 14:
            f = random.choice(['fmi3GetFloat32', 'fmi3GetUInt8', 'fmi3GetUInt64', 'fmi3GetString',
                               'fmi3SetFloat32', 'fmi3SetUInt8', 'fmi3SetUInt64', 'fmi3SetString'])
            m = random.randint(0, 2)
            a = (C.c_uint32 * max(m, 1))(*[random.randrange(200) for _ in range(m)])
            v = (C.c_uint64 * 4)()
            check(getattr(lib, f)(c, a, m, v, m), where)
        elif op == 15:
            cats = [random.choice([b'logStatusError', b'logAll', b'', b'\xff', b'nonsense']) for _ in range(random.randint(0, 3))]
            arr = (C.c_char_p * max(len(cats), 1))(*cats)
            check(lib.fmi3SetDebugLogging(c, random.choice([0, 1]), len(cats), None if random.random() < 0.05 else arr), where)
        elif op == 16 and states:
            s = states.pop(random.randrange(len(states)))
            check(lib.fmi3FreeFMUState(c, C.byref(s)), where)
    for s in states:
        lib.fmi3FreeFMUState(c, C.byref(s))
    lib.fmi3FreeInstance(c)
ok = sum(v for (o, st), v in seen.items() if st == 0)
print('ok', which, seed, n, f'({sum(seen.values())} checked calls, {ok} returned fmi3OK;',
      'ops that returned OK:', ' '.join(sorted({o for (o, st) in seen if st == 0}, key=int)) + ')')
