"""Throughput of ``flexlink_cosim.dask.sweep`` on 2 worker processes against 1.

Runs the sweep of the tests (a Monte Carlo of 200 runs of 1 s of the default scenario over the
uncertainty box) on a ``LocalCluster`` of 1 and then 2 single-threaded worker processes,
after a warm-up in which every worker opens its FMU pair, and prints the best of a few rounds
for each and their ratio. ``make bench-dask`` runs it; the figure is in python/README.md.

On a shared machine the ratio says as much about the other load as about Dask, so the bench
also times ``cosim-runner sweep`` on 1 and 2 threads right before, as a control: the
parallelism the machine offered at that moment.
"""

import argparse
import pathlib
import re
import subprocess
import time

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
        capture_output=True, text=True, check=True,
    ).stdout
    match = re.search(r"\(([0-9.]+) runs/s\)", printed)
    if match is None:
        raise SystemExit("bench: no runs/s in the output of cosim-runner sweep: " + printed)
    return float(match.group(1))


def throughput(workers: int, runs: int, stop: float, rounds: int, batch_size: int) -> float:
    """Best runs per second of wall time over ``rounds`` sweeps on ``workers`` processes."""
    with LocalCluster(
        n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster, Client(cluster) as client:
        sweep(client, BASE, MonteCarlo(8 * workers, seed=99, **BOX), stop=stop, progress=False)
        best = 0.0
        for seed in range(1, rounds + 1):
            started = time.perf_counter()
            frame = sweep(
                client, BASE, MonteCarlo(runs, seed=seed, **BOX), stop=stop,
                batch_size=batch_size, progress=False,
            )
            elapsed = time.perf_counter() - started
            if frame["error"].notna().any():
                raise SystemExit("bench: a run failed: {}".format(frame["error"].dropna().iloc[0]))
            best = max(best, len(frame) / elapsed)
        return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=200, help="runs per sweep (200)")
    parser.add_argument("--stop", type=float, default=1.0, help="stop time of each run in s (1)")
    parser.add_argument("--rounds", type=int, default=3, help="sweeps per cluster size (3)")
    parser.add_argument("--batch-size", type=int, default=1, help="runs per Dask task (1)")
    parser.add_argument("--runner", type=pathlib.Path, default=RUNNER, help="the CLI, for the control")
    args = parser.parse_args()
    if args.runner.exists():
        cli = [cli_throughput(args.runner, t, args.runs, args.stop) for t in (1, 2)]
        print(
            "control: cosim-runner sweep, 1 thread {:.1f} runs/s, 2 threads {:.1f} runs/s, "
            "speedup {:.2f}".format(cli[0], cli[1], cli[1] / cli[0])
        )
    one = throughput(1, args.runs, args.stop, args.rounds, args.batch_size)
    two = throughput(2, args.runs, args.stop, args.rounds, args.batch_size)
    print(
        "dask sweep, {} runs of {} s, batch size {}, best of {} rounds: 1 worker {:.1f} runs/s, "
        "2 workers {:.1f} runs/s, speedup {:.2f}".format(
            args.runs, args.stop, args.batch_size, args.rounds, one, two, two / one
        )
    )


if __name__ == "__main__":
    main()
