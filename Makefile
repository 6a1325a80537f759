# Every target creates .venv and installs the project into it when needed.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed-stamp
OUT ?= demo_out

.PHONY: demo test test-fast lint format clean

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
test test-fast: export OPENBLAS_NUM_THREADS = 1
test test-fast: export OMP_NUM_THREADS = 1
test test-fast: export MKL_NUM_THREADS = 1
test: $(STAMP)
	$(BIN)/python -m pytest -n 2 -m "not realtime"; a=$$?; \
	$(BIN)/python -m pytest -n 2 --dist loadgroup -m realtime; b=$$?; \
	test $$a -eq 0 -a $$b -eq 0

test-fast: $(STAMP)
	$(BIN)/python -m pytest -n 2 -m "not slow and not realtime"; a=$$?; \
	$(BIN)/python -m pytest -n 2 --dist loadgroup -m "realtime and not slow"; b=$$?; \
	test $$a -eq 0 -a $$b -eq 0

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

clean:
	rm -rf $(VENV) $(OUT) .pytest_cache
