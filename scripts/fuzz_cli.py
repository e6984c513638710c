"""Random flags, experiment TOMLs and IMU TOMLs through the release binary's `zupt simulate`
and `zupt montecarlo` (also the walk library, `--walk-cache`: damaged and cut entries, a
directory of other files, a file, the output directory; stairs, corridor, multi-rate
physics, mounting tilts): every case must end with a result or an error (exit 0, 1 or 2) within
the time limit, never a panic, an abort, a signal or a hang. Values come from a pool of edge
cases (0, negative, huge, NaN, infinities, empty, malformed lists, unknown names); sizes that
would run for long must be refused before anything runs.

    cargo build --release && python3 scripts/fuzz_cli.py SEED N

A failing case is printed with its command line and kept (with its TOML files) in the work
directory that the output names. Timeouts are failures too: a bounded job on this simulator
(at most a few strides, one or two trials) ends in seconds.
"""
import os
import random
import shutil
import subprocess
import sys
import tempfile

seed, n = int(sys.argv[1]), int(sys.argv[2])
random.seed(seed)
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
zupt = os.path.join(ROOT, 'target', 'release', 'zupt')
WORK = tempfile.mkdtemp(prefix='zupt-fuzz-cli-')
LIMIT_S = 120

EDGE = ['0', '-1', '1', '2', '0.5', '1e9', '1e308', 'nan', 'inf', '-inf', '', 'abc', '1,2', '1,,2',
        '99999999999999999999', '-0', '1e-320', '3', '0.999', '4.5']


def edge():
    return random.choice(EDGE)


def toml_value():
    return random.choice(['0', '-1', '1', '2', '0.5', '1e9', '1e308', 'nan', 'inf', '-inf', '"x"', '""',
                          '[]', '[1]', '[nan]', '[1e308, -1e308]', 'true', '{}', '[0.5, 0.5]', '3',
                          '100000', '"straight"', '"bmi085"', '"average"', '{ fir = [] }',
                          '{ fir = [nan] }', '{ fir = [1.0, 2.0] }'])


def imu_toml(path):
    lines = [f'preset = "{random.choice(["bmi085", "ideal", "adis16465-2", "3dm-gx2", "nope"])}"']
    top = ['internal_rate_hz', 'output_rate_hz', 'decimation', 'g_sensitivity', 'name', 'bogus']
    for _ in range(random.randint(0, 3)):
        lines.append(f'{random.choice(top)} = {toml_value()}')
    for tri in ('acc', 'gyro'):
        if random.random() < 0.6:
            lines.append(f'[{tri}]')
            for _ in range(random.randint(1, 4)):
                k = random.choice(['range', 'lsb', 'bandwidth_hz', 'noise_density', 'turn_on_bias',
                                   'random_walk_density', 'gm_sigma', 'gm_tau_s', 'scale_factor',
                                   'misalignment_rad', 'bias_instability', 'bias_instability_tau_s', 'nope'])
                lines.append(f'{k} = {toml_value()}')
    if random.random() < 0.3:
        lines.append('[effects]')
        lines.append(f'{random.choice(["white_noise", "saturation", "low_pass", "nope"])} = {random.choice(["true", "false", "1"])}')
    open(path, 'w').write('\n'.join(lines) + '\n')


def experiment_toml(path):
    keys = ['trials', 'variants', 'imu', 'harshness', 'rate_hz', 'scenario', 'seed', 'stance', 'smooth',
            'detector_threshold', 'walks', 'filter_noise', 'gait', 'speed_m_s', 'foot_motion', 'nope']
    lines = ['trials = 1', 'variants = [1]', 'scenario_params = { strides = 2 }']
    for _ in range(random.randint(1, 4)):
        k = random.choice(keys)
        lines = [l for l in lines if not l.startswith(k + ' ')]
        lines.append(f'{k} = {toml_value()}')
    if random.random() < 0.4:
        lines = [l for l in lines if not l.startswith('scenario_params')]
        sk = random.choice(['strides', 'rectangle_m', 'checkpoint_pause_s', 'loop_radius_m',
                            'random_turn_deg', 'random_length_spread', 'nope'])
        lines.append(f'scenario_params = {{ strides = 2, {sk} = {toml_value()} }}'.replace('strides = 2, strides', 'strides'))
    open(path, 'w').write('\n'.join(lines) + '\n')


def imu_arg(case):
    if random.random() < 0.3:
        p = os.path.join(case, 'imu.toml')
        imu_toml(p)
        return p
    return random.choice(['ideal', 'bmi085', 'adis16465-2', '3dm-gx2', 'nope', '', 'bmi085,ideal'])


# One walk library shared by the cases, damaged now and then.
LIBRARY = os.path.join(WORK, 'walks')


def walk_cache(case):
    """A walk library: the shared one (some entry damaged or cut short, at random), a new one,
    a directory of other files, a file, or the output directory itself."""
    kind = random.randrange(5)
    if kind == 0:
        entries = [e for e in os.listdir(LIBRARY) if e.endswith('.walk')] if os.path.isdir(LIBRARY) else []
        if entries and random.random() < 0.5:
            e = os.path.join(LIBRARY, random.choice(entries))
            b = bytearray(open(e, 'rb').read())
            if random.random() < 0.5:
                b[random.randrange(len(b))] ^= 1 << random.randrange(8)
            else:
                b = b[:random.randrange(len(b))]
            open(e, 'wb').write(b)
        return LIBRARY
    if kind == 1:
        return os.path.join(case, 'new-walks')
    if kind == 2:
        d = os.path.join(case, 'mine')
        os.makedirs(d, exist_ok=True)
        open(os.path.join(d, 'notes.txt'), 'w').write('keep')
        return d
    if kind == 3:
        f = os.path.join(case, 'a-file')
        open(f, 'w').write('keep')
        return f
    return os.path.join(case, 'mc')


def simulate_case(case):
    a = [zupt, 'simulate', '--out', os.path.join(case, 'out'), '--strides', random.choice(['1', '2', '3'])]
    flags = {'--scenario': lambda: random.choice(['straight', 'rectangle', 'figure8', 'random', 'nope', '']),
             '--imu': lambda: imu_arg(case), '--harshness': edge, '--rate': edge, '--seed': edge,
             '--strides': edge, '--speed': edge, '--gait': lambda: random.choice(['walk', 'run', 'hop']),
             '--foot-motion': lambda: random.choice(['planar', 'natural', 'x']),
             '--physics': lambda: random.choice(['single', 'multi-rate', 'x']),
             '--mount-tilt': lambda: random.choice(['0,30,0', '0,0', 'nan,0,0', '0,95,0', '1e9,0,0', '']),
             '--riser': edge, '--steps': edge}
    for f in random.sample(list(flags), random.randint(0, 4)):
        a += [f, flags[f]()]
    if random.random() < 0.2:
        a += ['--scenario', random.choice(['stairs', 'corridor'])]
    elif '--scenario' not in a or a[a.index('--scenario') + 1] in ('rectangle', 'figure8'):
        a += ['--scenario', 'straight']  # the long scenarios: one flag each, kept short
    return a


def montecarlo_case(case):
    a = [zupt, 'montecarlo', '--out', os.path.join(case, 'mc'), '--trials', '1', '--variants', '1']
    flags = {'--trials': lambda: random.choice(['0', '-1', '2', '1e9', 'abc', '99999999999999999999', '3']),
             '--variants': lambda: random.choice(['0', '8', '', '1,,2', '1,5', '7', '1,1']),
             '--imu': lambda: imu_arg(case), '--harshness': edge, '--rate': edge, '--speed': edge,
             '--gait': lambda: random.choice(['walk', 'run', 'x']),
             '--foot-motion': lambda: random.choice(['planar', 'natural', 'x']),
             '--scenario': lambda: random.choice(['straight', 'random', 'nope']), '--seed': edge,
             '--stance': lambda: random.choice(['adaptive', 'shoe', 'truth', 'x']),
             '--filter-noise': lambda: random.choice(['openshoe', 'matched', 'matched-clipping', 'x']),
             '--walks': edge, '--noise-seeds': edge,
             '--shard': lambda: random.choice(['0/1', '1/2', '2/2', '0/0', 'a/b', '3/2', '1/99999999999']),
             '--tune-trials': edge,
             '--physics': lambda: random.choice(['single', 'multi-rate', 'x']),
             '--walk-cache': lambda: walk_cache(case)}
    for f in random.sample(list(flags), random.randint(0, 4)):
        a += [f, flags[f]()]
    if random.random() < 0.3:
        p = os.path.join(case, 'experiment.toml')
        experiment_toml(p)
        a += ['--config', p]
    for f in ('--smooth', '--tune-threshold', '--force'):
        if random.random() < 0.1:
            a.append(f)
    if '--tune-threshold' in a and '--tune-trials' not in a:
        a += ['--tune-trials', '1']  # its default, 8 walks × 9 grid points, takes a minute
    return a


failures = 0
codes = {}
for k in range(n):
    case = os.path.join(WORK, f'case{k}')
    os.makedirs(case)
    a = simulate_case(case) if random.random() < 0.5 else montecarlo_case(case)
    try:
        r = subprocess.run(a, capture_output=True, timeout=LIMIT_S)
        bad = r.returncode not in (0, 1, 2) or b'panicked' in r.stderr or b'RUST_BACKTRACE' in r.stderr
        why = f'exit {r.returncode}: {r.stderr.decode(errors="replace")[-400:]}'
        codes[r.returncode] = codes.get(r.returncode, 0) + 1
    except subprocess.TimeoutExpired:
        bad, why = True, f'no answer within {LIMIT_S} s'
    if bad:
        failures += 1
        print(f'FAIL case {k}: {" ".join(repr(x) if (not x or " " in x) else x for x in a[1:])}\n  {why}')
    else:
        # a file or a directory of other files given as the walk library must be left as it was
        for kept in (os.path.join(case, 'a-file'), os.path.join(case, 'mine', 'notes.txt')):
            if os.path.exists(kept) and open(kept).read() != 'keep':
                failures += 1
                print(f'FAIL case {k}: {kept} was changed')
        shutil.rmtree(case, ignore_errors=True)
print(f'{"ok" if failures == 0 else "FAILED"} seed {seed}, {n} cases, exit codes {dict(sorted(codes.items()))}, '
      f'{failures} failures (work directory {WORK})')
sys.exit(1 if failures else 0)
