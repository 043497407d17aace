"""helictl from Python: the Rust engine of the helictl command line, as a package.

Scenarios (``Scenario``), runs whose logs are pandas DataFrames (``run``), controllers
written in Python flown on the same plant, scenario and metrics as the paper's
(``run(..., controllers={"mine": obj})``), Monte Carlo studies (``montecarlo``, ``merge``)
and Eq. (5)-(6) at one state (``linearize``). The numbers are the command line's, bit for
bit: the same code computes them.

>>> import helictl
>>> runs = helictl.run(helictl.Scenario.paper())        # doctest: +SKIP
>>> runs["blf"].timeseries[["t_s", "x_m", "xd_m"]]      # doctest: +SKIP
"""

from __future__ import annotations

import io
import json
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Union

import pandas as _pd

from . import _helictl
from ._helictl import Scenario, ScenarioError, __version__, linearize

__all__ = [
    "Run",
    "Runs",
    "Scenario",
    "ScenarioError",
    "bundled_scenario",
    "bundled_scenarios",
    "linearize",
    "measurement_names",
    "merge",
    "montecarlo",
    "reference_names",
    "run",
    "__version__",
]

_SCENARIOS = Path(__file__).resolve().parent / "scenarios"


def bundled_scenarios() -> List[str]:
    """The names of the scenarios shipped with the package (``"paper"``, ...)."""
    return sorted(p.stem for p in _SCENARIOS.glob("*.toml"))


def bundled_scenario(name: str) -> str:
    """The path of the bundled scenario ``name`` (``"montecarlo-paper"``, ``"paper"``, ...)."""
    path = _SCENARIOS / f"{name}.toml"
    if not path.is_file():
        raise KeyError(
            f"no bundled scenario {name!r}; there are: {', '.join(bundled_scenarios())}"
        )
    return str(path)


def measurement_names() -> List[str]:
    """The keys of the ``measurement`` dict a Python controller reads (the CSV's names)."""
    return list(_helictl.measurement_names())


def reference_names() -> List[str]:
    """The keys of the ``reference`` dict: P_d and its derivatives to the 4th, psi_d to the 2nd."""
    return list(_helictl.reference_names())


@dataclass
class Run:
    """One controller's run.

    ``timeseries`` has exactly the columns of ``DIR/<name>/timeseries.csv``; ``metrics`` is
    the run's entry of ``metrics.json``; ``status`` is ``"completed"`` or ``"stopped"``;
    ``stop`` is ``None`` or ``{"time_s", "kind", "reason", "exception"}``, where
    ``exception`` is the exception a Python controller raised (else ``None``).
    """

    name: str
    timeseries: _pd.DataFrame
    metrics: Dict[str, Any]
    status: str
    stop: Optional[Dict[str, Any]] = None

    def __repr__(self) -> str:
        end = "" if self.stop is None else f" at t = {self.stop['time_s']:.4f} s: {self.stop['reason']}"
        return f"Run({self.name!r}, {self.status}{end}, {len(self.timeseries)} rows)"


class Runs(dict):
    """``{name: Run}`` in flight order, with what the comparison concluded.

    ``verdicts`` (the paper's claims: holds / fails / not judged, the first BLF against each
    other controller) and ``position_differences`` (``{"of", "minus", "max_m", ...}`` per
    other controller) are those of ``metrics.json`` when the scenario's own controllers flew
    (``controllers=None``), else ``None``; ``warnings`` are the scenario's and the runs'.
    """

    verdicts: Optional[List[Dict[str, Any]]]
    warnings: List[str]
    position_differences: Optional[List[Dict[str, Any]]]


def _frame(columns: Mapping[str, Any]) -> _pd.DataFrame:
    # The arrays own the Rust buffers; the frame takes them without another copy where
    # pandas can (one float64 block per column).
    return _pd.DataFrame(dict(columns), copy=False)


def _run_of(d: Mapping[str, Any]) -> Run:
    stop = d["stop"]
    if stop is not None:
        stop = dict(stop)
        exc = stop.get("exception")
        if exc is not None:
            stop["reason"] = f"{stop['reason']}: {type(exc).__name__}: {exc}"
    return Run(
        name=d["name"],
        timeseries=_frame(d["columns"]),
        metrics=json.loads(d["metrics"]),
        status=d["status"],
        stop=stop,
    )


ScenarioLike = Union[Scenario, str, Path]


def run(
    scenario: ScenarioLike,
    controllers: Optional[Mapping[str, Any]] = None,
    *,
    allow_large: bool = False,
) -> Runs:
    """Flies ``scenario`` (a ``Scenario`` or a scenario file's path) and returns its runs.

    ``controllers=None`` flies the scenario's own runs, as ``helictl run`` does: its
    ``[[controllers]]`` (without them ``"blf"`` and ``"backstepping"``) and, when the scenario
    asks for one, ``"<first blf>-sampled"``. Otherwise ``{name: controller}``, where a
    controller is ``"blf"`` or ``"backstepping"`` (built in), the name of one of the
    scenario's ``[[controllers]]``, or a Python object with ``initial_state() -> list[float]`` (any number of states) and
    ``evaluate(t, measurement, reference, state) -> (command, state_derivative)``;
    ``command`` is ``[T_M2, tau_x, tau_y, tau_z]`` (N/s^2, N*m), ``measurement`` and
    ``reference`` are dicts keyed by ``measurement_names()`` and ``reference_names()``. An
    exception in ``evaluate`` stops that run; it is the run's ``stop["exception"]``. A
    discrete-time object has ``update(t, measurement, reference, state, period_s) -> (state,
    command)`` instead of ``evaluate`` (any number of states), called at each controller sample
    of a sampled-data scenario; with ``commands = "rotor"`` its ``command`` is the actuators
    ``[T_M, T_T, a, b]`` (N, N, rad, rad).

    The interpreter is released while built-in controllers fly; Ctrl-C stops the runs and
    raises ``KeyboardInterrupt``. Runs past the command line's size limits are refused
    unless ``allow_large``.
    """
    if controllers is not None and not isinstance(controllers, Mapping):
        raise TypeError("controllers is a dict {name: controller} or None")
    out = _helictl.run_scenario(
        scenario if isinstance(scenario, Scenario) else str(scenario),
        None if controllers is None else dict(controllers),
        allow_large,
    )
    runs = Runs((d["name"], _run_of(d)) for d in out["runs"])
    runs.verdicts = None if out["verdicts"] is None else json.loads(out["verdicts"])
    runs.warnings = list(out["warnings"])
    pd_json = out["position_differences"]
    runs.position_differences = None if pd_json is None else json.loads(pd_json)
    return runs


# Each number must read back with the bits its shortest decimal holds: pandas 3 does so by
# default (and deprecates the option), older pandas with float_precision="round_trip".
READ_CSV_EXACT: Dict[str, Any] = (
    {} if int(_pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}
)


def _runs_frame(data: bytes) -> _pd.DataFrame:
    return _pd.read_csv(io.BytesIO(data), **READ_CSV_EXACT)


def _with_overrides(scenario: ScenarioLike, overrides: Optional[Mapping[str, Any]]) -> Scenario:
    s = scenario.copy() if isinstance(scenario, Scenario) else Scenario.load(str(scenario))
    for key, value in (overrides or {}).items():
        s.set(key, value)
    return s


def _which(kinds: Sequence[str]) -> str:
    # The study's controllers by name (flown in the scenario's order).
    return ",".join(kinds)


def montecarlo(
    scenario: ScenarioLike,
    runs: int,
    seed: int = 0,
    controllers: Optional[Union[str, Sequence[str], Mapping[str, Any]]] = None,
    threads: Optional[int] = None,
    overrides: Optional[Mapping[str, Any]] = None,
    *,
    shard: Sequence[int] = (1, 1),
    out: Optional[Union[str, Path]] = None,
    keep: int = 0,
    allow_large: bool = False,
) -> _pd.DataFrame:
    """The rows of ``runs.csv`` of a Monte Carlo study of ``scenario``'s ``[montecarlo]`` table.

    Flown by the command line's code (``helictl montecarlo``): the same rows for the same
    scenario, seed and runs on any thread count or shard split. ``controllers``: ``None``
    (every controller of the scenario's ``[[controllers]]``, without them ``"blf"`` and
    ``"backstepping"``), a name of one, a list of names, or ``{name: controller}`` as in
    ``run`` (the scenario's controllers by name, and Python objects; every controller flies
    the same draws, a run's rows in the scenario's order, then the dict's). ``threads``: ``None`` for all cores;
    ``overrides``: ``{key: value}`` set on the scenario first (as ``--set``);
    ``shard=(k, n)``: this job's k-th of n blocks of runs; ``out``: also write the whole
    study directory there (``summary.json``, figures, ``worst/`` with ``keep``), which
    ``merge`` and ``helictl montecarlo --resume`` take (built-in controllers only). The
    interpreter is released while flying; Ctrl-C stops the study and raises
    ``KeyboardInterrupt``. A Python controller that raises stops that run (its row says
    ``stopped``, stop kind ``controller``); the first such exception is issued as a
    ``RuntimeWarning``.
    """
    s = _with_overrides(scenario, overrides)
    k, n = shard
    cores = 0 if threads is None else threads
    if controllers is None:
        # Every controller of the scenario under its own name: the study of the command
        # line's default (`--controllers all`).
        builtins = {c["name"]: c["name"] for c in s.controllers}
        objects: Dict[str, Any] = {}
    elif isinstance(controllers, str):
        builtins = {controllers: controllers}
        objects = {}
    elif isinstance(controllers, Mapping):
        builtins = {name: c for name, c in controllers.items() if isinstance(c, str)}
        objects = {name: c for name, c in controllers.items() if not isinstance(c, str)}
    else:
        builtins = {c: c for c in controllers}
        objects = {}
    if len(set(builtins.values())) != len(builtins):
        raise ValueError("each built-in controller may fly once in a study")
    if objects and out is not None:
        raise ValueError("out= writes the command line's study, of built-in controllers only")
    frames = []
    if builtins:
        which = "all" if controllers is None else _which(list(builtins.values()))
        data = _helictl.montecarlo_study(
            s, runs, seed, which, cores, (k, n),
            None if out is None else str(out), keep, allow_large,
        )
        rows = _runs_frame(data)
        names = {kind: name for name, kind in builtins.items()}
        rows["controller"] = rows["controller"].map(lambda c: names.get(c, c))
        frames.append(rows)
    if objects:
        data, first = _helictl.montecarlo_python(s, runs, objects, seed, cores, (k, n), allow_large)
        frames.append(_runs_frame(data))
        if first is not None:
            warnings.warn(
                f"a Python controller raised in the study (its runs stopped); the first: "
                f"{type(first).__name__}: {first}",
                RuntimeWarning,
                stacklevel=2,
            )
    if len(frames) == 1:
        return frames[0]
    order = {name: i for i, name in enumerate(controllers)}
    rows = _pd.concat(frames, ignore_index=True)
    rank = rows["controller"].map(order)
    return rows.assign(_rank=rank).sort_values(["run", "_rank"], kind="stable").drop(
        columns="_rank").reset_index(drop=True)


def merge(dirs: Sequence[Union[str, Path]], out: Union[str, Path], partial: bool = False) -> _pd.DataFrame:
    """Merges the shard directories ``dirs`` into ``out`` (``helictl merge``): the same bytes
    one job writes. Returns the merged ``runs.csv`` rows."""
    return _runs_frame(_helictl.merge([str(d) for d in dirs], str(out), partial))
