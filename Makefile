# Every target bootstraps .venv from a bare Python 3, so a fresh clone needs nothing else.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test bench clean

$(STAMP): pyproject.toml setup.py src/orientation/_single.c
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/python -m orientation

test: $(STAMP)
	$(BIN)/python -m pytest -q

# the library against scipy, the scipy drop-in against scipy, the command on a 10-million-row CSV
bench: $(STAMP)
	$(BIN)/python -m benchmarks
	$(BIN)/python -m benchmarks.dropin_bench
	$(BIN)/python -m benchmarks.cli_bench --rows 10000000 --repeats 5

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache .hypothesis
