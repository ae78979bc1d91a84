# bondlift developer commands. Each target creates .venv itself on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: demo test bench fuzz lint format clean

$(BIN)/activate:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.installed: $(BIN)/activate pyproject.toml
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(VENV)/.installed-test: $(VENV)/.installed
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $@

$(VENV)/.installed-bench: $(VENV)/.installed-test
	$(BIN)/python -m pip install --quiet -e ".[test,bench]"
	touch $@

demo: $(VENV)/.installed        ## install, then run the main job
	$(BIN)/bondlift demo

test: $(VENV)/.installed-test   ## install, then lint, type-check and run the whole test suite
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/mypy src
	$(BIN)/python -m pytest

bench: $(VENV)/.installed-bench ## benchmarks side by side with the peers
	$(BIN)/python benchmarks/run.py

FUZZ_MINUTES ?= 5
fuzz: $(VENV)/.installed-test   ## hostile-input properties with many examples for FUZZ_MINUTES
	$(BIN)/python benchmarks/fuzz.py --minutes $(FUZZ_MINUTES)

lint: $(VENV)/.installed-test
	$(BIN)/ruff check src tests benchmarks

format: $(VENV)/.installed-test
	$(BIN)/ruff format src tests benchmarks

clean:
	rm -rf $(VENV) bondlift-demo bondlift-out .pytest_cache
