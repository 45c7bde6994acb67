# hri-workbench: every target builds .venv from environment.lock when needed (DESIGN §2).
SHELL := /bin/bash
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV ?= .venv
BIN := $(VENV)/bin
PROFILE ?= class

.PHONY: venv lab reproduce test lint bench lock clean

## venv: build .venv from environment.lock (nothing to do when the lock is unchanged)
venv:
	@PYTHON=$(PYTHON) VENV=$(VENV) bash tools/venv.sh

## lab: JupyterLab bound to 127.0.0.1, opening notebooks/; rooted at the project so that reports/ opens too
lab: venv
	$(BIN)/jupyter lab --ServerApp.root_dir=. --LabApp.default_url=/lab/tree/notebooks \
	  --ServerApp.ip=127.0.0.1 --no-browser \
	  $(if $(filter 0,$(shell id -u)),--allow-root)  # root in containers and CI machines

## reproduce: execute every notebook headlessly in the class profile into reports/
reproduce: venv
	$(BIN)/hri-workbench run all --profile $(PROFILE)

## test: ruff, then the whole suite (notebooks included) in the ci profile
test: venv lint
	HRI_PROFILE=ci $(BIN)/python -m pytest

## lint: ruff (code and notebooks, CONTRIBUTING.md), notebooks committed without outputs
lint: venv
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/hri-workbench check-notebooks

## bench: performance figures (rates and ratios), not part of the tests
bench: venv
	@set -e; for f in benchmarks/bench_*.py; do echo "== $$f"; $(BIN)/python "$$f"; done

## lock: regenerate environment.lock from requirements.in (README, "The lock")
lock:
	PYTHON=$(PYTHON) bash tools/lock.sh

clean:
	rm -rf $(VENV) reports .pytest_cache .ruff_cache
