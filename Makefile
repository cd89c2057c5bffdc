# Two set-up commands: `make demo` and `make test`. Each creates .venv if missing and
# installs what it needs; a stamp file skips reinstalling until pyproject.toml changes.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: demo test bench clean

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

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache
