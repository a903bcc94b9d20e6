# `make compare-results REF=<rev> [TOLERANCE=<t>]` (included at the end of the top-level
# Makefile): builds the git revision REF in a temporary git worktree under target/compare-results
# (its target directory is kept there for the next comparison), runs `cosim-runner verify` (every
# built-in scenario) with REF's build and with the working tree's, and compares results.csv and
# verification.json of each scenario: byte-identical, or the largest relative difference per
# column. Exits non-zero on a difference beyond TOLERANCE (default 0: every value equal as a
# double), a differing verdict or a scenario on one side only. verification.json's provenance
# (command line, version, git revision, date, the FMUs' paths and GUIDs) is not compared.
# COMPARE_FLAGS=--keep keeps both output folders under target/.

REF           ?=
TOLERANCE     ?= 0
COMPARE_FLAGS ?=

compare-results:
	@test -n "$(REF)" || { echo "compare-results: give the reference revision, e.g. make compare-results REF=main" >&2; exit 2; }
	$(PYTHON) tests/compare/compare_results.py rev $(REF) --tolerance $(TOLERANCE) $(COMPARE_FLAGS)
