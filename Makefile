# stagesep: every target sets itself up (venv at .venv/, pinned packages from requirements.lock).
SHELL := /bin/bash
PY ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
export OPENBLAS_NUM_THREADS := 1
# Keep Jupyter/matplotlib state out of $HOME.
export JUPYTER_CONFIG_DIR := $(CURDIR)/.build/jupyter/config
export JUPYTER_DATA_DIR := $(CURDIR)/.build/jupyter/data
export JUPYTER_RUNTIME_DIR := $(CURDIR)/.build/jupyter/runtime
export IPYTHONDIR := $(CURDIR)/.build/ipython
export MPLCONFIGDIR := $(CURDIR)/.build/mpl
export MPLBACKEND := Agg

.PHONY: test venv bench

venv: $(STAMP)

$(STAMP): requirements.lock pyproject.toml
	@command -v $(PY) >/dev/null || { echo "need $(PY) (Python 3.11) on PATH" >&2; exit 1; }
	test -x $(BIN)/python || $(PY) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -r requirements.lock
	$(BIN)/python -m pip install -q --no-deps -e .
	@mkdir -p .build/jupyter/config .build/jupyter/data .build/jupyter/runtime .build/ipython .build/mpl
	touch $(STAMP)

test: $(STAMP)
	@mkdir -p .build/jupyter/config .build/jupyter/data .build/jupyter/runtime .build/ipython .build/mpl
	$(BIN)/python -m pytest -q tests

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_core.py
