# Two commands do everything on a fresh machine (see README.md):
#   make figures   install the pinned environment, then build every figure and result
#   make test      install the pinned environment, then run the test suite (what CI runs)
#   make test-fast the unit tests only (tests/unit), for day-to-day work
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
JOBS   ?= 2

.PHONY: install figures test test-fast lint clean benchmarks

install: $(VENV)/.installed

$(VENV)/.installed: requirements.lock pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -r requirements.lock
	$(BIN)/python -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	touch $@

figures: install
	$(BIN)/snakemake -j$(JOBS)

test: install
	$(BIN)/python -m pytest -q -ra

test-fast: install
	$(BIN)/python -m pytest -q -ra tests/unit

lint: install
	$(BIN)/snakemake --lint

benchmarks: install
	$(BIN)/python benchmarks/run_all.py

clean:
	find results -mindepth 1 -maxdepth 1 ! -name README.md -exec rm -rf {} +
	rm -rf figures/*.pdf figures/*.png .snakemake logs
