# `make bench` (not part of `make test`): the runner against fmpy's masters and a native loop,
# the sweep throughput and the plant integrator's work-precision (bench/README.md).
# Writes bench/results.json and bench/work_precision.svg in a few minutes.

bench: fmus runner $(VENV_PY)
	$(VENV_PY) bench/run_bench.py $(RELEASE_DIR)/cosim-runner bench/results.json

## Issue 15, target 2: the whole `cosim-runner run` with its three result files against
## --no-results, best of 7 each (bench/whole_run.py; run_bench.py can call whole_run()).
bench-whole-run: fmus runner
	$(PYTHON) bench/whole_run.py $(RELEASE_DIR)/cosim-runner 7
