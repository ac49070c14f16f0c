"""rotorsweep: design-space sweeps of a magnetically levitated FeCrCo flywheel, in-process.

The engine of the ``rotorsweep`` command line, called from Python: a sweep file's cases come
back as a pandas DataFrame (through Arrow, typed: the outcome categorical, flags boolean,
NaN where a value is not defined), one case's simulation as numpy arrays, the linear loop
and the Campbell diagram as dicts and DataFrames. Parameter names are those of the
parameter table (``parameters()``; ``cases.csv``'s columns), checked by the same code and
with the same messages as the command line. The engine runs with the GIL released; Ctrl-C
stops it and raises :class:`Interrupted` (a ``KeyboardInterrupt``).

Examples
--------
>>> import rotorsweep
>>> df = rotorsweep.sweep("sweeps/smoke.toml", backend="cpu")
>>> df.groupby("outcome", observed=True).size()
>>> rotorsweep.simulate(p_a_per_m=3000.0).outcome
'stable'
"""

from __future__ import annotations

import os
import shutil
import tempfile
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _engine

__version__: str = _engine.__version__

__all__ = [
    "__version__",
    "sweep",
    "load",
    "simulate",
    "linear",
    "campbell",
    "parameters",
    "Simulation",
    "RotorsweepError",
    "ParameterError",
    "SweepFileError",
    "InputError",
    "BackendError",
    "FileError",
    "PlotError",
    "Interrupted",
]


class RotorsweepError(Exception):
    """Base class of every error the engine raises (except :class:`Interrupted`)."""


class ParameterError(RotorsweepError, ValueError):
    """A case parameter is unknown or has a value outside what is allowed.

    The message names the parameter as in ``cases.csv`` and what is allowed, e.g.
    ``tau_d_s = -1: must be ...`` (the command line adds the flag: ``tau_d_s (--tau-d)``).
    """


class SweepFileError(RotorsweepError, ValueError):
    """A sweep file (or TOML text) is malformed or names something unknown; the message names
    the file, the key (and line when known) and what is allowed."""


class InputError(RotorsweepError, ValueError):
    """Any other bad input: an option value (``backend``, ``precision``, ``threads``, a speed
    range), an output folder in a state that is refused, an input the function would ignore."""


class BackendError(RotorsweepError):
    """No GPU adapter matched or it lacks a needed feature, or a GPU operation failed."""


class FileError(RotorsweepError, OSError):
    """Reading or writing a file failed; the message names the file and the system's cause."""


class PlotError(RotorsweepError):
    """Rendering a picture (``campbell``) failed."""


class Interrupted(KeyboardInterrupt):
    """Ctrl-C (SIGINT) stopped the engine. A ``KeyboardInterrupt``, so ``except Exception``
    does not catch it. The message says what is on disk: a sweep's finished rows stay in its
    folder, and ``sweep(..., out=folder, resume=True)`` finishes it."""


_KINDS = {
    "parameter": ParameterError,
    "sweep_file": SweepFileError,
    "input": InputError,
    "backend": BackendError,
    "io": FileError,
    "plot": PlotError,
    "interrupted": Interrupted,
}


def _call(f: Any, *args: Any, **kwargs: Any) -> Any:
    """Calls an engine function, raising its errors as this module's classes."""
    try:
        return f(*args, **kwargs)
    except _engine.EngineError as e:
        kind, message = e.args
        raise _KINDS.get(kind, RotorsweepError)(message) from None


def _text(value: Any) -> str:
    """A parameter value as the command line would spell it (floats exactly: ``repr``)."""
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value)).lower()
    if isinstance(value, (float, np.floating)):
        return repr(float(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return str(value)


def _params(params: Dict[str, Any]) -> List[Tuple[str, str]]:
    return [(name, _text(v)) for name, v in params.items()]


def _number(text: str) -> Union[float, str]:
    """A printed value as a float where it is a number ("NaN" included), else the text."""
    try:
        return float(text)
    except ValueError:
        return text


def _range_text(r: Union[None, str, Sequence[float]]) -> Optional[str]:
    if r is None or isinstance(r, str):
        return r
    return ":".join(_text(v) for v in r)


def _is_text(source: Union[str, "os.PathLike[str]"]) -> bool:
    """Whether ``source`` is TOML text rather than a path: a str with a newline or an ``=``
    that names no existing file."""
    if not isinstance(source, str):
        return False
    return ("\n" in source or "=" in source) and not os.path.exists(source)


def _to_pandas(table: Any) -> "Any":
    """A cases table as a DataFrame: dictionary columns become categoricals; the schema's
    metadata goes to ``df.attrs`` (``units``: column -> unit, and the file-level keys)."""
    df = table.to_pandas()
    meta = table.schema.metadata or {}
    df.attrs.update({k.decode(): v.decode() for k, v in meta.items() if k != b"pandas"})
    units = {}
    for f in table.schema:
        m = f.metadata or {}
        if b"unit" in m:
            units[f.name] = m[b"unit"].decode()
    df.attrs["units"] = units
    return df


def load(folder: Union[str, "os.PathLike[str]"]) -> "Any":
    """Reads the cases of an existing results folder.

    Parameters
    ----------
    folder : str or path
        A folder written by ``rotorsweep sweep`` or :func:`sweep` (``cases.csv`` with its
        checksums; ``cases.parquet`` when the run wrote one).

    Returns
    -------
    pandas.DataFrame
        One row per case, ``cases.csv``'s columns in its order: numbers as float64 (NaN where
        a value is not defined), ids as integers, flags as booleans, ``outcome`` (and the
        other code columns) categorical. ``df.attrs["units"]`` maps columns to units, and
        ``df.attrs`` holds the sweep's fingerprint and ``sweep.toml``, where the table carries
        them (``cases.parquet``, the engine's Arrow reader).

    Raises
    ------
    FileError
        The folder has no readable ``cases.csv``.
    InputError
        ``cases.csv`` is not a finished, intact results table.
    """
    import pyarrow

    pq = os.path.join(os.fspath(folder), "cases.parquet")
    if os.path.exists(pq):
        import pyarrow.parquet

        return _to_pandas(pyarrow.parquet.read_table(pq))
    import pyarrow.ipc

    data = _call(_engine.cases_ipc, os.fspath(folder))
    return _to_pandas(pyarrow.ipc.open_stream(pyarrow.py_buffer(data)).read_all())


def sweep(
    source: Union[str, "os.PathLike[str]"],
    backend: str = "auto",
    out: Union[None, str, "os.PathLike[str]"] = None,
    precision: Optional[str] = None,
    threads: int = 0,
    *,
    chunk: Optional[int] = None,
    resume: bool = False,
    quiet: bool = True,
    format: Optional[str] = None,
) -> "Any":
    """Runs a sweep file's cases, as ``rotorsweep sweep FILE``.

    Parameters
    ----------
    source : str or path
        A sweep file (e.g. ``"sweeps/smoke.toml"``) or its TOML text (a str with a newline
        or ``=`` that is not an existing file).
    backend : {"auto", "cpu", "gpu"}
        ``auto``: a hardware GPU adapter when there is one, else the f64 CPU path.
    out : str or path, optional
        The results folder to write (``cases.csv``, ``summary.json``, ``sweep.toml``, maps),
        as the command line's ``--out``. Default: a temporary folder, removed afterwards.
    precision : {"f32", "f64"}, optional
        GPU precision (the CPU path is f64 only).
    threads : int
        CPU worker threads (0: one per core).
    chunk : int, optional
        Cases per chunk (rows are written per chunk); default as the command line.
    resume : bool
        Finish a stopped run in ``out`` (refused if the sweep file changed).
    quiet : bool
        No progress lines and no backend notice on stderr.
    format : {"csv", "parquet", "csv,parquet"}, optional
        As ``--format``: also write ``cases.parquet`` into ``out`` when the run completes
        (``cases.csv`` is always written); default the sweep file's ``format`` key, else csv.

    Returns
    -------
    pandas.DataFrame
        The cases, as :func:`load` reads them.

    Raises
    ------
    SweepFileError, ParameterError, InputError, BackendError, FileError
        As the command line refuses the same input (same message).
    Interrupted
        Ctrl-C stopped the run; the rows finished stay in ``out``.

    Notes
    -----
    The pictures that the command line draws after a refined or optimised sweep are not
    drawn; ``rotorsweep plot FOLDER`` draws them from the folder.
    """
    tmp = None
    if out is None:
        if resume:
            raise InputError("resume=True: needs out=, the folder of the run to finish")
        tmp = tempfile.mkdtemp(prefix="rotorsweep-")
        folder = os.path.join(tmp, "run")
    else:
        folder = os.fspath(out)
    try:
        text = _is_text(source)
        try:
            _call(
                _engine.run_sweep,
                os.fspath(source),
                text,
                folder,
                backend,
                precision,
                threads,
                chunk,
                resume,
                quiet,
                format,
            )
        except Interrupted as e:
            if tmp is not None:
                raise Interrupted(
                    "interrupted: the sweep stopped; its temporary folder is removed "
                    "(give out= to keep the finished rows and resume=True to finish them)"
                ) from None
            raise Interrupted(f"{e} (here: sweep(..., out={folder!r}, resume=True))") from None
        return load(folder)
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)


@dataclass(frozen=True)
class Simulation:
    """One simulated case (:func:`simulate`).

    Attributes
    ----------
    outcome : str
        ``stable``, ``unsettled``, ``diverged``, ``touchdown`` or ``contact``.
    metrics : dict of str to float
        The metrics ``rotorsweep simulate`` prints: those the case's scenario defines
        (``cases.csv``'s columns; e.g. no ``settling_time_s`` for an unbalance case), and
        one it does not define only where the case computed it.
    trace : dict of str to numpy.ndarray
        ``t_s`` and the trace columns of ``rotorsweep simulate --out`` (sensor
        displacements in m, bearing forces in N, coil currents in A; the anti-windup states
        when the case has integral action), every ``every``-th step.
    wall_s : float
        Seconds the case took.
    """

    outcome: str
    metrics: Dict[str, Union[float, str]]
    trace: Dict[str, np.ndarray] = field(repr=False)
    wall_s: float


def simulate(scenario: Optional[str] = None, every: int = 10, **params: Any) -> Simulation:
    """Simulates one case on the f64 CPU path, as ``rotorsweep simulate --out``.

    Parameters
    ----------
    scenario : str, optional
        ``step`` (default), ``unbalance``, ... as ``--scenario``.
    every : int
        Keep every ``every``-th step of the trace (``--every``).
    **params
        Case parameters by their table names (``parameters()``), e.g. ``p_a_per_m=3000.0``;
        the others keep their defaults.

    Returns
    -------
    Simulation

    Raises
    ------
    ParameterError
        An unknown name or a value out of range (the command line's message).
    InputError
        A parameter the case would ignore (e.g. ``force_n`` in the unbalance scenario).
    Interrupted
        Ctrl-C stopped the case.
    """
    outcome, metrics, columns, data, wall = _call(
        _engine.simulate, scenario, _params(params), every
    )
    rows = np.frombuffer(data, dtype="<f8").reshape(-1, len(columns))
    trace = {c: rows[:, k].copy() for k, c in enumerate(columns)}
    values = {k: _number(v) for k, v in metrics}
    return Simulation(outcome=outcome, metrics=values, trace=trace, wall_s=wall)


def linear(
    scenario: Optional[str] = None,
    speed_range: Union[None, str, Sequence[float]] = None,
    **params: Any,
) -> Dict[str, Union[float, str]]:
    """The linearised closed loop of one case, as ``rotorsweep linear``.

    Parameters
    ----------
    scenario : str, optional
        As in :func:`simulate`.
    speed_range : str or (lo, hi[, n]), optional
        Also the worst case over a speed range (``worst_*`` keys): ``"auto"``, ``"LO:HI"``,
        ``"LO:HI:N"`` or a tuple (rpm).
    **params
        Case parameters by their table names.

    Returns
    -------
    dict
        The keys ``rotorsweep linear`` prints (``max_re_eig_per_s``, ``min_damping_ratio``,
        ``sensitivity_peak_db``, ``iso_zone``, ..., ``wall_s``): floats, words as str.

    Raises
    ------
    ParameterError, InputError
        As the command line (an input the linear loop ignores is refused).
    """
    pairs = _call(_engine.linear, scenario, _params(params), _range_text(speed_range))
    return {k: _number(v) for k, v in pairs}


def campbell(
    rpm_range: Union[None, str, Sequence[float]] = None,
    frame: str = "stationary",
    out: Union[None, str, "os.PathLike[str]"] = None,
    overwrite: bool = False,
    engine_orders: Sequence[int] = (1, 2, 4),
    all_modes: bool = False,
    **params: Any,
) -> Dict[str, Any]:
    """The Campbell diagram of one case, as ``rotorsweep campbell``.

    Parameters
    ----------
    rpm_range : str or (lo, hi, step), optional
        Speeds in rpm (``"LO:HI:STEP"``); default 0 to the rotor's maximum speed by 250.
    frame : {"stationary", "rotating"}
        Frame of the shell-mode lines.
    out : str or path, optional
        Folder for the files (``campbell.csv``, ``critical_speeds.csv``,
        ``shell_modes.csv``, ``campbell.png``/``.svg``); default a temporary one, removed.
    overwrite : bool
        Replace the Campbell files of a folder that is not empty.
    engine_orders : sequence of int
        Engine orders k (1 to 100) whose lines f = k rpm/60 the critical speeds are found
        for by root finding (``--engine-orders``); default (1, 2, 4).
    all_modes : bool
        Draw every oscillating pole in the picture, not only the rotor modes
        (``--all-modes``).
    **params
        Case parameters by their table names (not ``rpm``: the diagram sweeps the speed).

    Returns
    -------
    dict
        ``modes`` (campbell.csv), ``critical_speeds`` and ``shell_modes`` as DataFrames,
        ``unsolved_rpm`` (speeds without modes) and ``files`` (written into ``out``).
    """
    import pandas

    tmp = None
    if out is None:
        tmp = tempfile.mkdtemp(prefix="rotorsweep-campbell-")
        folder = os.path.join(tmp, "campbell")
    else:
        folder = os.fspath(out)
    try:
        files, unsolved = _call(
            _engine.campbell,
            _params(params),
            folder,
            _range_text(rpm_range),
            frame,
            overwrite,
            ",".join(str(k) for k in engine_orders),
            all_modes,
        )
        read = lambda name: pandas.read_csv(os.path.join(folder, name))  # noqa: E731
        return {
            "modes": read("campbell.csv"),
            "critical_speeds": read("critical_speeds.csv"),
            "shell_modes": read("shell_modes.csv"),
            "unsolved_rpm": list(unsolved),
            "files": list(files) if tmp is None else [],
        }
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)


def parameters() -> "Any":
    """The parameter table: one row per case parameter, in ``cases.csv``'s order.

    Returns
    -------
    pandas.DataFrame
        Columns ``name`` (the keyword of :func:`simulate` and the sweep-file key), ``unit``,
        ``default``, ``doc`` and ``flag`` (the command line's).
    """
    import pandas

    rows = _engine.parameters()
    return pandas.DataFrame(rows, columns=["name", "unit", "default", "doc", "flag"])

