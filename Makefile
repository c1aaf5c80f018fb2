# puma-head: `make demo` runs the main job, `make test` the checks. Both set up .venv first,
# from the lock files in requirements/ (exact versions: a new release cannot change what runs).
PY ?= python3
VENV := .venv
BIN := $(VENV)/bin
PIP := $(BIN)/python -m pip
DEMO_STAMP := $(VENV)/.installed-demo
TEST_STAMP := $(VENV)/.installed-test
# the locks: what `make test` and `make demo` install, made by `make lock`
TEST_LOCK := requirements/test.txt
DEMO_LOCK := requirements/demo.txt
# the tools that are not Python packages of the project's: pip itself, and uv for `make lock`
PIP_VERSION := 26.3.1
UV_VERSION := 0.13.8
# the newest releases, for `make test-latest` (its own venv; the locked .venv is untouched)
LATEST := .venv-latest

.PHONY: demo test check test-realtime lint test-latest lock bench urdf mutate stress docs gallery clean

$(BIN)/python:
	$(PY) -m venv $(VENV)
	$(PIP) install --upgrade pip==$(PIP_VERSION)
	@$(BIN)/python -c 'import platform as p; p.python_version_tuple()[:2] == ("3", "11") and p.machine() == "x86_64" or print("== note: the locks were made for CPython 3.11 on Linux x86_64, and this is", p.python_version(), p.machine())'

# the demo needs the package and its viewer/plot extra only, at the versions of its lock
$(DEMO_STAMP): $(BIN)/python $(DEMO_LOCK) pyproject.toml
	@echo "== installing the demo's locked packages ($(DEMO_LOCK)): about 1 minute, 0.7 GB"
	$(PIP) install -r $(DEMO_LOCK)
	$(PIP) install --no-deps --no-build-isolation -e .
	touch $(DEMO_STAMP)

$(TEST_STAMP): $(BIN)/python $(TEST_LOCK) pyproject.toml
	@echo "== installing the test suite's locked packages ($(TEST_LOCK)): 1-3 minutes, 2.8 GB"
	$(PIP) install -r $(TEST_LOCK)
	$(PIP) install --no-deps --no-build-isolation -e .
	touch $(TEST_STAMP) $(DEMO_STAMP)

demo: $(DEMO_STAMP)
	$(BIN)/puma-head demo --out out

lint: $(TEST_STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

# the whole suite on two workers (each test file stays on one worker: its fixtures are shared);
# the `realtime` tests, whose figures depend on the machine's scheduler, are test-realtime's
test: lint
	$(BIN)/python -m pytest -q -n 2 --dist loadfile -m "not realtime" --durations=15

# the inner loop: lint, types and the fast tests of every test file (`slow` and `realtime` out)
check: lint
	$(BIN)/python -m pytest -q --collect-only -m "not slow and not realtime" --every-file -p no:cacheprovider >/dev/null
	$(BIN)/python -m pytest -q -n 2 --dist loadfile -m "not slow and not realtime" --durations=5

# the tests that run on the wall clock (UDP, a real serial line, the channel's own process):
# serially, each printing its lateness; they assert only what a busy machine still guarantees
test-realtime: $(TEST_STAMP)
	$(BIN)/python -m pytest -q -s -m realtime -p no:cacheprovider

# the suite against the newest releases of everything, in $(LATEST); it writes
# out/latest/drift.md (what differs from the lock, and what failed) and exits as pytest did
test-latest:
	rm -rf $(LATEST)
	$(PY) -m venv $(LATEST)
	$(LATEST)/bin/python -m pip install --upgrade pip
	$(LATEST)/bin/python -m pip install --upgrade -e '.[test,viz,docs,drake,bench]' -r requirements/build.in
	$(LATEST)/bin/python requirements/drift.py --lock $(TEST_LOCK) --out out/latest -- \
	  -q -n 2 --dist loadfile -p no:cacheprovider

# refresh both locks to today's newest releases (then run `make test`, and commit them)
lock:
	$(PY) -m venv $(VENV)-tools
	$(VENV)-tools/bin/python -m pip install uv==$(UV_VERSION)
	$(VENV)-tools/bin/uv pip compile --upgrade --quiet pyproject.toml requirements/build.in \
	  --extra test --extra viz --extra docs --extra drake --extra bench \
	  --python-version 3.11 --python-platform x86_64-manylinux_2_36 \
	  --custom-compile-command "make lock" -o $(TEST_LOCK)
	$(VENV)-tools/bin/uv pip compile --quiet pyproject.toml requirements/build.in --extra viz \
	  -c $(TEST_LOCK) --python-version 3.11 --python-platform x86_64-manylinux_2_36 \
	  --custom-compile-command "make lock" -o $(DEMO_LOCK)

# the documentation site, offline, into out/site (warnings are errors, as in CI's test)
docs: $(TEST_STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict

# run the examples again and refresh the gallery's figures (needs headless Chromium)
gallery: $(TEST_STAMP)
	$(BIN)/python docs/gallery.py --out docs/gallery

urdf: $(DEMO_STAMP)
	$(BIN)/puma-head urdf --all --out urdf

# writes out/bench/RESULTS.md; benchmarks/RESULTS.md is updated by hand, from a quiet run
# (the lock holds the [bench] extra too)
bench: $(TEST_STAMP)
	$(BIN)/python benchmarks/run.py --out out/bench

# mutation testing of every module but the glue ([tool.mutmut] in pyproject.toml); not in CI.
# MUTANTS narrows it to some mutants' names, e.g. MUTANTS='puma_head.motion.* puma_head.workspace.*'
# The survivors and the verdict on each are in docs/testing.md
mutate: $(TEST_STAMP)
	$(PIP) install 'mutmut==3.8.1'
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
	rm -rf $(VENV) $(VENV)-tools $(LATEST) out mutants .pytest_cache .mypy_cache .ruff_cache
