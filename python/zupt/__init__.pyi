import os
import pathlib
from typing import Any, Dict, Optional, Sequence, Tuple, Union

import numpy as np

__version__: str
TRAJECTORY_COLUMNS: tuple[str, ...]
STRIDE_COLUMNS: tuple[str, ...]

class ZuptError(Exception): ...
class InputError(ZuptError): ...
class ConfigError(ZuptError): ...
class EstimatorError(ZuptError): ...
class ZuptWarning(UserWarning): ...

class Result:
    trajectory: np.ndarray
    strides: np.ndarray
    summary: dict
    notes: list[str]
    config: str
    @property
    def checks(self) -> dict: ...
    @property
    def warnings(self) -> list[str]: ...
    def to_pandas(self) -> Any: ...

def run(
    imu: Union[str, os.PathLike, Any],
    *,
    rate_hz: Optional[float] = ...,
    variant: Optional[int] = ...,
    stance: Optional[str] = ...,
    threshold: Optional[float] = ...,
    window: Optional[int] = ...,
    smooth: bool = ...,
    config: Optional[Union[str, os.PathLike]] = ...,
    height_hold: Optional[str] = ...,
    gyro_bias: Optional[str] = ...,
    format: Optional[str] = ...,
    acc_unit: Optional[str] = ...,
    gyro_unit: Optional[str] = ...,
    time_unit: Optional[str] = ...,
    axes: Optional[str] = ...,
    columns: Optional[str] = ...,
    fill_gaps_s: Optional[float] = ...,
    skip_rows: int = ...,
    comment: Optional[str] = ...,
    max_stance_gap_s: float = ...,
) -> Result: ...

IMU_COLUMNS: tuple[str, ...]
TRUTH_COLUMNS: tuple[str, ...]
CHECKPOINT_COLUMNS: tuple[str, ...]

class Recording:
    imu: np.ndarray
    stance: Optional[np.ndarray]
    truth: Optional[np.ndarray]
    notes: list[str]
    warnings: list[str]

class Simulation:
    imu: np.ndarray
    stance: np.ndarray
    truth: np.ndarray
    checkpoints: np.ndarray
    config: str

def read(
    path: Union[str, os.PathLike],
    *,
    format: Optional[str] = ...,
    rate_hz: Optional[float] = ...,
    fill_gaps_s: Optional[float] = ...,
    acc_unit: Optional[str] = ...,
    gyro_unit: Optional[str] = ...,
    time_unit: Optional[str] = ...,
    axes: Optional[str] = ...,
    columns: Optional[str] = ...,
    skip_rows: int = ...,
    comment: Optional[str] = ...,
) -> Recording: ...
def simulate(
    *,
    scenario: str = ...,
    imu: str = ...,
    seed: int = ...,
    harshness: Optional[float] = ...,
    rate_hz: Optional[float] = ...,
    strides: Optional[int] = ...,
    speed: Optional[float] = ...,
    gait: str = ...,
    foot_motion: str = ...,
    physics: str = ...,
    mount_tilt_deg: Optional[Tuple[float, float, float]] = ...,
) -> Simulation: ...
def run_feet(
    left: Union[str, os.PathLike], right: Optional[Union[str, os.PathLike]] = ..., **kw: Any
) -> Dict[str, Result]: ...
def montecarlo(
    out: Union[str, os.PathLike],
    *,
    shard: Optional[Tuple[int, int]] = ...,
    trials: Optional[int] = ...,
    config: Optional[Union[str, os.PathLike]] = ...,
    seed: Optional[int] = ...,
    variants: Optional[Sequence[int]] = ...,
    imu: Optional[Sequence[str]] = ...,
    harshness: Optional[Sequence[float]] = ...,
    rate_hz: Optional[Sequence[float]] = ...,
    scenario: Optional[str] = ...,
    stance: Optional[str] = ...,
    smooth: bool = ...,
    walks: Optional[int] = ...,
    noise_seeds: Optional[int] = ...,
    resume: bool = ...,
    force: bool = ...,
    physics: Optional[str] = ...,
    walk_cache: Optional[Union[str, os.PathLike]] = ...,
) -> dict: ...
def merge(
    dirs: Sequence[Union[str, os.PathLike]], out: Union[str, os.PathLike], *, force: bool = ...
) -> dict: ...

def tables(out: Union[str, os.PathLike], *, pandas: Optional[bool] = ...) -> dict: ...

class Navigator:
    def __init__(
        self,
        rate_hz: float,
        *,
        variant: Optional[int] = ...,
        config: Optional[Union[str, os.PathLike]] = ...,
        stance: Optional[str] = ...,
    ) -> None: ...
    def push(self, t: float, acc: Any, gyro: Any) -> np.ndarray: ...
    def push_many(self, t: Any, acc: Any, gyro: Any) -> np.ndarray: ...
    def finish(self) -> np.ndarray: ...
    @property
    def pushed(self) -> int: ...

def fmu_path(kind: str = ..., fmi: int = ...) -> pathlib.Path: ...
