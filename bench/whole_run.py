#!/usr/bin/env python3
"""Issue 15, target 2: the wall time of the whole `cosim-runner run` process on the default
scenario with results.csv, verification.json and report.html written, against the same run with
--no-results, best of N runs each (interleaved, so that a burst of load hits both). The target
is a ratio of at most 2.

    python3 bench/whole_run.py [RUNNER] [REPEATS] [OTHER_RUNNER]
                                    (defaults: target/release/cosim-runner, 7, none)

(`make bench-whole-run WHOLE_ROUNDS=20` gives REPEATS 20.) The load average is recorded before
and after the rounds. With OTHER_RUNNER (`make bench-whole-run WHOLE_AGAINST=PATH`, e.g. a
copy of main's runner), each round runs both runners, one after the other, each with results
and with --no-results, and the figures of OTHER_RUNNER are printed too ("other"): side by
side under the same load.

Prints one JSON object. `whole_run(runner, repeats)` is what `make bench` (bench/run_bench.py)
can call to put the figures into bench/results.json.
"""
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def cpu():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def once(runner, results):
    """Wall and CPU seconds (user + system, both threads) of one whole run of the default
    scenario, and results.csv's size."""
    with tempfile.TemporaryDirectory() as out:
        args = [runner, "run", "--out", out] + ([] if results else ["--no-results"])
        cpu_before = cpu()
        started = time.perf_counter()
        done = subprocess.run(args, capture_output=True, text=True, cwd=ROOT)
        wall = time.perf_counter() - started
        cpu_s = cpu() - cpu_before
        if done.returncode != 0:
            raise RuntimeError(f"{' '.join(args)}: exit {done.returncode}: {done.stderr}")
        csv = os.path.join(out, "results.csv")
        size = os.path.getsize(csv) if results else 0
    return wall, cpu_s, size


def figures(with_results, without, cpu_with, cpu_without):
    best_with, best_without = min(with_results), min(without)
    return {
        "best_wall_s_with_results": best_with,
        "best_wall_s_no_results": best_without,
        "ratio_best_with_over_no_results": best_with / best_without,
        "best_cpu_s_with_results": min(cpu_with),
        "best_cpu_s_no_results": min(cpu_without),
        "samples_wall_s_with_results": with_results,
        "samples_wall_s_no_results": without,
    }


def whole_run(runner, repeats=7, other=None):
    runners = [runner] + ([other] if other else [])
    samples = {r: ([], [], [], []) for r in runners}
    size = 0
    load_before = os.getloadavg()
    for _ in range(repeats):
        for r in runners:
            with_results, without, cpu_with, cpu_without = samples[r]
            wall, cpu_s, size = once(r, True)
            with_results.append(wall)
            cpu_with.append(cpu_s)
            wall, cpu_s, _ = once(r, False)
            without.append(wall)
            cpu_without.append(cpu_s)
    result = {
        "scenario": "bump-disturbance-fuzzy (default, 10 s at h = 1e-4 s)",
        "repeats": repeats,
        **figures(*samples[runner]),
        "results_csv_bytes": size,
        "load_average_before": load_before,
        "load_average": os.getloadavg(),
        "target_ratio": 2.0,
    }
    if other:
        result["other"] = {"runner": other, **figures(*samples[other])}
    return result


def main(argv):
    runner = argv[1] if len(argv) > 1 else os.path.join(ROOT, "target/release/cosim-runner")
    repeats = int(argv[2]) if len(argv) > 2 else 7
    other = argv[3] if len(argv) > 3 else None
    print(json.dumps(whole_run(runner, repeats, other), indent=2))


if __name__ == "__main__":
    main(sys.argv)
