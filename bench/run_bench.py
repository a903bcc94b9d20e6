"""`make bench`: times cosim-runner, fmpy's FMU2Slave Gauss-Seidel loop, fmpy's simulate_ssp and
the native closed loop (bare, and with the runner's live verifier) on the default scenario at
h = 1e-4 s and 1e-3 s, alternating, and writes the medians per communication step, the ratios,
the callgrind instruction counts per communication step (runner, native with and without the
verifier; issue 15 targets 1 and 3), the whole process of `cosim-runner run` with results
against `--no-results` and against fmpy's FMU2Slave loop (best of several, side by side; targets
2 and 4), the sweep throughput at both steps (runs per second per core on 1 and on all threads,
full 10 s runs; target 5) and the work-precision points into bench/results.json (method:
bench/README.md).

Usage: python bench/run_bench.py RUNNER RESULTS_JSON
"""

import json
import os
import platform
import re
import shutil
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
# callgrind: instructions per communication step at h = 1e-4 s from the difference of a 2 s and a
# 1 s run (the start-up cancels), divided by the 10 000 steps between them.
CALLGRIND_STEP, CALLGRIND_STOPS = 1e-4, (1.0, 2.0)
# Whole processes, best of this many side by side (alternating) rounds of the default scenario;
# `WHOLE_ROUNDS=20 make bench` takes more (a best-of needs enough rounds to catch a quiet
# moment of a loaded machine).
WHOLE_RUNS = 5


def whole_rounds():
    """The rounds of the whole-process figures: WHOLE_ROUNDS from the environment, else
    WHOLE_RUNS."""
    text = os.environ.get("WHOLE_ROUNDS", "")
    if not text:
        return WHOLE_RUNS
    if not text.isdigit() or int(text) < 1:
        raise SystemExit(f"WHOLE_ROUNDS must be a positive whole number, not {text!r}")
    return int(text)


def sh(args, **kw):
    return subprocess.run(args, check=True, capture_output=True, text=True, cwd=ROOT, **kw).stdout


def runner_once(runner, h, stop, results):
    args = [runner, "run", "--step", repr(h), "--stop", repr(stop), "--plant", PLANT,
            "--controller", CONTROLLER]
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


def native_executable():
    """The path of the built native_loop benchmark (callgrind runs it directly)."""
    text = sh(["cargo", "bench", "--no-run", "--quiet", "-p", "cosim-runner", "--bench",
               "native_loop", "--message-format=json"])
    for line in text.splitlines():
        message = json.loads(line)
        if message.get("reason") == "compiler-artifact" and message.get("executable") and \
                message["target"]["name"] == "native_loop":
            return message["executable"]
    raise RuntimeError("cargo bench --no-run: no native_loop executable")


def instructions(args):
    """Instructions callgrind counts for the whole process `args` (exit code 0 required)."""
    done = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null",
                           *map(str, args)], capture_output=True, text=True, cwd=ROOT)
    m = re.search(r"Collected : (\d+)", done.stderr)
    if done.returncode != 0 or not m:
        raise RuntimeError(f"callgrind {' '.join(map(str, args))}: exit {done.returncode}: "
                           f"{done.stderr[-400:]}")
    return int(m[1])


def callgrind_figures(runner):
    """Instructions per communication step at 1e-4 s (targets 1 and 3 of issue 15)."""
    if shutil.which("valgrind") is None:
        return {"skipped": "valgrind is not installed (make system-packages)"}
    native = native_executable()
    h, (short, long) = CALLGRIND_STEP, CALLGRIND_STOPS
    steps = round((long - short) / h)
    commands = {
        "runner": lambda stop: [runner, "run", "--step", repr(h), "--stop", repr(stop),
                                "--no-results", "--plant", PLANT, "--controller", CONTROLLER],
        "native": lambda stop: [native, repr(h), repr(stop), "1", "0"],
        "native_verified": lambda stop: [native, repr(h), repr(stop), "1", "1"],
    }
    per_step = {}
    for name, command in commands.items():
        counts = [instructions(command(stop)) for stop in (short, long)]
        per_step[name] = (counts[1] - counts[0]) / steps
    return {
        "step_s": h,
        "stops_s": [short, long],
        "instructions_per_step": per_step,
        # Target 1: at most 1.3. Target 3: the native loop at most 1800 instructions per step.
        "runner_over_native_verified": per_step["runner"] / per_step["native_verified"],
        "runner_over_native": per_step["runner"] / per_step["native"],
        "native_verified_over_native": per_step["native_verified"] / per_step["native"],
    }


def whole_process_figures(runner, rounds):
    """Whole processes of the default scenario's full run at both steps, best of `rounds`,
    alternating: `cosim-runner run` with results (results.csv, verification.json, report.html)
    and with `--no-results` (target 2: at most 2), and fmpy's FMU2Slave Gauss-Seidel loop as a
    whole Python process (interpreter, import, extraction, loop; it records nothing) against the
    runner with results (target 4)."""
    out = {}
    for h in HORIZONS:
        stop = HORIZONS[h]["runner"]
        walls = {"runner_with_results": [], "runner_no_results": [], "fmpy_gs": []}
        load_before = os.getloadavg()
        for _ in range(rounds):
            walls["runner_with_results"].append(runner_once(runner, h, stop, True)["wall"])
            walls["runner_no_results"].append(runner_once(runner, h, stop, False)["wall"])
            started = time.perf_counter()
            python_once("gs", PLANT, CONTROLLER, repr(h), repr(stop))
            walls["fmpy_gs"].append(time.perf_counter() - started)
        best = {k: min(v) for k, v in walls.items()}
        out[f"h={h:g}"] = {
            "stop_s": stop,
            "rounds": rounds,
            "load_average_before": load_before,
            "load_average_after": os.getloadavg(),
            "best_wall_s": best,
            "samples_wall_s": walls,
            "with_results_over_no_results":
                best["runner_with_results"] / best["runner_no_results"],
            "fmpy_gs_over_runner_with_results":
                best["fmpy_gs"] / best["runner_with_results"],
        }
    return out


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


def sweep_benchmark(runner, h, full_runs):
    """Sweeps of the default scenario's full 10 s at step h: the speedup of all cores over one
    from alternating rounds, then `full_runs` runs on all cores (none for 0)."""
    def once(threads, runs):
        with tempfile.TemporaryDirectory() as out:
            args = [runner, "sweep", "--repeat", str(runs), "--stop", repr(SWEEP_STOP), "--step",
                    repr(h), "--threads", str(threads), "--out", out, "--plant", PLANT,
                    "--controller", CONTROLLER]
            done = subprocess.run(args, capture_output=True, text=True, cwd=ROOT)
            text = done.stdout
        # At 1e-3 s every run completes with the checks the sampling study expects to fail
        # failing, and the sweep exits 1: a timing, not an error.
        if done.returncode != 0 and "had checks expected to hold failing" not in done.stderr:
            raise RuntimeError(f"{' '.join(args)}: {done.stderr}")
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
    full = once(cores, full_runs) if full_runs else None
    single = statistics.median(r["single_thread"]["runs_per_second"] for r in rounds)
    every = statistics.median(r["all_threads"]["runs_per_second"] for r in rounds)
    return {"step_s": h, "stop_s": SWEEP_STOP, "cores": cores, "rounds": rounds,
            "speedup": statistics.median(r["speedup"] for r in rounds),
            "single_thread_runs_per_second": single,
            "all_threads_runs_per_second": every,
            # Runs per second per core: one thread on one core, and all threads over all cores.
            "runs_per_second_per_core": {"one_thread": single, "all_threads": every / cores},
            "full": full}


def work_precision():
    svg = os.path.join(HERE, "work_precision.svg")
    text = sh(["cargo", "bench", "--quiet", "-p", "cosim-runner", "--bench", "work_precision",
               "--", svg])
    return [json.loads(line) for line in text.splitlines() if line.startswith("{")]


def main(argv):
    runner, results = os.path.abspath(argv[1]), argv[2]
    rounds = whole_rounds()
    before = machine()
    with tempfile.TemporaryDirectory() as tmp:
        ssp = os.path.join(tmp, "bench.ssp")
        python_once("make-ssp", PLANT, CONTROLLER, ssp)
        native_once(1e-3, 0.01, False)  # build the bench binary before timing anything
        loops = loop_benchmarks(runner, ssp)
    whole = whole_process_figures(runner, rounds)
    counts = callgrind_figures(runner)
    sweep = sweep_benchmark(runner, 1e-4, SWEEP_RUNS)
    sweep_coarse = sweep_benchmark(runner, 1e-3, 0)
    points = work_precision()
    report = {"machine_before": before, "machine_after": machine(), "loops": loops,
              "whole_process": whole, "callgrind": counts, "sweep": sweep,
              "sweep_h1e-3": sweep_coarse, "work_precision": points}
    with open(results, "w") as f:
        json.dump(report, f, indent=2)
    for key, r in loops.items():
        m = r["median_us_per_step"]
        print(f"{key}: " + ", ".join(f"{k} {v:.3f} us/step" for k, v in m.items()))
        print(f"  runner/fmpy_gs {r['runner_over_fmpy_gs']:.3f}, runner/ssp "
              f"{r['runner_over_fmpy_ssp']:.4f}, runner/native {r['runner_over_native']:.2f}, "
              f"runner/native_verified {r['runner_over_native_verified']:.2f} "
              f"(+{r['runner_minus_native_verified_us_per_step']:.3f} us/step)")
    for key, r in whole.items():
        b = r["best_wall_s"]
        print(f"whole process {key}, best of {r['rounds']}: run with results "
              f"{b['runner_with_results']:.3f} s, --no-results {b['runner_no_results']:.3f} s (ratio "
              f"{r['with_results_over_no_results']:.2f}), fmpy FMU2Slave {b['fmpy_gs']:.3f} s "
              f"({r['fmpy_gs_over_runner_with_results']:.1f}x the runner with results)")
    if "instructions_per_step" in counts:
        i = counts["instructions_per_step"]
        print(f"callgrind at 1e-4 s: runner {i['runner']:.0f}, native + verifier "
              f"{i['native_verified']:.0f}, native {i['native']:.0f} instructions per step; "
              f"runner/native+verifier {counts['runner_over_native_verified']:.2f}")
    else:
        print(f"callgrind: {counts['skipped']}")
    for s in (sweep_coarse,):
        print(f"sweep at h = {s['step_s']:g}: 1 thread {s['single_thread_runs_per_second']:.2f} "
              f"runs/s, all threads {s['all_threads_runs_per_second']:.2f} runs/s, median "
              f"speedup {s['speedup']:.2f}")
    full = sweep["full"]
    print(f"sweep: 1 thread {sweep['single_thread_runs_per_second']:.2f} runs/s, all threads "
          f"{sweep['all_threads_runs_per_second']:.2f} runs/s, median speedup "
          f"{sweep['speedup']:.2f}; {full['runs']} runs of {SWEEP_STOP} s on {full['threads']} "
          f"threads in {full['seconds']:.1f} s ({full['runs_per_second']:.2f} runs/s)")
    print(f"load average before {before['load_average']}, after {machine()['load_average']}")
    print(f"wrote {results} and bench/work_precision.svg")


if __name__ == "__main__":
    main(sys.argv)
