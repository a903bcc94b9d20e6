# Filled in by the C conformance suite.
test-c: fmus
	@echo "no C tests yet"
