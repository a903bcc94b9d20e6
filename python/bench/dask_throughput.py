"""Throughput of ``flexlink_cosim.dask.sweep`` on 2 worker processes against 1.

Runs the sweep of the tests (a Monte Carlo of 200 runs of 1 s of the default scenario over the
uncertainty box) on a ``LocalCluster`` of 1 and then 2 single-threaded worker processes,
after a warm-up in which every worker opens its FMU pair. The rounds alternate between the
two sizes; it prints the best of each size, their ratio and the median ratio of the rounds.
``make bench-dask`` runs it; the figure is in python/README.md.

On a shared machine the ratio says as much about the other load as about Dask, so the bench
also times ``cosim-runner sweep`` on 1 and 2 threads right before, as a control: the
parallelism the machine offered at that moment.
"""

import argparse
import pathlib
import re
import statistics
import subprocess
import time
from typing import List, Tuple

from distributed import Client, LocalCluster

from flexlink_cosim import MonteCarlo
from flexlink_cosim.dask import sweep

BASE = "bump-disturbance-fuzzy"
BOX = {"payload": (0.0, 0.0167), "length": (0.22, 0.242), "d0": (0.0005, 0.002)}
RUNNER = pathlib.Path(__file__).resolve().parents[2] / "target" / "release" / "cosim-runner"


def cli_throughput(runner: pathlib.Path, threads: int, runs: int, stop: float) -> float:
    """Runs per second that ``cosim-runner sweep`` reports for the same kind of sweep."""
    printed = subprocess.run(
        [
            str(runner), "sweep", BASE, "--stop", str(stop), "--monte-carlo", str(runs),
            "--seed", "1", "--threads", str(threads), "--out", "out/bench-dask-cli",
            *("--{}={},{}".format(k, *v) for k, v in BOX.items()),
        ],
        # It exits 1 when a check expected to hold fails, which 1 s runs do; only its
        # figure counts here.
        capture_output=True, text=True, check=False,
    ).stdout
    match = re.search(r"\(([0-9.]+) runs/s\)", printed)
    if match is None:
        raise SystemExit("bench: no runs/s in the output of cosim-runner sweep: " + printed)
    return float(match.group(1))


def one_round(client: Client, runs: int, stop: float, seed: int, batch_size: int) -> float:
    """Runs per second of wall time of one sweep."""
    started = time.perf_counter()
    frame = sweep(
        client, BASE, MonteCarlo(runs, seed=seed, **BOX), stop=stop,
        batch_size=batch_size, progress=False,
    )
    elapsed = time.perf_counter() - started
    if frame["error"].notna().any():
        raise SystemExit("bench: a run failed: {}".format(frame["error"].dropna().iloc[0]))
    return len(frame) / elapsed


def throughput(workers: int, runs: int, stop: float, seed: int, batch_size: int) -> float:
    """Runs per second of one sweep on a fresh cluster of ``workers`` processes, after a
    warm-up in which each worker opens its FMU pair."""
    with LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster, Client(cluster) as client:
        sweep(client, BASE, MonteCarlo(8 * workers, seed=99, **BOX), stop=stop, progress=False)
        return one_round(client, runs, stop, seed, batch_size)


def throughputs(runs: int, stop: float, rounds: int, batch_size: int) -> List[Tuple[float, float]]:
    """``(1 worker, 2 workers)`` runs per second of each round. The rounds alternate between
    the two sizes, so that a change in the machine's other load falls on both alike (one
    cluster at a time: distributed does not take two local clusters in one process well)."""
    return [
        (throughput(1, runs, stop, seed, batch_size), throughput(2, runs, stop, seed, batch_size))
        for seed in range(1, rounds + 1)
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=200, help="runs per sweep (200)")
    parser.add_argument("--stop", type=float, default=1.0, help="stop time of each run in s (1)")
    parser.add_argument("--rounds", type=int, default=5, help="sweeps per cluster size (5)")
    parser.add_argument("--batch-size", type=int, default=1, help="runs per Dask task (1)")
    parser.add_argument("--runner", type=pathlib.Path, default=RUNNER, help="the CLI, for the control")
    args = parser.parse_args()
    if args.runner.exists():
        cli = [cli_throughput(args.runner, t, args.runs, args.stop) for t in (1, 2)]
        print(
            "control: cosim-runner sweep, 1 thread {:.1f} runs/s, 2 threads {:.1f} runs/s, "
            "speedup {:.2f}".format(cli[0], cli[1], cli[1] / cli[0])
        )
    pairs = throughputs(args.runs, args.stop, args.rounds, args.batch_size)
    one = max(p[0] for p in pairs)
    two = max(p[1] for p in pairs)
    ratio = statistics.median(b / a for a, b in pairs)
    print(
        "dask sweep, {} runs of {} s, batch size {}, {} alternating rounds: best 1 worker "
        "{:.1f} runs/s, best 2 workers {:.1f} runs/s, speedup {:.2f} (best), {:.2f} (median of "
        "the rounds)".format(
            args.runs, args.stop, args.batch_size, args.rounds, one, two, two / one, ratio
        )
    )


if __name__ == "__main__":
    main()
