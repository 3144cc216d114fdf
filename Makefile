# Set-up is idempotent: .venv/ is rebuilt only when the pinned dependencies change.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
TASK ?= pour_in
CORES ?= 2

.PHONY: setup test lint demo bench clean

setup: $(STAMP)

$(STAMP): pyproject.toml requirements.lock
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "error: $(PYTHON) not found (pbd needs Python 3.11)"; exit 1; }
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip==24.3.1
	$(BIN)/python -m pip install --quiet -r requirements.lock
	$(BIN)/python -m pip install --quiet --no-deps -e .
	touch $(STAMP)

# Two test workers (or two pipeline jobs) on two cores: one BLAS thread each, or the small
# matrix products of planning wait for busy cores (benchmarks/blas_threads.py).
test: setup
	OPENBLAS_NUM_THREADS=1 $(BIN)/python -m pytest -n 2 tests

lint: setup
	$(BIN)/ruff check pbd stages tests benchmarks
	$(BIN)/ruff format --check pbd stages tests benchmarks

# Rules call `python -m stages.<stage>`: the venv's bin/ goes first on PATH.
demo: setup
	OPENBLAS_NUM_THREADS=1 PATH="$(CURDIR)/$(BIN):$$PATH" $(BIN)/snakemake --cores $(CORES) --config task=$(TASK)

bench: setup
	$(BIN)/python benchmarks/regions.py

clean:
	rm -rf $(VENV) .snakemake results
