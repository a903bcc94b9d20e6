"""`make bench`: times cosim-runner, fmpy's FMU2Slave Gauss-Seidel loop, fmpy's simulate_ssp and
the native closed loop (bare, and with the runner's live verifier) on the default scenario at
h = 1e-4 s and 1e-3 s, alternating, and writes the medians per communication step, the ratios,
the callgrind instruction counts per communication step (runner, native with and without the
verifier; issue 15 targets 1 and 3), the whole process of `cosim-runner run` with results
against `--no-results` and against fmpy's FMU2Slave loop (best of several, side by side; targets
2 and 4), the sweep throughput at both steps (runs per second per core on 1 and on all threads,
full 10 s runs; target 5) and the work-precision points into bench/results.json (method:
bench/README.md).

Usage: python bench/run_bench.py RUNNER RESULTS_JSON [--sweep-only]

--sweep-only (`make bench-sweep`): only the two sweep sections, with the machine description,
into RESULTS_JSON.
"""

import json
import os
import platform
import re
import resource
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
# The default scenario's full 10 s: 1000 runs on every core, and SWEEP_ROUNDS rounds of
# SWEEP_ROUND_RUNS[h] runs per thread on one thread and on every core, in alternating order
# (ABBA: one thread first in even rounds, every core first in odd ones, so that a load that
# rises or falls through the rounds favours neither side). A sweep of a round lasts about 2 s
# at either step. In the 10-run rounds used before (0.55 s at 1e-4 s) a worker left without
# work while the other finished its last run cost up to 4 % of a two-thread sweep (the sweep's
# `workers:` line), and the CPU time per run moved by up to 10 % from one sweep to the next.
# Each sweep records what the machine gave it (run-queue waiting, stolen time, load average):
# on a machine shared between sessions, a sweep whose session competes with another one gets
# its share, not its cores, and its speedup says so.
SWEEP_RUNS, SWEEP_ROUNDS, SWEEP_STOP = 1000, 9, 10.0
SWEEP_ROUND_RUNS = {1e-4: 40, 1e-3: 100}
# A sweep whose worker threads waited on the run queue for more than this share of their busy
# time did not have its cores: counted in `rounds_waiting_for_a_cpu`, still in every median.
SWEEP_WAIT_LIMIT = 0.02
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


def cpu_ticks():
    """The machine's CPU time so far from /proc/stat (clock ticks): (all, stolen by the
    hypervisor)."""
    with open("/proc/stat") as f:
        fields = [int(x) for x in f.readline().split()[1:]]
    return sum(fields), fields[7] if len(fields) > 7 else 0


def spread(values):
    """min, quartiles and max of `values` (the quartiles by statistics.quantiles, inclusive)."""
    values = sorted(values)
    if len(values) < 2:
        return {"min": values[0], "q1": values[0], "median": values[0], "q3": values[0],
                "max": values[0]}
    q1, median, q3 = statistics.quantiles(values, n=4, method="inclusive")
    return {"min": values[0], "q1": q1, "median": median, "q3": q3, "max": values[-1]}


def sweep_once(runner, h, threads, runs):
    """One `cosim-runner sweep` of `runs` runs of the default scenario on `threads` threads:
    its own rate, and what the machine gave it: the process's CPU time (getrusage of the
    children; it is the only child to end meanwhile), each worker's busy, on-CPU and run-queue
    waiting time (the sweep's `workers:` line), the share of the machine's CPU time the
    hypervisor stole meanwhile, and the load average before."""
    with tempfile.TemporaryDirectory() as out:
        args = [runner, "sweep", "--repeat", str(runs), "--stop", repr(SWEEP_STOP), "--step",
                repr(h), "--threads", str(threads), "--out", out, "--plant", PLANT,
                "--controller", CONTROLLER]
        load = os.getloadavg()
        ticks = cpu_ticks()
        children = resource.getrusage(resource.RUSAGE_CHILDREN)
        started = time.perf_counter()
        process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                   text=True, cwd=ROOT)
        text, errors = process.communicate()
        wall = time.perf_counter() - started
        usage = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (usage.ru_utime + usage.ru_stime) - (children.ru_utime + children.ru_stime)
        after = cpu_ticks()
    # At 1e-3 s every run completes with the checks the sampling study expects to fail
    # failing, and the sweep exits 1: a timing, not an error.
    if process.returncode != 0 and "had checks expected to hold failing" not in errors:
        raise RuntimeError(f"{' '.join(args)}: {errors}")
    m = re.search(r"(\d+) runs on (\d+) threads in ([\d.]+) s \(([\d.]+) runs/s\)", text)
    workers = [{"runs": int(w[0]), "busy_s": float(w[1]), "on_cpu_s": float(w[2]),
                "waiting_s": float(w[3])}
               for w in re.findall(r"(\d+) runs busy ([\d.]+) s \(on a CPU ([\d.]+) s, "
                                   r"waiting for one ([\d.]+) s\)", text)]
    seconds = float(m[3])
    busy = sum(w["busy_s"] for w in workers)
    return {"runs": int(m[1]), "threads": int(m[2]), "seconds": seconds,
            "runs_per_second": float(m[4]), "wall_s": wall, "load_average_before": load,
            "workers": workers,
            # Of the workers' time from the sweep's start to its end: without work (waiting
            # for another's last run), and runnable but waiting for a CPU.
            "workers_idle_fraction": 1 - busy / (len(workers) * seconds) if workers else None,
            "run_queue_wait_fraction":
                sum(w["waiting_s"] for w in workers) / busy if busy else None,
            # Neither on a CPU nor waiting for one: blocked (files, the FMUs' folders).
            "blocked_fraction":
                1 - sum(w["on_cpu_s"] + w["waiting_s"] for w in workers) / busy if busy else None,
            "cpu_s_per_run": sum(w["on_cpu_s"] for w in workers) / int(m[1]) if workers else None,
            # The process's whole CPU time over its wall time (start-up and summary included).
            "cpu_s": cpu, "cores_used": cpu / wall,
            "steal_fraction": (after[1] - ticks[1]) / max(after[0] - ticks[0], 1)}


def speedup_factors(single, parallel, cores):
    """A round's speedup as the product of what made it (None without the workers' accounts):
    speedup = cores * cpu_per_run_ratio * workers_busy_ratio * on_cpu_ratio, where
    cpu_per_run_ratio is the CPU time per run on one thread over that on every core (the cores
    and the host slowing each other), workers_busy_ratio is (1 - idle) of every core over that
    of one thread (the program: a worker without work at the end), and on_cpu_ratio is
    (1 - waiting - blocked) of every core over that of one thread (the machine's other sessions
    on the run queue, and the program's files). It is an identity of these definitions: the
    product equals the measured speedup up to the rounding of the printed times."""
    sides = (single, parallel)
    if any(s["cpu_s_per_run"] is None for s in sides):
        return None
    busy = [1 - s["workers_idle_fraction"] for s in sides]
    on_cpu = [1 - s["run_queue_wait_fraction"] - s["blocked_fraction"] for s in sides]
    factors = {"cores": cores,
               "cpu_per_run_ratio": single["cpu_s_per_run"] / parallel["cpu_s_per_run"],
               "workers_busy_ratio": busy[1] / busy[0],
               "on_cpu_ratio": on_cpu[1] / on_cpu[0]}
    factors["product"] = (cores * factors["cpu_per_run_ratio"] * factors["workers_busy_ratio"]
                          * factors["on_cpu_ratio"])
    return factors


def sweep_benchmark(runner, h, full_runs):
    """Sweeps of the default scenario's full 10 s at step h: the speedup of all cores over one
    from SWEEP_ROUNDS alternating rounds of SWEEP_ROUND_RUNS[h] runs per thread, then
    `full_runs` runs on all cores (none for 0)."""
    cores = os.cpu_count() or 1
    per_thread = SWEEP_ROUND_RUNS[h]
    rounds = []
    for k in range(SWEEP_ROUNDS):
        if k % 2 == 0:
            single = sweep_once(runner, h, 1, per_thread)
            parallel = sweep_once(runner, h, cores, per_thread * cores)
        else:
            parallel = sweep_once(runner, h, cores, per_thread * cores)
            single = sweep_once(runner, h, 1, per_thread)
        rounds.append({"single_thread": single, "all_threads": parallel,
                       "single_thread_first": k % 2 == 0,
                       "speedup": parallel["runs_per_second"] / single["runs_per_second"],
                       # CPU time per run on one thread over that on every core: below 1 when
                       # the cores slow each other (caches, memory, the host).
                       "cpu_per_run_ratio": single["cpu_s_per_run"] / parallel["cpu_s_per_run"]
                       if single["cpu_s_per_run"] and parallel["cpu_s_per_run"] else None,
                       "speedup_factors": speedup_factors(single, parallel, cores)})
    full = sweep_once(runner, h, cores, full_runs) if full_runs else None
    single = statistics.median(r["single_thread"]["runs_per_second"] for r in rounds)
    every = statistics.median(r["all_threads"]["runs_per_second"] for r in rounds)
    waited = [r for r in rounds
              if any((s["run_queue_wait_fraction"] or 0) > SWEEP_WAIT_LIMIT
                     for s in (r["single_thread"], r["all_threads"]))]
    if full:
        full["speedup_over_single_thread"] = full["runs_per_second"] / single
        # The same against each round's one-thread rate.
        full["speedup_over_single_thread_spread"] = spread(
            [full["runs_per_second"] / r["single_thread"]["runs_per_second"] for r in rounds])
    # The speedup on the cores themselves: the rounds in which neither sweep waited for a CPU
    # (none when every round did; the median of all rounds above is kept either way).
    undisturbed = [r["speedup"] for r in rounds if r not in waited]
    return {"step_s": h, "stop_s": SWEEP_STOP, "cores": cores, "rounds": rounds,
            "round_runs_per_thread": per_thread,
            "speedup": statistics.median(r["speedup"] for r in rounds),
            "speedup_spread": spread([r["speedup"] for r in rounds]),
            "single_thread_runs_per_second": single,
            "single_thread_runs_per_second_spread":
                spread([r["single_thread"]["runs_per_second"] for r in rounds]),
            "all_threads_runs_per_second": every,
            "all_threads_runs_per_second_spread":
                spread([r["all_threads"]["runs_per_second"] for r in rounds]),
            # Runs per second per core: one thread on one core, and all threads over all cores.
            "runs_per_second_per_core": {"one_thread": single, "all_threads": every / cores},
            "run_queue_wait_limit": SWEEP_WAIT_LIMIT,
            "rounds_waiting_for_a_cpu": len(waited),
            # Each factor's median over the rounds (see speedup_factors).
            "speedup_factors_median": {
                k: statistics.median(r["speedup_factors"][k] for r in rounds)
                for k in ("cpu_per_run_ratio", "workers_busy_ratio", "on_cpu_ratio")}
            if all(r["speedup_factors"] for r in rounds) else None,
            "speedup_of_rounds_with_their_cores":
                {"rounds": len(undisturbed), "speedup": statistics.median(undisturbed),
                 "spread": spread(undisturbed)} if undisturbed else None,
            "full": full}


def work_precision():
    svg = os.path.join(HERE, "work_precision.svg")
    text = sh(["cargo", "bench", "--quiet", "-p", "cosim-runner", "--bench", "work_precision",
               "--", svg])
    return [json.loads(line) for line in text.splitlines() if line.startswith("{")]


def print_sweeps(sweep, sweep_coarse):
    """The sweep figures: rates, the median speedup of the rounds with its spread, the rounds
    whose sweeps waited for a CPU, and the 1000-run timing."""
    for s in (sweep_coarse, sweep):
        r = s["speedup_spread"]
        print(f"sweep at h = {s['step_s']:g}: 1 thread {s['single_thread_runs_per_second']:.2f} "
              f"runs/s, all threads {s['all_threads_runs_per_second']:.2f} runs/s, median "
              f"speedup {s['speedup']:.2f} of {len(s['rounds'])} rounds of "
              f"{s['round_runs_per_thread']} runs per thread (min {r['min']:.2f}, quartiles "
              f"{r['q1']:.2f} to {r['q3']:.2f}, max {r['max']:.2f}); "
              f"{s['rounds_waiting_for_a_cpu']} rounds waited for a CPU more than "
              f"{100 * s['run_queue_wait_limit']:.0f} %")
        m = s["speedup_factors_median"]
        if m:
            print(f"  median factors: CPU per run, one thread over all {m['cpu_per_run_ratio']:.3f}; "
                  f"workers busy {m['workers_busy_ratio']:.4f}; on a CPU {m['on_cpu_ratio']:.3f}")
        u = s["speedup_of_rounds_with_their_cores"]
        if u:
            print(f"  the {u['rounds']} rounds that had their cores: median speedup "
                  f"{u['speedup']:.2f} (min {u['spread']['min']:.2f}, max {u['spread']['max']:.2f})")
    full = sweep["full"]
    f = full["speedup_over_single_thread_spread"]
    print(f"sweep: {full['runs']} runs of {SWEEP_STOP} s on {full['threads']} threads in "
          f"{full['seconds']:.1f} s ({full['runs_per_second']:.2f} runs/s, "
          f"{full['speedup_over_single_thread']:.2f} times the median one-thread rate, "
          f"{f['min']:.2f} to {f['max']:.2f} against each round's; waited for a CPU "
          f"{100 * full['run_queue_wait_fraction']:.1f} % of the time)")


def main(argv):
    runner, results = os.path.abspath(argv[1]), argv[2]
    if argv[3:] not in ([], ["--sweep-only"]):
        raise SystemExit(f"unknown arguments {argv[3:]}; usage: {__doc__.split('Usage: ')[1]}")
    rounds = whole_rounds()
    before = machine()
    if argv[3:] == ["--sweep-only"]:
        sweep = sweep_benchmark(runner, 1e-4, SWEEP_RUNS)
        sweep_coarse = sweep_benchmark(runner, 1e-3, 0)
        with open(results, "w") as f:
            json.dump({"machine_before": before, "machine_after": machine(), "sweep": sweep,
                       "sweep_h1e-3": sweep_coarse}, f, indent=2)
        print_sweeps(sweep, sweep_coarse)
        print(f"load average before {before['load_average']}, after {machine()['load_average']}")
        print(f"wrote {results}")
        return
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
    print_sweeps(sweep, sweep_coarse)
    print(f"load average before {before['load_average']}, after {machine()['load_average']}")
    print(f"wrote {results} and bench/work_precision.svg")


if __name__ == "__main__":
    main(sys.argv)
