# The two commands of the README: `make demo` (the main job) and `make test` (the suite).
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: demo test bench lint system-deps clean

system-deps:
	@bash scripts/system-deps.sh

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e ".[test]"
	@touch $(STAMP)

demo: system-deps $(STAMP)
	$(VENV)/bin/shvis demo

test: system-deps $(STAMP)
	$(VENV)/bin/ruff check shvis tests examples
	$(VENV)/bin/lint-imports
	$(PY) -m pytest

bench: system-deps $(STAMP)  # re-measure everything, then the committed report from it
	$(VENV)/bin/shvis bench all --versus mitsuba --out-dir docs/benchmarks
	$(VENV)/bin/shvis bench report --out-dir docs/benchmarks

lint: $(STAMP)
	$(VENV)/bin/ruff check shvis tests examples
	$(VENV)/bin/ruff format --check shvis tests examples

clean:
	rm -rf $(VENV) out build dist *.egg-info
