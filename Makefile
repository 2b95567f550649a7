# fma: the two commands of the README. Both bootstrap .venv on first use.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.fma-installed
RAY_STAMP := $(VENV)/.fma-ray-installed
PKGS := $(wildcard src/*/setup.py)
export ROS_AUTOMATIC_DISCOVERY_RANGE := LOCALHOST
export PYTHONUNBUFFERED := 1

.PHONY: demo test venv bench lint clean help docs docs-build
help:  ## list the targets
	@grep -E '^[a-z-]+:.*##' $(MAKEFILE_LIST) | sed 's/:.*## /\t/'

$(STAMP): requirements.txt constraints.txt $(PKGS) tools/ament_prefix.py tools/warm_kernels.py
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip==24.3.1
	$(PY) -m pip install -q -c constraints.txt -r requirements.txt
	for p in $(dir $(PKGS)); do $(PY) -m pip install -q --no-deps --no-build-isolation -e $$p || exit 1; done
	$(PY) tools/ament_prefix.py --prefix $(VENV)
	$(PY) tools/warm_kernels.py
	@touch $(STAMP)

venv: $(STAMP)  ## create/update the virtualenv (ROS 2 Jazzy wheels, MuJoCo, ...)

# the optional Ray extra (campaigns on a cluster); the tests need it for their small Ray test
$(RAY_STAMP): $(STAMP) requirements-ray.txt
	$(PY) -m pip install -q -c constraints.txt -r requirements-ray.txt
	@touch $(RAY_STAMP)

# ruff alone (pinned in requirements-dev.txt and constraints.txt): lint needs no ROS install
LINT_STAMP := $(VENV)/.fma-lint-installed
$(LINT_STAMP): requirements-dev.txt constraints.txt
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q -c constraints.txt $$(grep -E '^ruff==' requirements-dev.txt | cut -d' ' -f1)
	@touch $(LINT_STAMP)

lint: $(LINT_STAMP)  ## ruff: pyflakes and pycodestyle over the whole tree (config in ruff.toml)
	$(VENV)/bin/ruff check .

test: $(STAMP) $(RAY_STAMP)  ## run the whole test suite: unit tests on 2 workers, then the node graphs alone
	-$(VENV)/bin/fastdds shm clean >/dev/null 2>&1
	$(VENV)/bin/pytest -n 2 tests/unit
	$(VENV)/bin/pytest -n 0 tests/integration

demo: $(STAMP)  ## take off, hover, fly waypoints, land; record a bag under out/; print a summary
	$(VENV)/bin/fma demo

bench: $(STAMP)  ## benchmarks (JSON on stdout; bag_throughput takes ~90 s)
	$(PY) bench/sim_speed.py
	$(PY) bench/primitives.py
	$(PY) bench/catcher.py
	$(PY) bench/mpc.py
	$(PY) bench/attitude_kf.py
	$(PY) bench/uwb_ekf.py
	$(PY) bench/relaxed_hover.py
	$(PY) bench/viz_cpu.py
	$(PY) bench/fleet_cpu.py --vehicles 1 2 4
	$(PY) bench/wake_cost.py
	$(PY) bench/graph_cpu.py
	$(PY) bench/bag_throughput.py

DOCS_STAMP := $(VENV)/.fma-docs-installed
$(DOCS_STAMP): $(STAMP) docs/requirements.txt
	$(PY) -m pip install -q -c constraints.txt -r docs/requirements.txt
	@touch $(DOCS_STAMP)

# the reference pages construct every node (DDS discovery off, see tools/docs_reference.py)
DOCS_ENV := ROS_LOG_DIR=$$(mktemp -d) NO_MKDOCS_2_WARNING=1 DISABLE_MKDOCS_2_WARNING=true

docs: $(DOCS_STAMP)  ## serve the docs site on http://127.0.0.1:8000 (rebuilds on change)
	$(DOCS_ENV) $(VENV)/bin/mkdocs serve --dev-addr 127.0.0.1:8000

docs-build: $(DOCS_STAMP)  ## build the docs site strictly (warnings fail) into out/site
	$(DOCS_ENV) $(VENV)/bin/mkdocs build --strict --clean

clean:  ## remove build products (keeps .venv)
	rm -rf out build install log .pytest_cache
