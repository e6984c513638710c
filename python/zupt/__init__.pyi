import os
from typing import Any, Optional, Union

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
    format: Optional[str] = ...,
    acc_unit: Optional[str] = ...,
    gyro_unit: Optional[str] = ...,
    time_unit: Optional[str] = ...,
    axes: Optional[str] = ...,
    columns: Optional[str] = ...,
    fill_gaps_s: Optional[float] = ...,
    max_stance_gap_s: float = ...,
) -> Result: ...
