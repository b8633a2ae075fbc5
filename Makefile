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

# make test: the fast suite (under 2.5 min warm); STAGESEP_SLOW_TESTS=1 adds the report builds,
# notebook runs and extra numba compiles (.ci/run sets it; tests/conftest.py decides).
# TEST_WORKERS processes share the tests (pytest-xdist; a test module stays on one worker,
# the report builders on one) and the notebooks (one kernel per notebook); 1: no xdist.
TEST_WORKERS ?= 2
XDIST = $(if $(filter 1,$(TEST_WORKERS)),,-n $(TEST_WORKERS))
test: $(STAMP)
	@mkdir -p .build/jupyter/config .build/jupyter/data .build/jupyter/runtime .build/ipython .build/mpl
	$(BIN)/python -m pytest -q $(XDIST) $(if $(XDIST),--dist loadgroup) tests
	$(BIN)/python -m pytest -q -p no:cacheprovider $(XDIST) $(if $(XDIST),--dist loadfile) --nbval-lax --nbval-current-env notebooks/

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_core.py

# --- workbook: notebooks, report, JupyterLab ---------------------------------------
# make report   execute the notebooks (papermill) -> reports/scanner-study.{html,pdf}
#               VEHICLE=FILE.toml: the study of that vehicle -> reports/STEM-study.* (a file
#               in examples/), else reports/STEM-HASH8-study.* (HASH8 of its path)
#               REQUIREMENTS=FILE.toml: its verdict against that file
# make lab      JupyterLab on the project's kernel (the venv's python3), notebooks/ as its folder;
#               headless (no browser; open the printed URL): make lab LAB_ARGS="--no-browser --port 8888"
# make golden   re-execute the notebooks and store their NBVAL_CHECK_OUTPUT outputs
# make report-check  build the report twice and compare the bytes
# make clean    remove build outputs (.build/, reports/*.html|pdf), keep the venv
JUPYTER_DIRS := .build/jupyter/config .build/jupyter/data .build/jupyter/runtime .build/ipython .build/mpl
APT_PACKAGES := pandoc texlive-xetex texlive-fonts-recommended texlive-plain-generic poppler-utils
SYSTEM_TOOLS := pandoc xelatex pdftotext pdftoppm
NPM_DIR := .build/npm
MATHJAX := $(NPM_DIR)/node_modules/mathjax/es5/tex-svg-full.js
# make report VEHICLE=examples/kestrel.toml -> reports/kestrel-study.{html,pdf}; a file
# outside examples/ -> reports/STEM-HASH8-study.* (HASH8: of its path; one definition,
# reports/build_report.py report_slug, standard library only: run before the venv exists)
# Paths are data (issue 25): VEHICLE and REQUIREMENTS are taken as written ($(value ...):
# make expands no '$' in them) and reach the recipes' shell as environment variables,
# always double-quoted ("$$STAGESEP_MAKE_VEHICLE"): quotes, $, spaces and newlines are one
# argument, never a command.  The slug (at parse time, make 4.3's $(shell) gets no exported
# variable) gets the path percent-encoded, inside single quotes.
# Which file (path and content) a report is of is kept in $(VEHICLE_STAMP).
VEHICLE ?=
REQUIREMENTS ?=
export STAGESEP_MAKE_VEHICLE := $(value VEHICLE)
export STAGESEP_MAKE_REQUIREMENTS := $(value REQUIREMENTS)
define NEWLINE


endef
percent_encoded = $(subst $(NEWLINE),%0A,$(subst ',%27,$(subst %,%25,$(1))))
ifeq ($(strip $(STAGESEP_MAKE_VEHICLE)),)
REPORT_SLUG := scanner
REPORT_ARGS :=
else
REPORT_SLUG := $(shell $(PY) reports/build_report.py --print-slug-encoded '$(call percent_encoded,$(STAGESEP_MAKE_VEHICLE))')
REPORT_ARGS := --vehicle "$$STAGESEP_MAKE_VEHICLE"
endif
# make report REQUIREMENTS=FILE.toml: the verdict against that file (docs/verdicts.md)
ifneq ($(strip $(STAGESEP_MAKE_REQUIREMENTS)),)
REPORT_ARGS += --requirements "$$STAGESEP_MAKE_REQUIREMENTS"
endif
REPORT := reports/$(REPORT_SLUG)-study.html reports/$(REPORT_SLUG)-study.pdf
# The vehicle a report is of: its absolute path and content hash.  Rewritten (newer) only
# when they change, so another file of the same stem -- older than the built report --
# rebuilds it instead of "nothing to do".
VEHICLE_STAMP := .build/report/$(REPORT_SLUG)-study.vehicle
REPORT_SOURCES := $(sort $(wildcard notebooks/0*.ipynb) $(shell find stagesep_core -type f -not -path "*/__pycache__/*") \
	$(wildcard reports/*.py) \
	$(wildcard examples/*.toml) $(wildcard reports/templates/*/*)) $(VEHICLE_STAMP)
# The report names its commit: rebuild when HEAD moves.
GIT_HEAD := $(wildcard $(shell git rev-parse --git-path HEAD 2>/dev/null) \
	$(shell git rev-parse --git-path "$$(git symbolic-ref -q HEAD)" 2>/dev/null))

.PHONY: report report-check lab golden clean sysdeps mathjax FORCE sysdeps-browser test-browser

$(VEHICLE_STAMP): FORCE
	@mkdir -p "$(@D)"; f="$$STAGESEP_MAKE_VEHICLE"; \
	if [ -n "$$f" ]; then \
	  [ -f "$$f" ] || { echo "error: VEHICLE = '$$f': file not found" >&2; exit 2; }; \
	  id="$$(realpath -- "$$f") $$(sha256sum < "$$f" | cut -d' ' -f1)"; \
	else id="scanner"; fi; \
	r="$$STAGESEP_MAKE_REQUIREMENTS"; if [ -n "$$r" ]; then \
	  [ -f "$$r" ] || { echo "error: REQUIREMENTS = '$$r': file not found" >&2; exit 2; }; \
	  id="$$id requirements $$(realpath -- "$$r") $$(sha256sum < "$$r" | cut -d' ' -f1)"; fi; \
	[ "$$(cat "$@" 2>/dev/null)" = "$$id" ] || printf '%s\n' "$$id" > "$@"

# Needed by tests/test_report.py (it builds the report when it is out of date).
test: $(MATHJAX) | sysdeps

report: $(REPORT)
	@echo "report: $(REPORT) current (nothing left to build)"

$(REPORT) &: $(STAMP) $(MATHJAX) $(REPORT_SOURCES) $(GIT_HEAD) | sysdeps
	@mkdir -p $(JUPYTER_DIRS)
	$(BIN)/python reports/build_report.py $(REPORT_ARGS)

# Two complete builds (execution included) must give byte-identical files.
report-check: $(STAMP) $(MATHJAX) | sysdeps
	@mkdir -p $(JUPYTER_DIRS)
	rm -rf .build/repro
	$(BIN)/python reports/build_report.py $(REPORT_ARGS) --no-cache --out .build/repro/a
	$(BIN)/python reports/build_report.py $(REPORT_ARGS) --no-cache --out .build/repro/b
	cmp .build/repro/a/$(REPORT_SLUG)-study.html .build/repro/b/$(REPORT_SLUG)-study.html
	cmp .build/repro/a/$(REPORT_SLUG)-study.pdf .build/repro/b/$(REPORT_SLUG)-study.pdf
	@echo "report-check: two builds are byte-identical"

# System tools of the PDF build and of the report test. As root with apt, install them.
sysdeps:
	@missing=""; for t in $(SYSTEM_TOOLS); do command -v $$t >/dev/null 2>&1 || missing="$$missing $$t"; done; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "missing system tools:$$missing; installing Debian packages (about 160 MB download, 1-2 min)"; \
	    export DEBIAN_FRONTEND=noninteractive; \
	    apt-get update && apt-get install -y --no-install-recommends $(APT_PACKAGES) || exit 1; \
	  else \
	    echo "error: missing system tools:$$missing" >&2; \
	    echo "  install (Debian/Ubuntu, as root): apt-get update && apt-get install -y --no-install-recommends $(APT_PACKAGES)" >&2; \
	    exit 1; \
	  fi; \
	fi

# Headless Chromium (Debian package, about 110 MB download) for the JupyterLab browser test.
sysdeps-browser:
	@if ! command -v chromium >/dev/null 2>&1; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing Debian package chromium (headless browser of tests/test_lab_browser.py)"; \
	    export DEBIAN_FRONTEND=noninteractive; \
	    apt-get update && apt-get install -y --no-install-recommends chromium || exit 1; \
	  else \
	    echo "error: chromium missing; install (Debian, as root): apt-get install -y --no-install-recommends chromium" >&2; \
	    exit 1; \
	  fi; \
	fi

# JupyterLab in the browser: notebook 3's sliders redraw its figure (1-2 min).
test-browser: $(STAMP) sysdeps-browser
	@mkdir -p $(JUPYTER_DIRS)
	STAGESEP_SLOW_TESTS=1 $(BIN)/python -m pytest -q tests/test_lab_browser.py

# MathJax 3 (npm mathjax@3.2.2, pinned by package-lock.json), inlined into the HTML report.
mathjax: $(MATHJAX)

$(MATHJAX): package.json package-lock.json
	@command -v npm >/dev/null 2>&1 || { echo "error: npm not found; install Node.js and npm (Debian: apt-get install -y nodejs npm)" >&2; exit 1; }
	@mkdir -p $(NPM_DIR)
	cp package.json package-lock.json $(NPM_DIR)/
	cd $(NPM_DIR) && npm_config_cache=$(CURDIR)/.build/npm-cache npm ci --no-audit --no-fund --ignore-scripts --update-notifier=false --loglevel=error
	@test -f $@ || { echo "error: npm did not install $@" >&2; exit 1; }
	@touch $@

lab: $(STAMP)
	@mkdir -p $(JUPYTER_DIRS)
	$(BIN)/jupyter lab --notebook-dir=notebooks $$( [ "$$(id -u)" = 0 ] && echo --allow-root ) $(LAB_ARGS)

golden: $(STAMP)
	@mkdir -p $(JUPYTER_DIRS)
	$(BIN)/python reports/refresh_golden.py

clean:
	rm -rf .build reports/*-study.html reports/*-study.pdf reports/*.tmp notebooks/.ipynb_checkpoints

# --- issue 26: staging inside a trajectory (RocketPy, the extra stagesep[trajectory]) ------
# make trajectory   install the extra into the venv (requirements-trajectory.lock, on top of
#                   requirements.lock), execute notebooks/07_staging_in_trajectory.ipynb and
#                   write reports/trajectory-example.html (an example document of its own)
TRAJECTORY_STAMP := $(VENV)/.trajectory-installed
TRAJECTORY_NB := notebooks/07_staging_in_trajectory.ipynb
TRAJECTORY_HTML := reports/trajectory-example.html
.PHONY: trajectory trajectory-venv

trajectory-venv: $(TRAJECTORY_STAMP)

$(TRAJECTORY_STAMP): $(STAMP) requirements-trajectory.lock
	$(BIN)/python -m pip install -q -r requirements.lock -r requirements-trajectory.lock
	touch $@

trajectory: $(TRAJECTORY_HTML)

$(TRAJECTORY_HTML): $(TRAJECTORY_STAMP) $(TRAJECTORY_NB) $(shell find stagesep_core -type f -name "*.py")
	@mkdir -p $(JUPYTER_DIRS) .build/trajectory
	$(BIN)/python reports/run_notebook.py $(TRAJECTORY_NB) .build/trajectory/07_executed.ipynb
	$(BIN)/jupyter nbconvert --to html --output-dir reports --output trajectory-example \
		.build/trajectory/07_executed.ipynb
	@echo "wrote $@"
