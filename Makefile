# Every target creates .venv and installs the project into it when needed.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
OUT ?= demo_out

.PHONY: demo test test-all docs lint format clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/teleop demo --out $(OUT)

# Two passes on two workers: everything else (model fits keep both cores busy), then the tests
# that run services as processes in real time, so no fit slows them. They check what happened,
# not how fast, and pass with a CPU hog on each core; speed is measured by bench/. Tests marked
# with one xdist_group run on one worker, one after another (--dist loadgroup).
# One BLAS/OpenMP thread per process: two workers already keep both cores busy, and more
# threads only fight over them (a kernel ridge search: 8 s with one thread, 134 s without).
# `make test` is the quick tier (every test not marked slow) and the documentation's strict
# build; `make test-all` adds the slow tier (long end-to-end runs and model fits): CI runs it.
test test-all: export OPENBLAS_NUM_THREADS = 1
test test-all: export OMP_NUM_THREADS = 1
test test-all: export MKL_NUM_THREADS = 1
test: $(STAMP) docs
	$(BIN)/python -m pytest -n 2 -m "not slow and not realtime"; a=$$?; \
	$(BIN)/python -m pytest -n 2 --dist loadgroup -m "realtime and not slow"; b=$$?; \
	test $$a -eq 0 -a $$b -eq 0

test-all: $(STAMP) docs
	$(BIN)/python -m pytest -n 2 -m "not realtime"; a=$$?; \
	$(BIN)/python -m pytest -n 2 --dist loadgroup -m realtime; b=$$?; \
	test $$a -eq 0 -a $$b -eq 0

# The documentation site (docs/, mkdocs.yml), built strictly: a broken link or reference fails.
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir $(VENV)/site

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache
