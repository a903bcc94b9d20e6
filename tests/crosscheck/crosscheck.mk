# FMI cross-check files of both FMUs (included at the end of the top-level Makefile).
#
# `make crosscheck` runs the default scenario for 0.1 s with the runner and writes, from its
# results.csv, the fmi-cross-check repository layout
#   $(CROSSCHECK_OUT)/fmus/2.0/cs/linux64/<tool>/<version>/<Model>/
#     <Model>.fmu <Model>_in.csv <Model>_ref.csv <Model>_ref.opt README.md
# then validates it with fmpy's cross-check validation (fmpy.cross_check.validate_vendor_repo,
# exit code = number of problems). tests/test_interop_fmpy.py runs the same script and
# validation into a temporary folder and also re-simulates each FMU from its files.

CROSSCHECK_OUT ?= $(OUT)/crosscheck

crosscheck: fmus runner $(VENV_PY)
	rm -rf $(CROSSCHECK_OUT)/fmus
	$(VENV_PY) tests/crosscheck/make_crosscheck.py --out $(CROSSCHECK_OUT) \
		--plant $(DIST)/FlexibleLink.fmu --controller $(DIST)/FuzzyTSMC.fmu
	$(VENV_PY) -m fmpy.cross_check.validate_vendor_repo $(CROSSCHECK_OUT)
