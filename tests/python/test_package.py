"""The Python package `zupt` (the wheel built by scripts/test.sh): the CLI's results bit for
bit, samples from memory, gaitmap-style DataFrames, errors and warnings as Python's."""
import json
import pathlib
import subprocess
import warnings

import numpy as np
import pytest

import zupt
from conftest import OPENSHOE, ROOT, ZUPT

PYSHOE = ROOT.parent / "shared" / "data" / "pyshoe-vicon" / "2017-11-22-11-23-25.csv"


def cli(path, tmp_path, *args):
    """`zupt run --summary-json --output` of the release binary: (trajectory rows, summary)."""
    out = tmp_path / "t.csv"
    p = subprocess.run(
        [str(ZUPT), "run", "--input", str(path), "--summary-json", "--output", str(out), *args],
        capture_output=True,
        text=True,
        check=True,
    )
    rows = np.loadtxt(out, delimiter=",", skiprows=1, ndmin=2)
    return rows, json.loads(p.stdout)


def as_rows(traj):
    return np.column_stack([traj[c] for c in zupt.TRAJECTORY_COLUMNS])


@pytest.mark.parametrize(
    "path,args,kw",
    [
        (OPENSHOE, [], {}),
        (OPENSHOE, ["--variant", "1", "--stance", "shoe", "--threshold", "3e4"],
         dict(variant=1, stance="shoe", threshold=3e4)),
        (PYSHOE, ["--smooth", "--variant", "4"], dict(smooth=True, variant=4)),
        (OPENSHOE, ["--gyro-bias", "stand"], dict(gyro_bias="stand")),
        (PYSHOE, ["--gyro-bias", "stand", "--smooth"], dict(gyro_bias="stand", smooth=True)),
    ],
)
def test_run_is_the_cli_bit_for_bit(path, args, kw, tmp_path):
    rows, summary = cli(path, tmp_path, *args)
    r = zupt.run(path, **kw)
    got = as_rows(r.trajectory)
    assert got.shape == rows.shape
    # The CSV's numbers are shortest round-trip: equal floats, not close ones.
    assert np.array_equal(got, rows)
    assert r.summary == summary
    assert len(r.strides) == summary["strides"]["count"]


XSENS = ROOT.parent / "shared" / "data" / "xsens-mtw"


def test_run_feet_is_the_cli_both_feet(tmp_path):
    """``zupt.run_feet`` gives each foot's summary and track of ``zupt run --input L --input R``
    (the release binary), from two files or a directory of the pair; a swapped pair is an
    error with the CLI's message."""
    left, right = XSENS / "1-4_lf.txt", XSENS / "1-4_rf.txt"
    out = tmp_path / "t.csv"
    p = subprocess.run([str(ZUPT), "run", "--input", str(left), "--input", str(right),
                        "--summary-json", "--output", str(out)],
                       capture_output=True, text=True, check=True)
    both = json.loads(p.stdout)
    pair = tmp_path / "walk"
    pair.mkdir()
    for f in (left, right):
        (pair / f.name).write_bytes(f.read_bytes())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", zupt.ZuptWarning)
        for r in (zupt.run_feet(left, right), zupt.run_feet(pair)):
            assert sorted(r) == ["left", "right"]
            for foot in ("left", "right"):
                assert r[foot].summary == both[foot], foot
                rows = np.loadtxt(tmp_path / f"t_{foot}.csv", delimiter=",", skiprows=1, ndmin=2)
                assert np.array_equal(as_rows(r[foot].trajectory), rows), foot
    with pytest.raises(zupt.ZuptError, match="swap them"):
        zupt.run_feet(right, left)
    # Walk 10-3: the feet's stance counts disagree (16 against 18), and the right foot's
    # summary gains the CLI's cross-foot warning, also issued as ZuptWarning.
    left, right = XSENS / "10-3_lf.txt", XSENS / "10-3_rf.txt"
    p = subprocess.run([str(ZUPT), "run", "--input", str(left), "--input", str(right),
                        "--summary-json"], capture_output=True, text=True, check=True)
    both = json.loads(p.stdout)
    with warnings.catch_warnings(record=True) as seen:
        warnings.simplefilter("always", zupt.ZuptWarning)
        r = zupt.run_feet(left, right)
    for foot in ("left", "right"):
        assert r[foot].summary == both[foot], foot
    w = both["right"]["warnings"][-1]
    assert w.startswith("the right foot has 16 stance phases") and w in r["right"].warnings
    assert any(str(x.message) == w for x in seen)


def test_samples_in_memory_are_the_file(tmp_path):
    data = np.loadtxt(PYSHOE, delimiter=",", skiprows=1, usecols=range(7))
    path = tmp_path / "walk.csv"
    with open(path, "w") as f:
        f.write("t_s,ax,ay,az,gx,gy,gz\n")
        for row in data:
            f.write(",".join(repr(float(x)) for x in row) + "\n")
    rows, summary = cli(path, tmp_path)
    r = zupt.run({"t_s": data[:, 0], "acc": data[:, 1:4], "gyro": data[:, 4:7]})
    assert np.array_equal(as_rows(r.trajectory), rows)
    assert r.summary == summary


def test_a_gaitmap_dataframe_is_read_in_degrees_per_second():
    pd = pytest.importorskip("pandas")
    data = np.loadtxt(PYSHOE, delimiter=",", skiprows=1, usecols=range(7))
    df = pd.DataFrame(
        {
            "acc_x": data[:, 1], "acc_y": data[:, 2], "acc_z": data[:, 3],
            "gyr_x": np.degrees(data[:, 4]), "gyr_y": np.degrees(data[:, 5]),
            "gyr_z": np.degrees(data[:, 6]),
        }
    )
    r = zupt.run(df, rate_hz=200.0)
    rad = zupt.run({"t_s": np.arange(len(data)) / 200.0, "acc": data[:, 1:4], "gyro": data[:, 4:7]})
    assert len(r.trajectory) == len(data)
    # Degrees converted back are the radians to the last bit or two: the tracks agree to µm.
    d = np.abs(as_rows(r.trajectory)[:, 1:4] - as_rows(rad.trajectory)[:, 1:4]).max()
    assert d < 1e-6, d
    assert isinstance(r.to_pandas(), pd.DataFrame)
    with pytest.raises(ValueError, match="rate_hz"):
        zupt.run(df)


def test_errors_and_warnings_are_pythons(tmp_path):
    with pytest.raises(zupt.InputError, match="No such file"):
        zupt.run(tmp_path / "missing.csv")
    bad = tmp_path / "bad.csv"
    bad.write_text("t_s,ax,ay,az,gx,gy,gz\n0,0,0,-9.8,0,0,0\n0.01,0,nan,-9.8,0,0,0\n")
    with pytest.raises(zupt.InputError, match=r"bad.csv:3"):
        zupt.run(bad)
    cfg = tmp_path / "c.toml"
    cfg.write_text("[detector]\nwindow = 3.5\n")
    with pytest.raises(zupt.ConfigError, match=r"c.toml:2.*detector.window"):
        zupt.run(OPENSHOE, config=cfg)
    with pytest.raises(ValueError, match="stance"):
        zupt.run(OPENSHOE, stance="nope")
    # A detector that finds no stance: the run's warnings arrive through `warnings`.
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        r = zupt.run(OPENSHOE, variant=1, stance="shoe", threshold=1e-3)
    assert r.warnings and any(issubclass(x.category, zupt.ZuptWarning) for x in w)
    assert issubclass(zupt.InputError, zupt.ZuptError)


def test_read_gives_the_samples_the_estimator_sees():
    rec = zupt.read(PYSHOE)
    data = np.loadtxt(PYSHOE, delimiter=",", skiprows=1, usecols=range(7))
    assert len(rec.imu) == len(data)
    assert np.array_equal(rec.imu["t_s"], data[:, 0])
    assert rec.truth is not None and rec.truth.shape == (len(data), 3)
    assert rec.stance is not None and rec.stance.dtype == bool


def test_read_says_what_it_filled(tmp_path):
    """Lost samples filled on the stamps' period are a warning of `zupt.read` too, as of
    `zupt run`: the filled samples are in `imu`, and nothing is filled silently."""
    rows = ["t_s,ax,ay,az,gx,gy,gz"]
    stamps = [k * 0.01 for k in range(40)] + [0.43 + k * 0.01 for k in range(20)]
    rows += [f"{t:.2f},0.1,0,-9.8,0,0,0" for t in stamps]
    path = tmp_path / "lost.csv"
    path.write_text("\n".join(rows) + "\n")
    with pytest.warns(zupt.ZuptWarning, match="3 samples lost in 1 gaps"):
        rec = zupt.read(path)
    assert len(rec.imu) == 63
    assert any("3 samples lost" in w for w in rec.warnings)


def test_navigator_is_the_engine_sample_by_sample(tmp_path):
    # A fixed sample period in the configuration: both paths run the same Config.
    cfg = tmp_path / "p.toml"
    cfg.write_text("sample_period_s = 0.005\n")
    rec = zupt.read(PYSHOE)
    acc = np.column_stack([rec.imu[c] for c in ("ax", "ay", "az")])
    gyr = np.column_stack([rec.imu[c] for c in ("gx", "gy", "gz")])
    whole = zupt.run({"t_s": rec.imu["t_s"], "acc": acc, "gyro": gyr}, config=cfg)
    nav = zupt.Navigator(rate_hz=200.0, config=cfg)
    parts = [nav.push(rec.imu["t_s"][k], acc[k], gyr[k]) for k in range(100)]
    parts.append(nav.push_many(rec.imu["t_s"][100:], acc[100:], gyr[100:]))
    parts.append(nav.finish())
    live = np.concatenate(parts)
    assert nav.pushed == len(rec.imu)
    assert np.array_equal(as_rows(live), as_rows(whole.trajectory))


def test_simulate_in_memory_is_zupt_simulate(tmp_path):
    s = zupt.simulate(scenario="straight", strides=3, seed=4)
    d = tmp_path / "sim"
    subprocess.run([str(ZUPT), "simulate", "--scenario", "straight", "--strides", "3",
                    "--seed", "4", "--out", str(d)], check=True, capture_output=True)
    imu = np.loadtxt(d / "imu.csv", delimiter=",", skiprows=1, ndmin=2)
    assert np.array_equal(np.column_stack([s.imu[c] for c in zupt.IMU_COLUMNS]), imu[:, :7])
    assert len(s.truth) == len(s.imu) and len(s.checkpoints) >= 2
    assert s.stance.any() and not s.stance.all()


def test_simulate_multi_rate_and_tilted_is_zupt_simulate(tmp_path):
    """`physics` and `mount_tilt_deg` are the CLI's `--physics` and `--mount-tilt`."""
    s = zupt.simulate(scenario="corridor", strides=2, seed=4, physics="single",
                      mount_tilt_deg=(-5.0, 30.0, 0.0))
    d = tmp_path / "sim"
    subprocess.run([str(ZUPT), "simulate", "--scenario", "corridor", "--strides", "2",
                    "--seed", "4", "--physics", "single", "--mount-tilt", "-5,30,0",
                    "--out", str(d)], check=True, capture_output=True)
    imu = np.loadtxt(d / "imu.csv", delimiter=",", skiprows=1, ndmin=2)
    assert np.array_equal(np.column_stack([s.imu[c] for c in zupt.IMU_COLUMNS]), imu[:, :7])
    with pytest.raises(ValueError):
        zupt.simulate(strides=2, mount_tilt_deg=(0.0, 200.0, 0.0))


def test_fmu_path_names_the_shipped_fmus():
    for kind in ("estimator", "gaitsim"):
        for fmi in (2, 3):
            p = zupt.fmu_path(kind, fmi)
            assert p.exists() and p.suffix == ".fmu"
    with pytest.raises(ValueError):
        zupt.fmu_path("solver", 2)


def test_docstring_examples_run():
    import doctest

    f, n = doctest.testmod(zupt, extraglobs={"zupt": zupt, "np": np})
    assert n > 0 and f == 0


MC_CONFIG = ('trials = 4\nvariants = [1, 4]\nscenario = "straight"\nseed = 11\n'
             '[scenario_params]\nstrides = 3\n')
FILES = ("trials.csv", "summary.csv", "summary.json", "summary.md")


def test_dask_shards_merge_to_the_single_process_run(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    cfg = tmp_path / "mc.toml"
    cfg.write_text(MC_CONFIG)
    one = tmp_path / "one"
    zupt.montecarlo(one, config=cfg)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        dirs = [str(tmp_path / f"shard{i}") for i in range(2)]
        # Both workers fill one walk library at once.
        lib = str(tmp_path / "walks")
        futures = client.map(
            lambda i: zupt.montecarlo(dirs[i], config=str(cfg), shard=(i, 2),
                                      walk_cache=lib) and dirs[i],
            range(2),
        )
        done = client.gather(futures)
    merged = tmp_path / "merged"
    zupt.merge(done, merged)
    for f in FILES:
        assert (one / f).read_bytes() == (merged / f).read_bytes(), f
    # A run in this process reads every walk the workers stored, with the same bytes.
    again = tmp_path / "again"
    zupt.montecarlo(again, config=cfg, walk_cache=pathlib.Path(lib))
    counts = json.loads((again / "run.json").read_text())["walk_cache"]
    assert counts["read"] > 0 and counts["added"] == counts["stale"] == counts["corrupt"] == 0, counts
    for f in FILES:
        assert (one / f).read_bytes() == (again / f).read_bytes(), f
    with pytest.raises(zupt.ZuptError, match="incomplete"):
        zupt.merge(done[:1], tmp_path / "half")


def test_tables_are_the_csv_files(tmp_path):
    """``zupt.tables`` gives ``trials.csv`` and ``summary.csv`` as DataFrames (pandas is in the
    test venv) and as NumPy columns, with the files' rows and values."""
    pd = pytest.importorskip("pandas")
    cfg = tmp_path / "mc.toml"
    cfg.write_text(MC_CONFIG)
    zupt.montecarlo(tmp_path / "mc", config=cfg)
    t = zupt.tables(tmp_path / "mc")
    assert isinstance(t["trials"], pd.DataFrame) and isinstance(t["summary"], pd.DataFrame)
    lines = (tmp_path / "mc" / "trials.csv").read_text().splitlines()
    assert len(t["trials"]) == len(lines) - 1 == 8
    assert list(t["trials"].columns) == lines[0].split(",")
    first = lines[1].split(",")
    assert t["trials"]["pos_rms_m"].iloc[0] == float(first[lines[0].split(",").index("pos_rms_m")])
    assert set(t["trials"]["variant"]) == {1.0, 4.0}
    n = zupt.tables(tmp_path / "mc", pandas=False)
    assert np.array_equal(n["summary"]["mean"], t["summary"]["mean"].to_numpy(), equal_nan=True)
    assert n["summary"]["metric"].dtype.kind == "U"
    with pytest.raises(FileNotFoundError):
        zupt.tables(tmp_path / "nothing")
