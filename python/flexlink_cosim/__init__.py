"""Run, verify and sweep the FlexibleLink/FuzzyTSMC co-simulation from Python.

The package wraps the ``cosim-runner`` library (not its CLI) through a PyO3 extension:

- :func:`run` runs one scenario and returns its verification (the content of
  ``verification.json``), its results (a numpy structured array, or a pandas DataFrame when
  pandas is installed) and a summary;
- :func:`run_system` runs a general system (any FMUs, any wiring: a system JSON file or an SSP
  archive) and returns the same;
- :func:`list_scenarios`, :func:`scenario`, :func:`inspect` and :func:`stability` mirror
  ``cosim-runner list``, ``inspect`` and ``stability``;
- :class:`Grid` and :class:`MonteCarlo` are the variations of ``cosim-runner sweep``, drawn by
  the same Rust code; :mod:`flexlink_cosim.dask` runs them on a Dask cluster.

Every error of the runner is raised as :class:`CosimError` with the runner's one-line message.
The GIL is released while a run steps, so threads run in parallel.
"""

import json
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _native
from ._native import CosimError

__all__ = [
    "CosimError",
    "Grid",
    "MonteCarlo",
    "Parameters",
    "RunResult",
    "fmu_dir",
    "inspect",
    "list_scenarios",
    "run",
    "run_system",
    "scenario",
    "stability",
]

#: The environment variable naming the folder that holds FlexibleLink.fmu and FuzzyTSMC.fmu.
FMU_DIR_ENV = "FLEXLINK_FMU_DIR"

_FMUS = ("FlexibleLink.fmu", "FuzzyTSMC.fmu")

ScenarioLike = Union[str, "os.PathLike[str]", Dict[str, Any]]
PathLike = Union[str, "os.PathLike[str]"]


def fmu_dir() -> Optional[Path]:
    """The folder of the FMUs used when neither an argument nor the scenario names them.

    ``$FLEXLINK_FMU_DIR`` when set, else the first ``dist/`` holding both FMUs in the current
    directory or one of its parents (the folder ``make fmus`` writes), else ``None`` (the
    runner's default, ``dist/`` of the current directory, then applies and names the missing
    file in its error).
    """
    env = os.environ.get(FMU_DIR_ENV)
    if env:
        return Path(env).absolute()
    here = Path.cwd()
    for folder in (here, *here.parents):
        dist = folder / "dist"
        if all((dist / name).is_file() for name in _FMUS):
            return dist
    return None


def _source(scenario: ScenarioLike) -> Tuple[str, str]:
    """``(kind, value)`` of a scenario: a dict (the JSON of a scenario file), a path to a JSON
    file (a ``PathLike``, or a string ending in ``.json`` or holding a path separator), or the
    name of a built-in scenario."""
    if isinstance(scenario, dict):
        return ("json", json.dumps(scenario))
    if isinstance(scenario, os.PathLike):
        return ("file", os.fspath(scenario))
    if isinstance(scenario, str):
        if scenario.endswith(".json") or os.sep in scenario or "/" in scenario:
            return ("file", scenario)
        return ("builtin", scenario)
    raise TypeError(
        "scenario: expected a dict, a path to a JSON file or a built-in name, got "
        + type(scenario).__name__
    )


def _path(p: Optional[PathLike]) -> Optional[str]:
    return None if p is None else os.fspath(p)


def _dir() -> Optional[str]:
    """The FMU folder for the runner: ``None`` for ``dist/`` of the current directory, the
    runner's own default, so that messages name the files as the CLI does."""
    d = fmu_dir()
    if d is None or d == Path.cwd() / "dist":
        return None
    return str(d)


def _table(columns: Sequence[str], buffer: Any) -> Any:
    """The rows of ``buffer`` (the run's values, row after row, one ``f64`` per column) as a
    pandas DataFrame when pandas is installed, else as a numpy structured array. Neither copies
    them: the array, and the DataFrame's one block, are views of the buffer, which they keep
    alive."""
    flat = np.asarray(buffer)
    try:
        import pandas
    except ImportError:
        return flat.view(np.dtype([(name, np.float64) for name in columns]))
    return pandas.DataFrame(flat.reshape(-1, len(columns)), columns=list(columns), copy=False)


@dataclass(frozen=True)
class RunResult:
    """What :func:`run` returns."""

    #: The content of ``verification.json`` (schema ``cosim-runner/verification/1``); ``None``
    #: for a general system without checks (no instance is a ``FlexibleLink``).
    verification: Optional[Dict[str, Any]]
    #: One row per recorded communication point (every point, or every ``output_interval``
    #: and the last): ``time`` then the recorded variables, as a numpy
    #: structured array, or a pandas DataFrame when pandas is installed.
    results: Any
    #: Steps, checks held, unexpected failures, the tracking and reaching figures, and
    #: ``line``, the line ``cosim-runner run`` prints.
    summary: Dict[str, Any]

    def __repr__(self) -> str:
        return "RunResult({}: {})".format(self.summary["scenario"], self.summary["line"])


def run(
    scenario: ScenarioLike = "bump-disturbance-fuzzy",
    *,
    plant: Optional[PathLike] = None,
    controller: Optional[PathLike] = None,
    stop: Optional[float] = None,
    step: Optional[float] = None,
    output_interval: Optional[float] = None,
    out: Optional[PathLike] = None,
) -> RunResult:
    """Runs one scenario, as ``cosim-runner run`` does.

    ``scenario`` is a dict (the JSON of a scenario file), a path to a JSON file or a built-in
    name (see :func:`list_scenarios`). ``plant`` and ``controller`` override the FMUs (as
    ``--plant``/``--controller``), ``stop`` the stop time (``--stop``), ``step`` the
    communication step (``--step``) and ``output_interval`` the scenario's
    (``--output-interval``): a row every this many seconds, a whole number of steps, and at the
    last point; the checks still see every point. With ``out``, the folder gets
    ``results.csv``, ``verification.json`` and ``report.html``, the files of ``cosim-runner run
    --out`` (``results.csv`` is written while the run goes).

    Raises :class:`CosimError` with the runner's one-line message. A check that fails is a
    result (in ``verification`` and ``summary``), not an error.
    """
    kind, value = _source(scenario)
    columns, rows, verification, summary = _native.run(
        kind, value, _path(plant), _path(controller), stop, step, _dir(), _path(out),
        output_interval,
    )
    return RunResult(json.loads(verification), _table(columns, rows), summary)


def run_system(
    system: PathLike,
    *,
    stop: Optional[float] = None,
    step: Optional[float] = None,
    output_interval: Optional[float] = None,
    out: Optional[PathLike] = None,
) -> RunResult:
    """Runs a general system, as ``cosim-runner run --config SYSTEM.json`` or ``cosim-runner
    run SYSTEM.ssp`` does (format: docs/systems.md).

    ``system`` is the path of a system JSON file (one with ``"instances"``; its FMU paths are
    relative to the current directory) or of an SSP archive (``.ssp``); an archive in the
    two-FMU form runs as that scenario, with every check. ``stop``, ``step`` and
    ``output_interval`` override the stop time, the communication step and the interval
    between recorded rows (``--stop``, ``--step``, ``--output-interval``). With ``out``, the
    folder gets ``results.csv``, ``report.html`` and, with plant-side checks,
    ``verification.json``, the files the CLI writes.

    The result's ``verification`` is ``None`` when no instance is a ``FlexibleLink`` (no check
    applies); its ``summary`` has ``steps``, ``instances``, ``order`` (the step order),
    ``checks_held`` and ``checks_total`` (of the applicable checks), ``not_applicable``,
    ``unexpected_failures`` and ``line``, the line the CLI prints after the name.

    Raises :class:`CosimError` with the runner's one-line message. A check that fails is a
    result, not an error.
    """
    columns, rows, verification, summary = _native.run_system(
        os.fspath(system), stop, step, _path(out), output_interval
    )
    document = None if verification is None else json.loads(verification)
    return RunResult(document, _table(columns, rows), summary)


def stability(scenario: ScenarioLike, *, step: Optional[float] = None) -> Dict[str, Any]:
    """The linearised sampled-data closed loop of a scenario at its communication step (or
    ``step``): spectral radius, growth rate of the least stable mode, ``stable``, ``margin`` and
    every eigenvalue, the dict ``cosim-runner stability --json`` prints. An unstable loop is a
    result (``stable`` is false), not an error."""
    return json.loads(_native.stability(*_source(scenario), step))


def list_scenarios() -> List[Dict[str, Any]]:
    """The built-in scenarios: ``name``, ``description`` and ``default``."""
    return [
        {"name": name, "description": description, "default": default}
        for name, description, default in _native.list_scenarios()
    ]


def scenario(source: ScenarioLike) -> Dict[str, Any]:
    """A scenario (a built-in name, a JSON file or a dict) as the dict of its JSON, every
    default filled in: a starting point to change and pass to :func:`run`."""
    return json.loads(_native.scenario_json(*_source(source)))


def inspect(path: PathLike) -> Dict[str, Any]:
    """An FMU's model name, FMI version, GUID, Co-Simulation capabilities and variables (what
    ``cosim-runner inspect`` prints)."""
    return _native.inspect(os.fspath(path))


#: One run's plant parameters: tip payload ``m_p`` (kg), link length ``L`` (m), disturbance
#: amplitude ``d0`` (N m), bending stiffness ``EI`` (N m^2), stiffness-proportional damping
#: ``beta_s`` (s).
Parameters = Tuple[float, float, float, float, float]


@dataclass(frozen=True)
class Grid:
    """Every combination of the listed values, payload slowest, then length, ``d0``,
    stiffness, damping fastest (``cosim-runner sweep --payload .. --length .. --d0 ..
    --stiffness .. --damping ..``, with the same defaults)."""

    payload: Sequence[float] = (0.0,)
    length: Sequence[float] = (0.22,)
    d0: Sequence[float] = (0.001,)
    stiffness: Sequence[float] = (2.69,)
    damping: Sequence[float] = (0.0,)

    def variations(self) -> List[Parameters]:
        """``(payload, length, d0, stiffness, damping)`` of each run, in run order."""
        return _native.grid_variations(
            *([float(x) for x in values] for values in
              (self.payload, self.length, self.d0, self.stiffness, self.damping))
        )


def _pair(name: str, values: Union[float, Sequence[float]]) -> Tuple[float, float]:
    if isinstance(values, (int, float)):
        return (float(values), float(values))
    values = [float(x) for x in values]
    if len(values) == 1:
        return (values[0], values[0])
    if len(values) == 2:
        return (values[0], values[1])
    raise CosimError(
        "sweep: {}: expected one value or `min,max` for a Monte Carlo sweep".format(name)
    )


@dataclass(frozen=True)
class MonteCarlo:
    """``runs`` draws, uniform in each ``(min, max)``, from a generator seeded with ``seed``
    (``cosim-runner sweep --monte-carlo RUNS --seed SEED --payload min,max ...``, with the same
    defaults). A single value fixes that parameter."""

    runs: int
    seed: int = 1
    payload: Union[float, Sequence[float]] = 0.0
    length: Union[float, Sequence[float]] = 0.22
    d0: Union[float, Sequence[float]] = 0.001
    stiffness: Union[float, Sequence[float]] = 2.69
    damping: Union[float, Sequence[float]] = 0.0

    def variations(self) -> List[Parameters]:
        """``(payload, length, d0, stiffness, damping)`` of each run, in run order."""
        return _native.monte_carlo_variations(
            int(self.runs),
            int(self.seed),
            _pair("payload", self.payload),
            _pair("length", self.length),
            _pair("d0", self.d0),
            _pair("stiffness", self.stiffness),
            _pair("damping", self.damping),
        )
