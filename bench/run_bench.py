"""`make bench`: times cosim-runner, fmpy's FMU2Slave Gauss-Seidel loop, fmpy's simulate_ssp and
the native closed loop (bare, and with the runner's live verifier) on the default scenario at
h = 1e-4 s and 1e-3 s, alternating, and writes the medians per communication step, the ratios,
the sweep throughput (1 vs all threads, full 10 s runs) and the work-precision points into
bench/results.json (method: bench/README.md).

Usage: python bench/run_bench.py RUNNER RESULTS_JSON
"""

import json
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PLANT = os.path.join(ROOT, "dist", "FlexibleLink.fmu")
CONTROLLER = os.path.join(ROOT, "dist", "FuzzyTSMC.fmu")
REPEATS = 5
# Simulated horizon per method and step (s); per-step times make them comparable.
HORIZONS = {
    1e-4: {"runner": 10.0, "gs": 1.0, "ssp": 0.1, "native": 10.0},
    1e-3: {"runner": 10.0, "gs": 10.0, "ssp": 1.0, "native": 10.0},
}
# The default scenario's full 10 s: 1000 runs on every core, and 9 rounds of 10 runs on one
# thread then 10 per core on every core for the speedup (short rounds, so that a burst of load
# from elsewhere spoils one ratio, not the median).
SWEEP_RUNS, SWEEP_ROUNDS, SWEEP_ROUND_RUNS, SWEEP_STOP = 1000, 9, 10, 10.0


def sh(args, **kw):
    return subprocess.run(args, check=True, capture_output=True, text=True, cwd=ROOT, **kw).stdout


def runner_once(runner, h, stop, results):
    args = [runner, "run", "--step", repr(h), "--stop", repr(stop)]
    with tempfile.TemporaryDirectory() as out:
        args += ["--out", out] if results else ["--no-results"]
        started = time.perf_counter()
        # At 1e-3 s the default scenario's decrease and rate checks fail, as the sampling study
        # expects, so the runner exits 1 after a complete run: that is a timing, not an error.
        done = subprocess.run(args, capture_output=True, text=True, cwd=ROOT)
        wall = time.perf_counter() - started
        if done.returncode != 0 and "checks expected to hold failed" not in done.stderr:
            raise RuntimeError(f"{' '.join(map(str, args))}: {done.stderr}")
        text = done.stdout
    m = re.search(r"(\d+) steps in ([\d.]+) s", text)
    return {"steps": int(m[1]), "stepping": float(m[2]), "wall": wall}


def python_once(mode, *args):
    return json.loads(sh([sys.executable, os.path.join(HERE, "fmpy_loop.py"), mode, *args]))


def native_once(h, stop, verify):
    text = sh(["cargo", "bench", "--quiet", "-p", "cosim-runner", "--bench", "native_loop",
               "--", repr(h), repr(stop), "1", "1" if verify else "0"])
    return json.loads(text.strip().splitlines()[-1])


def machine():
    model = "unknown"
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    return {"nproc": os.cpu_count(), "cpu_model": model, "load_average": os.getloadavg(),
            "rustc": sh(["rustc", "--version"]).strip(), "python": platform.python_version(),
            "date": time.strftime("%Y-%m-%dT%H:%M:%S%z")}


def loop_benchmarks(runner, ssp):
    out = {}
    for h, horizon in HORIZONS.items():
        samples = {k: [] for k in ("runner_no_results", "runner_with_results_wall",
                                   "runner_with_results_stepping", "fmpy_gs", "fmpy_ssp", "native",
                                   "native_verified")}
        for _ in range(REPEATS):
            r = runner_once(runner, h, horizon["runner"], False)
            samples["runner_no_results"].append(r["stepping"] / r["steps"])
            r = runner_once(runner, h, horizon["runner"], True)
            samples["runner_with_results_wall"].append(r["wall"] / r["steps"])
            samples["runner_with_results_stepping"].append(r["stepping"] / r["steps"])
            g = python_once("gs", PLANT, CONTROLLER, repr(h), repr(horizon["gs"]))
            samples["fmpy_gs"].append(g["seconds"] / g["steps"])
            s = python_once("ssp", ssp, repr(h), repr(horizon["ssp"]))
            samples["fmpy_ssp"].append(s["seconds"] / s["steps"])
            n = native_once(h, horizon["native"], False)
            samples["native"].append(n["seconds"][0] / n["steps"])
            n = native_once(h, horizon["native"], True)
            samples["native_verified"].append(n["seconds"][0] / n["steps"])
        med = {k: statistics.median(v) for k, v in samples.items()}
        out[f"h={h:g}"] = {
            "horizon_s": horizon,
            "median_us_per_step": {k: v * 1e6 for k, v in med.items()},
            "samples_us_per_step": {k: [x * 1e6 for x in v] for k, v in samples.items()},
            "runner_over_fmpy_gs": med["runner_no_results"] / med["fmpy_gs"],
            "runner_over_fmpy_ssp": med["runner_no_results"] / med["fmpy_ssp"],
            "runner_over_native": med["runner_no_results"] / med["native"],
            "runner_over_native_verified": med["runner_no_results"] / med["native_verified"],
            "runner_minus_native_us_per_step": (med["runner_no_results"] - med["native"]) * 1e6,
            # What the FMI boundary and the master add to the same job (verifier included).
            "runner_minus_native_verified_us_per_step":
                (med["runner_no_results"] - med["native_verified"]) * 1e6,
        }
    return out


def sweep_benchmark(runner):
    def once(threads, runs):
        with tempfile.TemporaryDirectory() as out:
            text = sh([runner, "sweep", "--repeat", str(runs), "--stop", repr(SWEEP_STOP),
                       "--threads", str(threads), "--out", out])
        m = re.search(r"(\d+) runs on (\d+) threads in ([\d.]+) s \(([\d.]+) runs/s\)", text)
        return {"runs": int(m[1]), "threads": int(m[2]), "seconds": float(m[3]),
                "runs_per_second": float(m[4])}
    cores = os.cpu_count() or 1
    # The speedup from rounds of one thread then every core, side by side (the load moves).
    rounds = []
    for _ in range(SWEEP_ROUNDS):
        single = once(1, SWEEP_ROUND_RUNS)
        parallel = once(cores, SWEEP_ROUND_RUNS * cores)
        rounds.append({"single_thread": single, "all_threads": parallel,
                       "speedup": parallel["runs_per_second"] / single["runs_per_second"]})
    full = once(cores, SWEEP_RUNS)
    return {"stop_s": SWEEP_STOP, "rounds": rounds,
            "speedup": statistics.median(r["speedup"] for r in rounds),
            "single_thread_runs_per_second":
                statistics.median(r["single_thread"]["runs_per_second"] for r in rounds),
            "all_threads_runs_per_second":
                statistics.median(r["all_threads"]["runs_per_second"] for r in rounds),
            "full": full}


def work_precision():
    svg = os.path.join(HERE, "work_precision.svg")
    text = sh(["cargo", "bench", "--quiet", "-p", "cosim-runner", "--bench", "work_precision",
               "--", svg])
    return [json.loads(line) for line in text.splitlines() if line.startswith("{")]


def main(argv):
    runner, results = os.path.abspath(argv[1]), argv[2]
    before = machine()
    with tempfile.TemporaryDirectory() as tmp:
        ssp = os.path.join(tmp, "bench.ssp")
        python_once("make-ssp", PLANT, CONTROLLER, ssp)
        native_once(1e-3, 0.01, False)  # build the bench binary before timing anything
        loops = loop_benchmarks(runner, ssp)
    sweep = sweep_benchmark(runner)
    points = work_precision()
    report = {"machine_before": before, "machine_after": machine(), "loops": loops,
              "sweep": sweep, "work_precision": points}
    with open(results, "w") as f:
        json.dump(report, f, indent=2)
    for key, r in loops.items():
        m = r["median_us_per_step"]
        print(f"{key}: " + ", ".join(f"{k} {v:.3f} us/step" for k, v in m.items()))
        print(f"  runner/fmpy_gs {r['runner_over_fmpy_gs']:.3f}, runner/ssp "
              f"{r['runner_over_fmpy_ssp']:.4f}, runner/native {r['runner_over_native']:.2f}, "
              f"runner/native_verified {r['runner_over_native_verified']:.2f} "
              f"(+{r['runner_minus_native_verified_us_per_step']:.3f} us/step)")
    full = sweep["full"]
    print(f"sweep: 1 thread {sweep['single_thread_runs_per_second']:.2f} runs/s, all threads "
          f"{sweep['all_threads_runs_per_second']:.2f} runs/s, median speedup "
          f"{sweep['speedup']:.2f}; {full['runs']} runs of {SWEEP_STOP} s on {full['threads']} "
          f"threads in {full['seconds']:.1f} s ({full['runs_per_second']:.2f} runs/s)")
    print(f"load average before {before['load_average']}, after {machine()['load_average']}")
    print(f"wrote {results} and bench/work_precision.svg")


if __name__ == "__main__":
    main(sys.argv)
