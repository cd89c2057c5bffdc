# Two set-up commands: `make demo` and `make test`. Each creates .venv if missing and
# installs what it needs; a stamp file skips reinstalling until pyproject.toml changes.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: demo test bench figures pin clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[test]'
	touch $@ $(VENV)/.installed

demo: $(VENV)/.installed
	$(BIN)/brickrl demo

# The brick interpreters (../shared/tools/README.md), unless already set, where they are and run here;
# their tests skip otherwise.
TOOLS ?= ../shared/tools
V111 := $(TOOLS)/micropython-pybricks-2.0/micropython-i386
PY35 := $(TOOLS)/python-3.5.3/python-3.5.3-x86_64-linux.tgz
BRICKRL_MICROPYTHON_V111 ?= $(if $(shell $(V111) -c pass 2>/dev/null && echo ok),$(abspath $(V111)))
BRICKRL_PYTHON35 ?= $(if $(wildcard $(PY35)),$(abspath $(PY35)))
export BRICKRL_MICROPYTHON_V111 BRICKRL_PYTHON35

test: $(VENV)/.installed-test
	$(BIN)/python -m pytest

bench: $(VENV)/.installed-test
	$(BIN)/python benchmarks/core_speed.py

# The README's figures: every reproduction rerun at the README's sizes into docs/figures/NAME.json,
# then the README's generated blocks rewritten from them (see src/brickrl/experiments/figures.py).
# `make figures NAMES="soq-storage bench"` reruns only those; NAMES=none only rewrites the README.
figures: $(VENV)/.installed-test
	$(BIN)/python -m brickrl.experiments.figures $(if $(filter none,$(NAMES)),--render-only,$(NAMES))

# The small seeded reproductions' pinned figures (tests/experiments/pinned_figures.json), updated on
# purpose when a change is meant to move them: review the file's diff, then run `make figures`.
pin: $(VENV)/.installed-test
	BRICKRL_UPDATE_PINS=1 $(BIN)/python -m pytest -q tests/experiments/test_pinned_figures.py

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache
