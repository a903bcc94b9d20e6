"""Sweeps on a Dask cluster (``dask.distributed``).

:func:`sweep` maps the runs of a :class:`~flexlink_cosim.Grid` or
:class:`~flexlink_cosim.MonteCarlo` over the workers of a ``distributed.Client`` and gathers one
summary row per run, the rows of ``cosim-runner sweep`` (``sweep.csv``), into a DataFrame. The
variations are drawn by the runner's own Rust code, and each row is computed by the same
library function as the CLI's, so a study gives the same rows on one machine and on a
cluster. Each worker process opens the FMU pair once and reuses it for every run it is given
(one pair per thread of a multi-threaded worker).

Only the client changes between a laptop and a cluster; see ``python/README.md``.
"""

import os
import threading
import uuid
from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union

from distributed import as_completed

from . import (
    CosimError,
    Grid,
    MonteCarlo,
    Parameters,
    PathLike,
    ScenarioLike,
    _native,
    _source,
    fmu_dir,
)

__all__ = ["iter_sweep", "sweep"]

#: What a worker needs to build its FMU pair: the base scenario's ``(kind, value)``, the plant
#: and controller overrides, the stop time, the step and the FMU folder.
Spec = Tuple[str, str, Optional[str], Optional[str], Optional[float], Optional[float], Optional[str]]

Variations = Union[Grid, MonteCarlo, Sequence[Parameters]]

# The worker process's FMU pairs, by executor thread and spec: opened by the first run that
# needs one and reused by every later run of that thread, so a single-threaded worker process
# opens one pair (and a worker with several threads one per thread, as the CLI's sweep does).
# A few pairs are kept, for a client running several studies on the same cluster.
_PAIRS: Dict[Tuple[int, Spec], "_native.SweepWorker"] = {}
_PAIRS_LOCK = threading.Lock()
_PAIRS_KEPT = 8


def _worker(spec: Spec) -> "_native.SweepWorker":
    key = (threading.get_ident(), spec)
    with _PAIRS_LOCK:
        worker = _PAIRS.get(key)
    if worker is None:
        worker = _native.SweepWorker(*spec)
        with _PAIRS_LOCK:
            if len(_PAIRS) >= _PAIRS_KEPT:
                _PAIRS.pop(next(iter(_PAIRS)))
            _PAIRS[key] = worker
    return worker


def _run_batch(spec: Spec, batch: List[Tuple[int, Parameters]]) -> List[Dict[str, Any]]:
    """Runs the ``(index, parameters)`` of a batch on this process's FMU pair."""
    worker = _worker(spec)
    return [worker.run(index, parameters) for index, parameters in batch]


def _absolute(p: Optional[PathLike]) -> Optional[str]:
    return None if p is None else os.path.abspath(os.fspath(p))


def _runs(variations: Variations) -> List[Parameters]:
    if isinstance(variations, (Grid, MonteCarlo)):
        return variations.variations()
    return [tuple(float(x) for x in run) for run in variations]


def iter_sweep(
    client: Any,
    base: ScenarioLike,
    variations: Variations,
    *,
    plant: Optional[PathLike] = None,
    controller: Optional[PathLike] = None,
    stop: Optional[float] = None,
    step: Optional[float] = None,
    batch_size: int = 1,
) -> Iterator[Dict[str, Any]]:
    """Yields the summary row of each run as soon as it finishes (in completion order).

    ``base`` is a scenario as :func:`flexlink_cosim.run` takes it (a file path is read by
    the workers, so it must exist there); ``plant``, ``controller`` and the FMU folder of
    :func:`flexlink_cosim.fmu_dir` must exist on the workers too (a shared file system).
    ``stop`` and ``step`` override the base's stop time and communication step (``--stop``,
    ``--step``).
    ``batch_size`` runs go into one Dask task: 1 streams each run; larger batches cut the
    scheduler's overhead for 10^5 runs and more. Runs of a worker that dies are run again
    elsewhere by Dask. An error that is not a run's own (a missing FMU, a bad scenario) is
    raised as :class:`flexlink_cosim.CosimError` and cancels the rest.
    """
    if batch_size < 1:
        raise CosimError("sweep: batch_size: {} must be at least 1".format(batch_size))
    kind, value = _source(base)
    if kind == "file":
        value = os.path.abspath(value)
    folder = fmu_dir()
    spec: Spec = (
        kind,
        value,
        _absolute(plant),
        _absolute(controller),
        stop,
        step,
        None if folder is None else str(folder),
    )
    runs = list(enumerate(_runs(variations)))
    if not runs:
        raise CosimError("sweep: no runs (an empty set of variations)")
    # Refused before anything runs, as by the CLI: the base and every variation's plant.
    _native.check_sweep(kind, value, [p for _, p in runs], *spec[2:])
    token = uuid.uuid4().hex[:12]
    futures = [
        client.submit(
            _run_batch,
            spec,
            runs[start : start + batch_size],
            key="flexlink-sweep-{}-{}".format(token, start),
            pure=False,
        )
        for start in range(0, len(runs), batch_size)
    ]
    pending = as_completed(futures, with_results=True, raise_errors=True)
    try:
        for _, rows in pending:
            for row in rows:
                yield row
    finally:
        client.cancel(futures)


def sweep(
    client: Any,
    base: ScenarioLike,
    variations: Variations,
    *,
    plant: Optional[PathLike] = None,
    controller: Optional[PathLike] = None,
    stop: Optional[float] = None,
    step: Optional[float] = None,
    batch_size: int = 1,
    progress: bool = True,
    on_row: Optional[Callable[[Dict[str, Any]], None]] = None,
) -> Any:
    """Runs every variation of ``base`` on the cluster of ``client`` and returns a pandas
    DataFrame with one row per run, in run order, with the columns of ``sweep.csv``.

    The arguments are those of :func:`iter_sweep`; ``progress`` shows a tqdm bar (a widget in
    notebooks), and ``on_row`` is called with each row as it arrives.
    """
    import pandas

    try:
        from tqdm.auto import tqdm
    except ImportError:  # the bar is optional
        tqdm = None
    runs = _runs(variations)
    bar = tqdm(total=len(runs), unit="run", desc="sweep") if (progress and tqdm) else None
    rows = []
    try:
        for row in iter_sweep(
            client,
            base,
            runs,
            plant=plant,
            controller=controller,
            stop=stop,
            step=step,
            batch_size=batch_size,
        ):
            rows.append(row)
            if bar is not None:
                bar.update(1)
            if on_row is not None:
                on_row(row)
    finally:
        if bar is not None:
            bar.close()
    rows.sort(key=lambda r: r["index"])
    return pandas.DataFrame(rows, columns=list(rows[0]) if rows else None)
