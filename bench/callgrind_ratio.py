"""`make bench-callgrind` (also run by `make bench`): instructions per communication step at
h = 1e-4 s, counted with callgrind, of `cosim-runner run --no-results` on the default scenario
and of the native closed loop with the runner's live verifier (the runner's whole job without
FMI), and their ratio: issue 15's target 1 (method: bench/README.md, "Instruction counts").
Merges them into RESULTS_JSON under "callgrind_h1e-4", keeping everything else in it.

Usage: python bench/callgrind_ratio.py RUNNER NATIVE_LOOP_BINARY RESULTS_JSON
"""

import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
STEP = 1e-4
# A 2 s run minus a 1 s run removes the start-up; 10 000 steps lie between them.
SHORT, LONG = 1.0, 2.0


def instructions(args):
    done = subprocess.run(["valgrind", "--tool=callgrind", "--callgrind-out-file=/dev/null", *args],
                          capture_output=True, text=True, cwd=ROOT)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(args)}: {done.stderr[-2000:]}")
    return int(re.search(r"Collected : (\d+)", done.stderr)[1])


def per_step(command):
    steps = round((LONG - SHORT) / STEP)
    return (instructions(command(LONG)) - instructions(command(SHORT))) / steps


def main(argv):
    runner, native, results = os.path.abspath(argv[1]), os.path.abspath(argv[2]), argv[3]
    runner_ir = per_step(lambda stop: [runner, "run", "--step", repr(STEP), "--stop", repr(stop),
                                       "--no-results"])
    native_ir = per_step(lambda stop: [native, repr(STEP), repr(stop), "1", "1"])
    figures = {"runner_instructions_per_step": runner_ir,
               "native_verified_instructions_per_step": native_ir,
               "runner_over_native_verified": runner_ir / native_ir}
    report = {}
    if os.path.exists(results):
        with open(results) as f:
            report = json.load(f)
    report["callgrind_h1e-4"] = figures
    with open(results, "w") as f:
        json.dump(report, f, indent=2)
    print(f"callgrind at h = 1e-4 s: runner {runner_ir:.0f} instructions/step, native loop with "
          f"the verifier {native_ir:.0f}, ratio {figures['runner_over_native_verified']:.2f}")


if __name__ == "__main__":
    main(sys.argv)
