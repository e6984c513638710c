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
from typing import Any, Optional, Union

import numpy as np

from . import _zupt
from ._zupt import ConfigError, EstimatorError, InputError, ZuptError

__all__ = [
    "run",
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


def _structured(raw: bytes, names) -> np.ndarray:
    dtype = np.dtype([(n, "<f8") for n in names])
    return np.frombuffer(raw, dtype=dtype).copy()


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
    format: Optional[str] = None,
    acc_unit: Optional[str] = None,
    gyro_unit: Optional[str] = None,
    time_unit: Optional[str] = None,
    axes: Optional[str] = None,
    columns: Optional[str] = None,
    fill_gaps_s: Optional[float] = None,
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
        rate_hz=rate_hz,
        fill_gaps_s=fill_gaps_s,
        acc_unit=acc_unit,
        gyro_unit=gyro_unit,
        time_unit=time_unit,
        axes=axes,
        columns=columns,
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
