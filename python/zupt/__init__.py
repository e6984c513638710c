"""zupt: foot-mounted inertial navigation with zero-velocity updates.

The estimator of Wagner, Kohl and Györfi, "Reevaluation of Algorithmic Basics for ZUPT-Based
Pedestrian Navigation" (IEEE Access 2022), the same engine as the ``zupt`` command line: the
results are the CLI's bit for bit.

Frames and units: the navigation frame is NED (north, east, down; m, m/s), the body frame is
the IMU's; specific force in m/s², angular rate in rad/s, time in s.

>>> import zupt
>>> r = zupt.run("../shared/data/openshoe-100521-44/data_inert.txt")  # doctest: +SKIP
>>> r.summary["samples"]  # doctest: +SKIP
12239
"""

from __future__ import annotations

import json
import os
import warnings as _warnings
from dataclasses import dataclass, field
import pathlib
from typing import Any, Optional, Sequence, Tuple, Union

import numpy as np

from . import _zupt
from ._zupt import ConfigError, EstimatorError, InputError, ZuptError

__all__ = [
    "run",
    "run_feet",
    "read",
    "simulate",
    "montecarlo",
    "merge",
    "tables",
    "Navigator",
    "fmu_path",
    "Recording",
    "Simulation",
    "Result",
    "ZuptError",
    "InputError",
    "ConfigError",
    "EstimatorError",
    "ZuptWarning",
    "TRAJECTORY_COLUMNS",
    "STRIDE_COLUMNS",
]
__version__ = _zupt.__version__

TRAJECTORY_COLUMNS, STRIDE_COLUMNS = (tuple(c) for c in _zupt.columns())
"""Columns of ``Result.trajectory`` (as ``zupt run --output``) and ``Result.strides``
(as ``zupt run --strides``)."""


class ZuptWarning(UserWarning):
    """A warning of a run (the summary's ``warnings``): input that looks wrong, with the fix."""


def _structured(raw, names) -> np.ndarray:
    dtype = np.dtype([(n, "<f8") for n in names])
    if isinstance(raw, bytearray):
        # The extension's own buffer: taken as it is, writable, without a copy.
        return np.frombuffer(raw, dtype=dtype)
    return np.frombuffer(raw, dtype="<f8").copy().view(dtype)


@dataclass
class Result:
    """What a run found.

    ``trajectory``: one row per sample, a NumPy structured array with the trajectory CSV's
    columns (``TRAJECTORY_COLUMNS``: ``t_s``, ``pos_n_m``…, NED in m). ``strides``: one row per
    stride (``STRIDE_COLUMNS``). ``summary``: the ``--summary-json`` object as a dict.
    ``checks`` and ``warnings``: the summary's sanity report and warnings. ``notes``: the
    reader's decisions (units, axes). ``config``: the configuration that ran, as TOML.
    """

    trajectory: np.ndarray
    strides: np.ndarray
    summary: dict
    notes: list = field(default_factory=list)
    config: str = ""

    @property
    def checks(self) -> dict:
        return self.summary.get("checks", {})

    @property
    def warnings(self) -> list:
        return list(self.summary.get("warnings", []))

    def to_pandas(self):
        """The trajectory as a pandas DataFrame (needs pandas)."""
        import pandas as pd

        return pd.DataFrame(self.trajectory)


_GAITMAP_ACC = ("acc_x", "acc_y", "acc_z")
_GAITMAP_GYR = ("gyr_x", "gyr_y", "gyr_z")


def _samples_of(imu: Any, rate_hz: Optional[float]):
    """(t, acc, gyro, gyro_unit) of a pandas DataFrame in gaitmap's sensor-frame names
    (``acc_*`` m/s², ``gyr_*`` °/s) or a dict/structured array with ``t_s``, ``acc`` (n×3) and
    ``gyro`` (n×3)."""
    cols = getattr(imu, "columns", None)
    if cols is not None and all(c in cols for c in _GAITMAP_ACC + _GAITMAP_GYR):
        n = len(imu)
        if rate_hz is None:
            raise ValueError("a gaitmap-style DataFrame needs rate_hz= (its sample rate, Hz)")
        t = np.arange(n, dtype="<f8") / float(rate_hz)
        acc = imu[list(_GAITMAP_ACC)].to_numpy(dtype="<f8")
        gyr = imu[list(_GAITMAP_GYR)].to_numpy(dtype="<f8")
        return t, acc, gyr, "deg/s"
    try:
        t = np.asarray(imu["t_s"], dtype="<f8")
        acc = np.asarray(imu["acc"], dtype="<f8").reshape(-1, 3)
        gyr = np.asarray(imu["gyro"], dtype="<f8").reshape(-1, 3)
    except (KeyError, IndexError, TypeError, ValueError) as e:
        raise ValueError(
            "imu= is a path, a DataFrame with gaitmap's acc_x..gyr_z columns, or a mapping "
            "with t_s (s), acc (n×3, m/s²) and gyro (n×3, rad/s)"
        ) from e
    return t, acc, gyr, None


def run(
    imu: Union[str, os.PathLike, Any],
    *,
    rate_hz: Optional[float] = None,
    variant: Optional[int] = None,
    stance: Optional[str] = None,
    threshold: Optional[float] = None,
    window: Optional[int] = None,
    smooth: bool = False,
    config: Optional[Union[str, os.PathLike]] = None,
    height_hold: Optional[str] = None,
    gyro_bias: Optional[str] = None,
    format: Optional[str] = None,
    acc_unit: Optional[str] = None,
    gyro_unit: Optional[str] = None,
    time_unit: Optional[str] = None,
    axes: Optional[str] = None,
    columns: Optional[str] = None,
    fill_gaps_s: Optional[float] = None,
    skip_rows: int = 0,
    comment: Optional[str] = None,
    max_stance_gap_s: float = 5.0,
) -> Result:
    """Run the estimator over a recording, as ``zupt run --summary-json`` does.

    ``imu``: a file (any format ``zupt formats`` lists), a ``zupt simulate`` directory, a
    Sensor Logger export, a pandas DataFrame in gaitmap's sensor-frame names (``acc_x``…
    in m/s², ``gyr_x``… in °/s, with ``rate_hz``), or a mapping with ``t_s``, ``acc`` and
    ``gyro``. ``variant``: the paper's variant 1–7 (§III); ``None`` is the default estimate.
    The other arguments are the CLI's flags of the same names.

    Warnings of the run are issued as ``ZuptWarning``. Errors raise ``InputError``,
    ``ConfigError`` or ``EstimatorError`` with the CLI's message (file, line, field, fix).
    """
    kw = dict(
        format=format,
        variant=variant,
        stance=stance,
        threshold=threshold,
        window=window,
        smooth=smooth,
        config=None if config is None else os.fspath(config),
        height_hold=height_hold,
        gyro_bias=gyro_bias,
        rate_hz=rate_hz,
        fill_gaps_s=fill_gaps_s,
        acc_unit=acc_unit,
        gyro_unit=gyro_unit,
        time_unit=time_unit,
        axes=axes,
        columns=columns,
        skip_rows=skip_rows,
        comment=comment,
        max_stance_gap_s=max_stance_gap_s,
    )
    if isinstance(imu, (str, os.PathLike)):
        raw = _zupt.run(os.fspath(imu), **kw)
    else:
        t, acc, gyr, unit = _samples_of(imu, rate_hz)
        if unit is not None and gyro_unit is None:
            kw["gyro_unit"] = unit
        raw = _zupt.run(
            samples=(
                np.ascontiguousarray(t, "<f8").tobytes(),
                np.ascontiguousarray(acc, "<f8").tobytes(),
                np.ascontiguousarray(gyr, "<f8").tobytes(),
            ),
            **kw,
        )
    summary = json.loads(raw["summary"])
    for w in summary.get("warnings", []):
        _warnings.warn(w, ZuptWarning, stacklevel=2)
    return Result(
        trajectory=_structured(raw["trajectory"], TRAJECTORY_COLUMNS),
        strides=_structured(raw["strides"], STRIDE_COLUMNS),
        summary=summary,
        notes=list(raw["notes"]),
        config=raw["config"],
    )


def run_feet(left: Union[str, os.PathLike], right: Optional[Union[str, os.PathLike]] = None,
             **kw) -> dict:
    """Both feet of one walk, as ``zupt run --input LEFT --input RIGHT`` (or ``--input DIR``):
    ``{"left": Result, "right": Result}``, each foot's run exactly as ``run`` alone gives it
    (the sensors share no clock, and nothing couples the feet's estimates), plus the CLI's one
    cross-foot check: when the feet's stance phases differ by more than one over the same walk
    (the feet alternate), the foot with fewer gets a warning in its ``summary["warnings"]``
    and as ``ZuptWarning``. ``left`` may be a directory holding one walk's two files
    (``…_lf.txt``, ``…_rf.txt``), with ``right`` omitted. A pair whose names say the order is
    swapped, one file twice, or a directory of several walks raise ``InputError``. The
    keywords are ``run``'s.
    """
    paths = [os.fspath(left)] + ([] if right is None else [os.fspath(right)])
    l, r = _zupt.feet(paths)
    both = {"left": run(l, **kw), "right": run(r, **kw)}
    phases = [(b.summary["strides"]["stance_phases"], b.summary["duration_s"]) for b in both.values()]
    w = _zupt.feet_warning(*phases)
    if w is not None:
        both[w[0]].summary["warnings"].append(w[1])
        _warnings.warn(w[1], ZuptWarning, stacklevel=2)
    return both


IMU_COLUMNS = ("t_s", "ax", "ay", "az", "gx", "gy", "gz")
"""Columns of IMU samples: time (s), specific force (m/s², body frame), angular rate (rad/s)."""


@dataclass
class Recording:
    """IMU samples as ``zupt run`` reads them: SI units, body frame (z down at rest), checked.

    ``imu``: structured array of ``IMU_COLUMNS``; ``stance``: the file's stance column (or
    ``None``); ``truth``: its reference positions (n × 3, m) or ``None``; ``notes`` and
    ``warnings``: the reader's decisions and warnings.
    """

    imu: np.ndarray
    stance: Optional[np.ndarray]
    truth: Optional[np.ndarray]
    notes: list
    warnings: list


def read(path: Union[str, os.PathLike], **kw) -> Recording:
    """Read and check a recording without running the estimator.

    Keyword arguments as ``run``'s input arguments: ``format``, ``rate_hz``, ``fill_gaps_s``,
    ``acc_unit``, ``gyro_unit``, ``time_unit``, ``axes``, ``columns``, ``skip_rows``,
    ``comment``. The reader's warnings
    are also issued as ``ZuptWarning``.
    """
    raw = _zupt.read(os.fspath(path), **kw)
    for w in raw["warnings"]:
        _warnings.warn(w, ZuptWarning, stacklevel=2)
    truth = raw.get("truth")
    return Recording(
        imu=_structured(raw["samples"], IMU_COLUMNS),
        stance=None if raw.get("stance") is None else np.asarray(raw["stance"], dtype=bool),
        truth=None if truth is None else np.frombuffer(truth, "<f8").reshape(-1, 3).copy(),
        notes=list(raw["notes"]),
        warnings=list(raw["warnings"]),
    )


TRUTH_COLUMNS = ("t_s", "pos_n_m", "pos_e_m", "pos_d_m", "vel_n_m_s", "vel_e_m_s", "vel_d_m_s",
                 "roll_rad", "pitch_rad", "yaw_rad")
CHECKPOINT_COLUMNS = ("t_s", "pos_n_m", "pos_e_m", "pos_d_m", "yaw_rad")


@dataclass
class Simulation:
    """A simulated walk: ``imu`` (``IMU_COLUMNS``), ``stance`` (the foot flat, per sample),
    ``truth`` at each IMU sample (``TRUTH_COLUMNS``, NED), ``checkpoints``
    (``CHECKPOINT_COLUMNS``) and the ``config`` (TOML) that reproduces it."""

    imu: np.ndarray
    stance: np.ndarray
    truth: np.ndarray
    checkpoints: np.ndarray
    config: str


def simulate(**kw) -> Simulation:
    """Simulate a walk and its IMU in memory, as ``zupt simulate`` does.

    Keywords: ``scenario`` (straight, rectangle, figure8, random, stairs, corridor), ``imu`` (a preset or a TOML
    file), ``seed``, ``harshness`` (0–1), ``rate_hz``, ``strides``, ``speed`` (m/s), ``gait``
    (walk, run), ``foot_motion`` (planar, natural), ``physics`` (multi-rate, the default, or single),
    ``mount_tilt_deg`` (roll, pitch, yaw of the sensor on the shoe, deg).

    >>> s = zupt.simulate(scenario="straight", strides=2, imu="ideal")
    >>> float(s.imu["az"][0]) < -9  # z down at rest
    True
    """
    raw = _zupt.simulate(**kw)
    return Simulation(
        imu=_structured(raw["imu"], IMU_COLUMNS),
        stance=np.asarray(raw["stance"], dtype=bool),
        truth=_structured(raw["truth"], TRUTH_COLUMNS),
        checkpoints=_structured(raw["checkpoints"], CHECKPOINT_COLUMNS),
        config=raw["config"],
    )


def montecarlo(out: Union[str, os.PathLike], *, shard: Optional[Tuple[int, int]] = None,
               **kw) -> dict:
    """Run ``zupt montecarlo --out OUT`` (its files are written there) and return its
    ``summary.json`` as a dict. ``shard=(i, n)`` runs every n-th trial from i, for ``merge``.

    Keywords: ``trials``, ``config`` (a TOML file), ``seed``, ``variants`` (list of 1–7),
    ``imu``, ``harshness``, ``rate_hz`` (lists), ``scenario``, ``stance``, ``smooth``,
    ``walks``, ``noise_seeds``, ``resume``, ``force``, ``physics``, ``walk_cache`` (a
    directory: the walk library); as the CLI's flags.
    """
    for k in ("config", "walk_cache"):
        if kw.get(k) is not None:
            kw[k] = os.fspath(kw[k])
    _zupt.montecarlo(os.fspath(out), shard=shard, **kw)
    return json.loads(pathlib.Path(out, "summary.json").read_text())


def merge(dirs: Sequence[Union[str, os.PathLike]], out: Union[str, os.PathLike], *,
          force: bool = False) -> dict:
    """``zupt merge DIRS --out OUT``: the shards of one run as that run; returns the merged
    ``summary.json``. Shards of another run, or two that disagree on a trial, are refused."""
    _zupt.merge([os.fspath(d) for d in dirs], os.fspath(out), force=force)
    return json.loads(pathlib.Path(out, "summary.json").read_text())


def tables(out: Union[str, os.PathLike], *, pandas: Optional[bool] = None) -> dict:
    """The tables of a Monte Carlo directory (``montecarlo`` or ``merge`` wrote it):
    ``trials`` (``trials.csv``: one row per trial and variant) and ``summary``
    (``summary.csv``: per cell, variant and metric, the mean, median, sd and 95 % interval).
    Each is a pandas DataFrame when pandas is installed (``pandas=None``) or asked for
    (``pandas=True``), else a dict of NumPy columns (``pandas=False``): text columns (``imu``,
    ``metric``) as strings, the others as float64, an empty field (the default walk's
    ``speed_m_s``) as NaN.

    >>> import pathlib, tempfile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "mc.toml").write_text('trials = 2\\nvariants = [1, 3]\\nscenario = "straight"\\n'
    ...                              '[scenario_params]\\nstrides = 2\\n')
    >>> _ = zupt.montecarlo(d / "mc", config=d / "mc.toml")
    >>> t = zupt.tables(d / "mc", pandas=False)
    >>> sorted(t)
    ['summary', 'trials']
    >>> t["trials"]["variant"].tolist(), t["trials"]["imu"].tolist()
    ([1.0, 3.0, 1.0, 3.0], ['bmi085', 'bmi085', 'bmi085', 'bmi085'])
    """
    import csv

    want = pandas
    if want is None:
        try:
            import pandas as _pd  # noqa: F401

            want = True
        except ImportError:
            want = False
    out_tables = {}
    for name in ("trials", "summary"):
        path = pathlib.Path(out, f"{name}.csv")
        with open(path, newline="") as f:
            rows = list(csv.reader(f))
        if not rows:
            raise InputError(f"{path}: empty, not a Monte Carlo table")
        head, body = rows[0], rows[1:]
        cols = {}
        for k, c in enumerate(head):
            vals = [r[k] if k < len(r) else "" for r in body]
            try:
                cols[c] = np.array([float(v) if v != "" else np.nan for v in vals])
            except ValueError:
                cols[c] = np.array(vals, dtype=str)
        if want:
            import pandas as pd

            out_tables[name] = pd.DataFrame(cols)
        else:
            out_tables[name] = cols
    return out_tables


class Navigator:
    """The estimator on a live stream, a batch of samples at a time.

    >>> nav = zupt.Navigator(rate_hz=100.0)
    >>> t = np.arange(50) / 100.0
    >>> acc = np.tile([0.0, 0.0, -9.81], (50, 1)); gyro = np.zeros((50, 3))
    >>> rows = nav.push_many(t, acc, gyro)
    >>> rest = nav.finish()
    >>> len(rows) + len(rest)
    50
    """

    def __init__(self, rate_hz: float, *, variant: Optional[int] = None,
                 config: Optional[Union[str, os.PathLike]] = None,
                 stance: Optional[str] = None):
        self._nav = _zupt.Navigator(
            rate_hz, variant=variant, config=None if config is None else os.fspath(config),
            stance=stance,
        )

    def push(self, t: float, acc, gyro) -> np.ndarray:
        """Push one sample (s, m/s² and rad/s triads, body frame); returns the outputs that
        became available (trajectory rows, often none or one)."""
        return self.push_many([t], np.reshape(acc, (1, 3)), np.reshape(gyro, (1, 3)))

    def push_many(self, t, acc, gyro) -> np.ndarray:
        """Push n samples (``t``: n, ``acc`` and ``gyro``: n × 3)."""
        raw = self._nav.push_many(
            np.ascontiguousarray(t, "<f8").tobytes(),
            np.ascontiguousarray(acc, "<f8").tobytes(),
            np.ascontiguousarray(gyro, "<f8").tobytes(),
        )
        return _structured(raw, TRAJECTORY_COLUMNS)

    def finish(self) -> np.ndarray:
        """The outputs still held by the detector's window; call once at the end."""
        return _structured(self._nav.finish(), TRAJECTORY_COLUMNS)

    @property
    def pushed(self) -> int:
        return self._nav.pushed


_FMUS = {("estimator", 2): "ZuptEstimator.fmu", ("gaitsim", 2): "GaitSim.fmu",
         ("estimator", 3): "fmi3/ZuptEstimator.fmu", ("gaitsim", 3): "fmi3/GaitSim.fmu"}


def fmu_path(kind: str = "estimator", fmi: int = 2) -> pathlib.Path:
    """The FMU shipped in this wheel: ``kind`` "estimator" or "gaitsim", FMI 2 or 3.

    A wheel built without them (``pip install ./python`` before ``cargo xtask fmu``) raises
    ``FileNotFoundError`` naming the fix.
    """
    name = _FMUS.get((kind, fmi))
    if name is None:
        raise ValueError(f"kind={kind!r}, fmi={fmi!r}: kind is estimator or gaitsim, fmi 2 or 3")
    p = pathlib.Path(__file__).with_name("fmu") / name
    if not p.exists():
        raise FileNotFoundError(
            f"{p}: this wheel carries no FMUs; run `cargo xtask fmu` before building it "
            "(bash scripts/test.sh does)"
        )
    return p
