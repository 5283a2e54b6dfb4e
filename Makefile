# The two commands a user needs: `make demo` and `make test`. Each creates .venv when it is missing.
# `make test-fast`: everything not marked slow (unit and in-process); `make lint`: ruff and the layer contracts.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed

.PHONY: demo test test-fast lint venv clean bench

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev,plot,cluster,gcs-clients]'
	touch $(STAMP)

venv: $(STAMP)

test: $(STAMP)
	$(BIN)/python -m pytest -q -n 3

test-fast: $(STAMP)
	$(BIN)/python -m pytest -q -m "not slow"

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/lint-imports --no-logo

demo: $(STAMP)
	$(BIN)/auv-hil demo

bench: $(STAMP)
	$(BIN)/auv-hil bench all --markdown docs/benchmarks.md

clean:
	rm -rf $(VENV) runs build *.egg-info
