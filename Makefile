# Two entry points (README): `make repro` runs the pipeline, `make test` runs the tests.
# Both create the virtual environment in .venv on first use.
VENV ?= .venv
PYTHON ?= python3
PY := $(VENV)/bin/python
export PATH := $(abspath $(VENV))/bin:$(PATH)

.PHONY: install repro test test-deploy

# pip byte-compiles what it installs: where PYTHONDONTWRITEBYTECODE is set, every process would
# otherwise compile torch and the rest anew when it imports them (seconds per process).
$(VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -c constraints.txt -e '.[test]'
	touch $@

install: $(VENV)/.installed

repro: install
	dvc repro

# The tests on every core: tests sharing a built repository or a federation stay in one worker
# (--dist loadgroup), and the long ones start first (tests/conftest.py).
test: install
	$(PY) -m pytest -q -n auto --dist loadgroup --no-loadscope-reorder --durations=15

# The deployment tests alone: Flower on loopback.
test-deploy: install
	$(PY) -m pytest -q -m deploy

# Benchmarks. The comparison with Flower's simulation engine needs its Ray extra.
.PHONY: benchmarks
benchmarks: install
	$(PY) -m pip install --quiet -c constraints.txt -e '.[test,simulation]'
	$(PY) benchmarks/run.py
	$(PY) benchmarks/profile_cells.py
	$(PY) benchmarks/roofline.py
