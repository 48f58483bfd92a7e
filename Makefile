# Every target bootstraps .venv from a bare Python 3, so a fresh clone needs nothing else,
# and installs into it only what it needs: the package alone for demo, with its test
# extras for test, with its bench extras for bench, with its docs extras for docs (all in the
# same .venv).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
SOURCES := pyproject.toml setup.py src/orientation/_single.c
# the package's bytecode, as pip writes it when it installs a wheel: an editable install has
# none, and a process that cannot write it (PYTHONDONTWRITEBYTECODE) would compile every
# module it imports, each time (0.15 s of the command's start); up-to-date files are skipped
BYTECODE = $(BIN)/python -m compileall -q -j 0 src/orientation >/dev/null

.PHONY: demo test bench docs clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

# .venv/.installed-runtime, -test, -bench, -docs: the package, with the extras of that name (runtime: none)
$(VENV)/.installed-%: $(SOURCES) | $(BIN)/python
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.$(if $(filter runtime,$*),,[$*])'
	$(BYTECODE)
	touch $@

# one orientation in every representation, then the command line as installed in .venv/bin
demo: $(VENV)/.installed-runtime
	@$(BYTECODE)
	$(BIN)/python -m orientation
	@echo
	$(BIN)/orientation convert --from euler:ZYX --degrees 30 20 10 --to quat,matrix

# the loops compiled ahead of time are named after the kernels' sources: after a change to
# those, they are built again (tests/test_aot.py checks they are there); the tests run in one
# process per core (up to 4), a file's tests in one of them, so each module's fixtures are made once
TEST_JOBS ?= $(shell $(PYTHON) -c "import os; print(min(4, len(os.sched_getaffinity(0))))" 2>/dev/null || echo 2)
test: $(VENV)/.installed-test
	@$(BYTECODE)
	@$(BIN)/python -c "import sys, orientation._kernels as k; sys.exit(not k.aot_loops())" 2>/dev/null \
		|| $(BIN)/python -m orientation._kernels.aot src/orientation >/dev/null \
		|| echo "warning: the ahead-of-time loop kernels could not be built; numba compiles them" >&2
	$(BIN)/python -m pytest -q -n $(TEST_JOBS) --dist loadfile --durations=25

# the library against scipy, the scipy drop-in against scipy, rigid transforms against scipy's,
# the command on a 10-million-row CSV and a 10-million-pose TUM file, what out= saves, on a 10^8-row Parquet
# dataset (local, Dask), Polars' to_euler; with torch installed, tensors against roma, kornia,
# scipy's array-API path and jaxlie (their extra installs the peers next to that torch)
bench: $(VENV)/.installed-bench
	@$(BYTECODE)
	$(BIN)/python -m benchmarks
	$(BIN)/python -m benchmarks.dropin_bench
	$(BIN)/python -m benchmarks.pose_bench
	$(BIN)/python -m benchmarks.cli_bench --rows 10000000 --repeats 5
	$(BIN)/python -m benchmarks.out_bench
	$(BIN)/python -m benchmarks.dataset_bench --rows 100000000 --files 100 --polars-rows 10000000
	$(BIN)/python -m benchmarks.trajectory_bench --poses 10000000 --repeats 3
	@if $(BIN)/python -c "import torch" 2>/dev/null; then \
		$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[tensor-bench]' && \
		$(BIN)/python -m benchmarks.tensor_bench && $(BIN)/python -m benchmarks.tensor_gpu_bench; \
	else \
		echo "tensor benchmarks skipped: torch is not installed (.venv/bin/pip install torch==2.13.0, the CPU wheel)"; \
	fi

# the documentation site, build/docs/html/index.html: any warning fails the build (all reported)
docs: $(VENV)/.installed-docs
	$(BIN)/python -m sphinx -W --keep-going -q -b html docs build/docs/html
	@echo "built build/docs/html/index.html"

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache .hypothesis docs/_generated
