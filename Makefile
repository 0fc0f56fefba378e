# Two entry points (README): `make repro` runs the pipeline, `make test` runs the tests.
# Both create the virtual environment in .venv on first use.
VENV ?= .venv
PYTHON ?= python3
PY := $(VENV)/bin/python
export PATH := $(abspath $(VENV))/bin:$(PATH)

.PHONY: install repro test

$(VENV)/.installed: pyproject.toml constraints.txt
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -c constraints.txt -e '.[test]'
	touch $@

install: $(VENV)/.installed

repro: install
	dvc repro

test: install
	$(PY) -m pytest -q

# Benchmarks. Flower's simulation engine lives in its own environment: its pins
# clash with MLflow's, and the Flower cell needs only the training code (no DVC, no MLflow).
VENV_FLOWER ?= .venv-flower
FLOWER_DEPS := $(shell grep -E '^(torch|torchvision|numpy)==' constraints.txt) scikit-learn opencv-python-headless pandas pyyaml tqdm matplotlib 'flwr[simulation]>=1.21'

$(VENV_FLOWER)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV_FLOWER)
	$(VENV_FLOWER)/bin/pip install --quiet $(FLOWER_DEPS)
	$(VENV_FLOWER)/bin/pip install --quiet --no-deps -e .
	touch $@

.PHONY: benchmarks
benchmarks: install $(VENV_FLOWER)/.installed
	$(PY) benchmarks/run.py --flower-python $(VENV_FLOWER)/bin/python
	$(PY) benchmarks/profile_cells.py
	$(PY) benchmarks/roofline.py
