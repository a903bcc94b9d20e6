# Entry points: `make run` (build both FMUs, run the default scenario, write the report into out/)
# and `make test` (every Rust and Python test). See README.md.

CARGO        ?= cargo
PYTHON       ?= python3
VENV         := .venv
VENV_PY      := $(VENV)/bin/python
RELEASE_DIR  := target/release
DIST         := dist
OUT          := out

PLANT_SO      := $(RELEASE_DIR)/libflexible_link.so
CONTROLLER_SO := $(RELEASE_DIR)/libfuzzy_tsmc.so

.PHONY: lint system-packages all fmus runner model-descriptions run test test-rust test-python python-pkg test-python-pkg test-c venv bench bench-dask crosscheck compare-results clean monte-carlo long-run bench-whole-run

all: fmus

## Regenerate modelDescription/*.xml from the variable tables in the FMU crates.
model-descriptions:
	$(CARGO) run --quiet --release -p fmu-plant --bin flexible-link-model-description > modelDescription/FlexibleLink.xml
	$(CARGO) run --quiet --release -p fmu-controller --bin fuzzy-tsmc-model-description > modelDescription/FuzzyTSMC.xml

## Build the release cdylibs and pack dist/FlexibleLink.fmu and dist/FuzzyTSMC.fmu.
fmus:
	$(CARGO) build --release -p fmu-plant -p fmu-controller -p fmu-pack
	$(RELEASE_DIR)/fmu-pack --model-description modelDescription/FlexibleLink.xml \
		--library $(PLANT_SO) --output $(DIST)/FlexibleLink.fmu
	$(RELEASE_DIR)/fmu-pack --model-description modelDescription/FuzzyTSMC.xml \
		--library $(CONTROLLER_SO) --output $(DIST)/FuzzyTSMC.fmu

## The release build of the co-simulation master.
runner:
	$(CARGO) build --release -p cosim-runner

## The main job on built-in defaults.
run: fmus
	$(CARGO) run --quiet --release -p cosim-runner -- run --out $(OUT)

$(VENV_PY): tests/requirements.txt
	$(PYTHON) -m venv $(VENV)
	$(VENV_PY) -m pip install --quiet --upgrade pip
	$(VENV_PY) -m pip install --quiet -r tests/requirements.txt
	touch $(VENV_PY)

venv: $(VENV_PY)

## valgrind and chromium, installed with apt-get when missing (as root), else the command to run.
system-packages:
	@bash tests/system-packages.sh

## Formatting, clippy with warnings as errors, and the API docs without warnings.
lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --workspace --all-targets --release -- -D warnings
	RUSTDOCFLAGS="-D warnings" $(CARGO) doc --workspace --no-deps --quiet

test: system-packages lint test-rust test-python test-python-pkg test-c

test-rust: fmus
	$(CARGO) test --workspace --release

test-python: fmus runner $(VENV_PY)
	$(VENV_PY) -m pytest -q tests

## 3000 s at h = 1e-4 s with every row recorded (30 million rows, about 10 GB of results.csv
## in out/long-run): peak resident memory (below 100 MB), wall time, file size, rows, last time.
long-run: fmus runner
	bash tests/long-run.sh $(OUT)/long-run 3000

## The robustness certificate: MC_RUNS plants drawn from the tip-rate law's uncertainty box (L
## within 10 %, a tip payload of 0 to 10 % of the link's mass, EI within 20 %, beta_s from 0 to
## 1e-3 s), MC_STOP seconds each, at h = 1e-4 and 1e-3 s, for the tip-rate law (which must hold
## every check on every plant) and, beside it, the collocated law on the same plants.
MC_RUNS ?= 1000
MC_STOP ?= 60
MC_BOX  := --payload 0,0.016713 --length 0.198,0.242 --stiffness 2.152,3.228 --damping 0,0.001
MC_RUN   = $(RELEASE_DIR)/cosim-runner sweep --stop $(MC_STOP) --monte-carlo $(MC_RUNS) --seed 1 $(MC_BOX)
monte-carlo: fmus runner
	$(MC_RUN) tip-rate-bump-disturbance-fuzzy --step 1e-4 --out $(OUT)/monte-carlo/tip-rate-h1e-4
	$(MC_RUN) tip-rate-bump-disturbance-fuzzy --step 1e-3 --out $(OUT)/monte-carlo/tip-rate-h1e-3
	-$(MC_RUN) bump-disturbance-fuzzy --step 1e-4 --out $(OUT)/monte-carlo/collocated-h1e-4
	-$(MC_RUN) bump-disturbance-fuzzy --step 1e-3 --out $(OUT)/monte-carlo/collocated-h1e-3

## The Python package flexlink_cosim (python/): its test requirements, then the wheel built by
## `pip install ./python` (maturin through pip's build isolation, into the workspace's target/).
python-pkg: $(VENV_PY)
	$(VENV_PY) -m pip install --quiet -r python/requirements.txt
	$(VENV_PY) -m pip install --quiet --force-reinstall --no-deps ./python

## flexlink_cosim against the CLI: run, errors, Dask sweeps (a killed worker), the notebook.
test-python-pkg: fmus runner python-pkg
	$(VENV_PY) -m pytest -q python/tests

## Throughput of a Dask sweep on 2 worker processes against 1 (figure in python/README.md).
bench-dask: fmus runner python-pkg
	$(VENV_PY) python/bench/dask_throughput.py
	$(VENV_PY) python/bench/dask_throughput.py --batch-size 5

clean:
	$(CARGO) clean
	rm -rf $(DIST) $(OUT) $(VENV)

# C programs against the official FMI 2.0 headers, valgrind, threads (tests/c/).
include tests/c/c.mk
include tests/crosscheck/crosscheck.mk
include tests/compare/compare.mk
include bench/bench.mk
