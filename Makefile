# The two commands of the README: `make demo` (the main job) and `make test` (the suite).
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: demo test bench lint mutate system-deps clean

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

# Mutation testing of the math modules, each group against its own package's fast tests
# ([tool.mutmut] and [tool.shvis.mutate.*] in pyproject.toml; scores and survivors in
# docs/mutation.md); not part of `make test` or CI. One mutant at a time; results are kept
# in mutants/GROUP, so a second run tests only what changed. One group, or some mutants:
#   make mutate MUTATE_GROUPS=sh
#   python scripts/mutate.py sh 'shvis.sh.zonal.*'
MUTATE_GROUPS ?= sh lighting bake shading accuracy
mutate: $(STAMP)
	@$(PY) -c "import mutmut" 2>/dev/null || $(PY) -m pip install -q -e ".[test,mutate]"
	@for group in $(MUTATE_GROUPS); do $(PY) scripts/mutate.py $$group || exit 1; done
	$(PY) scripts/mutation_scores.py

lint: $(STAMP)
	$(VENV)/bin/ruff check shvis tests examples
	$(VENV)/bin/ruff format --check shvis tests examples

clean:
	rm -rf $(VENV) out build dist *.egg-info mutants
