# `make bench` (not part of `make test`): the runner against fmpy's masters and a native loop,
# the sweep throughput and the plant integrator's work-precision (bench/README.md).
# Writes bench/results.json and bench/work_precision.svg in a few minutes.

# WHOLE_ROUNDS=N: the whole-process figures are the best of N alternating rounds (default 5 in
# `make bench`, 7 in `make bench-whole-run`).
bench: fmus runner $(VENV_PY)
	$(VENV_PY) bench/run_bench.py $(RELEASE_DIR)/cosim-runner bench/results.json

## Issue 15, target 2: the whole `cosim-runner run` with its three result files against
## --no-results, best of WHOLE_ROUNDS (default 7) alternating rounds each (bench/whole_run.py).
## WHOLE_AGAINST=PATH: another runner (say main's, copied aside) timed in the same rounds.
bench-whole-run: fmus runner
	$(PYTHON) bench/whole_run.py $(RELEASE_DIR)/cosim-runner $(or $(WHOLE_ROUNDS),7) $(WHOLE_AGAINST)

## Issue 15, target 5 only: the sweep rounds and the 1000-run timing at both steps
## (bench/run_bench.py --sweep-only, about 2.5 minutes), into $(or $(SWEEP_JSON),target/bench-sweep.json).
.PHONY: bench-sweep
bench-sweep: fmus runner
	$(PYTHON) bench/run_bench.py $(RELEASE_DIR)/cosim-runner $(or $(SWEEP_JSON),target/bench-sweep.json) --sweep-only
