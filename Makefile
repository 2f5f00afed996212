# blockwave: `make demo` runs the shipped landslide case (gauge plot and movie into out/$(CASE)/),
# `make test` the test suite (on every core: pytest-xdist, a test file per worker), `make test-fast`
# skips the slow physics validations, `make lint` checks style (ruff), `make format` applies it,
# `make fuzz` runs the long fuzz profile. Each creates .venv and installs the package first, then
# compiles its modules' bytecode (an editable install leaves that to the first import, which does
# not write it where PYTHONDONTWRITEBYTECODE is set) and the Numba kernels of the shipped runs into
# their cache (`python -m blockwave.precompile`).
PYTHON ?= python3
VENV ?= .venv
CASE ?= landslide-discs
BIN := $(VENV)/bin
LINTED := src tests benchmarks tools

.PHONY: demo test test-fast fuzz lint format bench clean

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	$(BIN)/python -m compileall -q src
	$(BIN)/python -m blockwave.precompile
	touch $@

demo: $(VENV)/.installed
	$(BIN)/blockwave run $(CASE) --out out/$(CASE)

test: $(VENV)/.installed
	$(BIN)/python -m pytest -q -n auto --dist loadfile

test-fast: $(VENV)/.installed
	$(BIN)/python -m pytest -q -n auto --dist loadfile -m "not slow"

fuzz: $(VENV)/.installed
	BLOCKWAVE_FUZZ_EXAMPLES=5000 $(BIN)/python -m pytest -q tests/test_cli_fuzz.py --hypothesis-show-statistics

lint: $(VENV)/.installed
	$(BIN)/ruff check $(LINTED)
	$(BIN)/ruff format --check $(LINTED)

format: $(VENV)/.installed
	$(BIN)/ruff check --fix $(LINTED)
	$(BIN)/ruff format $(LINTED)

bench: $(VENV)/.installed
	$(BIN)/python benchmarks/bench_core.py

clean:
	rm -rf out build dist src/*.egg-info
