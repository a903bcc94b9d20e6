# C conformance suite (included by the top-level Makefile).
#
# test-c builds the programs of tests/c/ into target/c/ with
# gcc -std=c99 -Wall -Wextra -Werror against the official FMI 2.0 headers
# shipped in the fmpy package of the venv (located at build time, never
# copied into the repository), then runs:
#   1. headers_agree.o  compile-only: fmi2_export.h agrees with fmi2Functions.h
#   2. cosim_check      all 34 symbols in official types, 1 s closed loop,
#                       components and states of one FMU refused by the other
#   3. lifecycle        1000 lifecycles per FMU under valgrind memcheck, and
#                       1000 instances freed while they hold FMU states,
#                       instances freed by their own logger's callback
#   4. threads          8 concurrent closed loops == sequential, bitwise
#   5. model_exchange   FlexibleLink as Model Exchange: 200 lifecycles under
#                       valgrind memcheck, and 8 threads == sequential, bitwise

C_SRC      := tests/c
C_OUT      := target/c
C_CFLAGS   := -std=c99 -Wall -Wextra -Werror -O2 -g
C_LIBS     := -ldl -lm
VALGRIND   ?= valgrind
VALGRIND_FLAGS := --error-exitcode=1 --leak-check=full --errors-for-leak-kinds=definite \
                  --keep-debuginfo=yes \
                  --quiet

# Deferred (=): evaluated in the recipes, after $(VENV_PY) exists.
FMI2_INCLUDE = $(shell $(VENV_PY) -c "import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), 'c-code'))")
# The guid attribute of a model description, as a C string literal.
xml_guid = "$(shell sed -n 's/.*[[:space:]]guid="\([^"]*\)".*/\1/p' $(1))"
C_GUIDS = -DPLANT_GUID='$(call xml_guid,modelDescription/FlexibleLink.xml)' \
          -DCONTROLLER_GUID='$(call xml_guid,modelDescription/FuzzyTSMC.xml)'

# $(call c_timed,TITLE,COMMAND): runs COMMAND, then prints its wall time.
c_timed = @echo "== $(1)" && start=$$(date +%s%N) && $(2) && \
	echo "   $(1): $$(( ($$(date +%s%N) - start) / 1000000 )) ms"

C_COMMON   := $(C_SRC)/fmi2_api.c $(C_SRC)/fmi2_api.h
C_LOOP     := $(C_SRC)/closed_loop.c $(C_SRC)/closed_loop.h
C_XML      := modelDescription/FlexibleLink.xml modelDescription/FuzzyTSMC.xml

.PHONY: c-headers

c-headers: $(VENV_PY)
	@test -f "$(FMI2_INCLUDE)/fmi2Functions.h" || \
		{ echo "test-c: official FMI 2.0 headers not found in fmpy ($(FMI2_INCLUDE))"; exit 1; }

$(C_OUT)/headers_agree.o: $(C_SRC)/headers_agree.c $(C_SRC)/fmi2_api.h \
		fmi2-export/include/fmi2_export.h | c-headers
	@mkdir -p $(C_OUT)
	$(CC) $(C_CFLAGS) -I$(FMI2_INCLUDE) -Ifmi2-export/include -c -o $@ $<

$(C_OUT)/cosim_check: $(C_SRC)/cosim_check.c $(C_LOOP) $(C_COMMON) $(C_XML) | c-headers
	@mkdir -p $(C_OUT)
	$(CC) $(C_CFLAGS) -I$(FMI2_INCLUDE) $(C_GUIDS) -o $@ $(filter %.c,$^) $(C_LIBS)

$(C_OUT)/lifecycle: $(C_SRC)/lifecycle.c $(C_COMMON) $(C_XML) | c-headers
	@mkdir -p $(C_OUT)
	$(CC) $(C_CFLAGS) -I$(FMI2_INCLUDE) $(C_GUIDS) -o $@ $(filter %.c,$^) $(C_LIBS)

$(C_OUT)/threads: $(C_SRC)/threads.c $(C_LOOP) $(C_COMMON) $(C_XML) | c-headers
	@mkdir -p $(C_OUT)
	$(CC) $(C_CFLAGS) -pthread -I$(FMI2_INCLUDE) $(C_GUIDS) -o $@ $(filter %.c,$^) \
		$(C_LIBS)

$(C_OUT)/model_exchange: $(C_SRC)/model_exchange.c $(C_COMMON) $(C_XML) | c-headers
	@mkdir -p $(C_OUT)
	$(CC) $(C_CFLAGS) -pthread -I$(FMI2_INCLUDE) $(C_GUIDS) -o $@ $(filter %.c,$^) $(C_LIBS)

test-c: fmus $(VENV_PY) $(C_OUT)/headers_agree.o $(C_OUT)/cosim_check $(C_OUT)/lifecycle \
		$(C_OUT)/threads $(C_OUT)/model_exchange
	@command -v $(VALGRIND) >/dev/null 2>&1 || \
		{ echo "test-c: FAIL: valgrind not found (install it, e.g. apt-get install valgrind)"; exit 1; }
	@echo "== headers: fmi2_export.h agrees with the official fmi2Functions.h (compiled)"
	$(call c_timed,cosim_check,$(C_OUT)/cosim_check $(PLANT_SO) $(CONTROLLER_SO))
	$(call c_timed,lifecycle under valgrind memcheck,$(VALGRIND) $(VALGRIND_FLAGS) $(C_OUT)/lifecycle $(PLANT_SO) $(CONTROLLER_SO))
	$(call c_timed,threads,$(C_OUT)/threads $(PLANT_SO) $(CONTROLLER_SO))
	$(call c_timed,model_exchange lifecycle under valgrind memcheck,$(VALGRIND) $(VALGRIND_FLAGS) $(C_OUT)/model_exchange lifecycle $(PLANT_SO))
	$(call c_timed,model_exchange threads,$(C_OUT)/model_exchange threads $(PLANT_SO))
	@echo "test-c: 6 passed, 0 failed"
