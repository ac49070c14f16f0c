# Type hints of the public API of rotorsweep (python/rotorsweep/__init__.py has the docs).
import os
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np
import pandas as pd

__version__: str

_Path = Union[str, "os.PathLike[str]"]
_Range = Union[None, str, Sequence[float]]

class RotorsweepError(Exception): ...
class ParameterError(RotorsweepError, ValueError): ...
class SweepFileError(RotorsweepError, ValueError): ...
class InputError(RotorsweepError, ValueError): ...
class BackendError(RotorsweepError): ...
class FileError(RotorsweepError, OSError): ...
class PlotError(RotorsweepError): ...
class Interrupted(KeyboardInterrupt): ...

@dataclass(frozen=True)
class Simulation:
    outcome: str
    metrics: Dict[str, Union[float, str]]
    trace: Dict[str, np.ndarray]
    wall_s: float

def sweep(
    source: _Path,
    backend: str = "auto",
    out: Optional[_Path] = None,
    precision: Optional[str] = None,
    threads: int = 0,
    *,
    chunk: Optional[int] = None,
    resume: bool = False,
    quiet: bool = True,
    format: Optional[str] = None,
) -> pd.DataFrame: ...
def load(folder: _Path) -> pd.DataFrame: ...
def simulate(scenario: Optional[str] = None, every: int = 10, **params: Any) -> Simulation: ...
def linear(
    scenario: Optional[str] = None, speed_range: _Range = None, **params: Any
) -> Dict[str, Union[float, str]]: ...
def campbell(
    rpm_range: _Range = None,
    frame: str = "stationary",
    out: Optional[_Path] = None,
    overwrite: bool = False,
    engine_orders: Sequence[int] = (1, 2, 4),
    all_modes: bool = False,
    **params: Any,
) -> Dict[str, Any]: ...
def parameters() -> pd.DataFrame: ...
