# puma-head: `make demo` runs the main job, `make test` the checks. Both set up .venv first.
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
DEMO_STAMP := $(VENV)/.installed-viz
TEST_STAMP := $(VENV)/.installed-test

.PHONY: demo test lint bench urdf mutate stress docs gallery clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# the demo needs the package and its viewer/plot extra only
$(DEMO_STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[viz]'
	touch $(DEMO_STAMP)

$(TEST_STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[test,viz,docs]'
	touch $(TEST_STAMP) $(DEMO_STAMP)

demo: $(DEMO_STAMP)
	$(BIN)/puma-head demo --out out

lint: $(TEST_STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

test: lint
	$(BIN)/python -m pytest -q --durations=10

# the documentation site, offline, into out/site (warnings are errors, as in CI's test)
docs: $(TEST_STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

# run the examples again and refresh the gallery's figures (needs headless Chromium)
gallery: $(TEST_STAMP)
	$(BIN)/python docs/gallery.py --out docs/gallery

urdf: $(DEMO_STAMP)
	$(BIN)/puma-head urdf --all --out urdf

# writes out/bench/RESULTS.md; benchmarks/RESULTS.md is updated by hand, from a quiet run
bench: $(TEST_STAMP)
	$(BIN)/python -m pip install --quiet -e '.[bench]'
	$(BIN)/python benchmarks/run.py --out out/bench

# mutation testing of every module but the glue ([tool.mutmut] in pyproject.toml); not in CI.
# MUTANTS narrows it to some mutants' names, e.g. MUTANTS='puma_head.motion.* puma_head.workspace.*'
# The survivors and the verdict on each are in docs/testing.md
mutate: $(TEST_STAMP)
	$(BIN)/python -m pip install --quiet 'mutmut==3.8.1'
	rm -rf mutants
	PUMA_HEAD_NUMBA=0 PUMA_HEAD_CLI_INPROCESS=1 CI=true $(BIN)/mutmut run --max-children 2 $(MUTANTS) || true
	$(BIN)/mutmut results

# the property tests' random search, 20 runs in a row, each with a fresh database and twenty
# times the examples (docs/testing.md)
STRESS_TESTS := tests/test_ik.py tests/test_head.py tests/test_stereo.py tests/test_val.py tests/test_camera.py
stress: $(TEST_STAMP)
	for i in $$(seq 1 20); do \
	  PUMA_HEAD_HYPOTHESIS=stress $(BIN)/python -m pytest -q -p no:cacheprovider \
	    -m hypothesis $(STRESS_TESTS) || exit 1; \
	done

clean:
	rm -rf $(VENV) out mutants .pytest_cache .mypy_cache .ruff_cache
