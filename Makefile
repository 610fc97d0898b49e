# One-command entry points (see README.md).
VENV ?= .venv
PYTHON ?= python3
BIN = $(VENV)/bin

.PHONY: setup demo test test-unit test-slow test-all docs clean

# the jcfpm plugin is compiled at install: reinstall when its sources change
$(BIN)/.installed: pyproject.toml setup.py $(wildcard eild_lmp/lammps/plugin_src/*.cpp eild_lmp/lammps/plugin_src/*.h)
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q -e ".[test]"
	touch $@

setup: $(BIN)/.installed

# set up, then run the embedded default scene (replaces runs/small if it exists)
demo: setup
	$(BIN)/eild-lmp run inputs/three_point_bending_small.toml --out runs/small --force

# set up, then run the default test suite (README: what each tier costs)
test: setup
	$(BIN)/python -m pytest -q

# the pure tests only: no LAMMPS run, no subprocess (about two minutes)
test-unit: setup
	$(BIN)/python -m pytest -q tests/unit

# only the long runs behind the `slow` marker (CI runs them after `make test`)
test-slow: setup
	$(BIN)/python -m pytest -q -m slow

# both: the default suite and the long runs
test-all: setup
	$(BIN)/python -m pytest -q -m "slow or not slow"

# the documentation site into site/ (warnings are errors)
docs: setup
	$(BIN)/mkdocs build --strict

clean:
	rm -rf $(VENV) runs site .pytest_cache
