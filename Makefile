# curvature: discrete curvature schemes and the harness that reproduces Xu & Xu.
# Every user-facing target depends on `install`, so a fresh clone needs only python3 and make.
SHELL := /bin/bash
.SHELLFLAGS := -euo pipefail -c
.DELETE_ON_ERROR:
.DEFAULT_GOAL := help
MAKEFLAGS += --no-builtin-rules

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

EXPERIMENTS := counterexample theorem41 cubic surfaces noise valence3 twomesh
# SCHEMES="G2 G5 mypkg.mod:fn" replaces the config's scheme list for one run (modules found on PYTHONPATH).
# It reaches the experiment through the environment (CURVATURE_SCHEMES), never through a shell or a make
# expansion: `$(value ...)` keeps `$(shell ...)` as text, the simple (:=) copy is exported as it is, and
# the experiment refuses anything that is not a scheme name in one line.
SCHEMES ?=
override SCHEMES := $(value SCHEMES)
export CURVATURE_SCHEMES := $(SCHEMES)
# Where configs are read and results written (the smoke tests point these at tiny configs and a temp folder).
# Only the default targets write the committed results/: a run with SCHEMES= (and every `make compare`) writes to
# the git-ignored runs/<target>/ unless RESULTS_DIR= names another folder.
CONFIG_DIR ?= configs
RESULTS_DIR ?= $(if $(strip $(SCHEMES)),runs,results)
# make compare never writes results/: runs/ unless RESULTS_DIR= is given on the command line or in the environment.
COMPARE_DIR = $(if $(filter file,$(origin RESULTS_DIR)),runs,$(RESULTS_DIR))
README ?= README.md
BENCH_ARGS ?=
# make test runs on every core (pytest-xdist; a module's tests that share a fixture stay in one worker), without the
# tests marked slow: its smoke runs render no figure (make test-full runs every test, make test-slow only the slow
# ones, every target's figures among them; .ci/run runs both parts).
# TEST_ARGS="-n 0" runs serially; TEST_ARGS="-n 0 -k table1" one part.
TEST_ARGS ?= -n auto --dist loadgroup
# make test and make test-full run make lint first (ruff on the whole tree); LINT= skips it.
LINT ?= lint
# The test targets keep bytecode (the package's, and pytest's assert-rewritten test modules, in the git-ignored
# __pycache__/ folders) even where PYTHONDONTWRITEBYTECODE is set: otherwise every run compiles and rewrites every
# test module again, in each worker (2.2 s of a worker's 3 s collection here).
TEST_ENV := PYTHONDONTWRITEBYTECODE=
WITH_SCHEMES = --schemes-env CURVATURE_SCHEMES
.PHONY: help install lint test test-slow test-full bench docs clean table1 table2 table2-large experiments leaderboard meshers compare readme $(EXPERIMENTS)

help: ## list the targets
	@grep -hE '^[a-zA-Z0-9_-]+:.*## ' $(MAKEFILE_LIST) | awk 'BEGIN {FS = ":.*## "}; {printf "  %-16s %s\n", $$1, $$2}'

install: $(STAMP) ## create .venv and install the package with every extra: harness, peers, plot, vtk, progress, fast, dask, dev, docs (only when needed)

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	@# the distribution was called curvature before 0.2.0: drop that name from an older .venv
	$(PY) -m pip uninstall --quiet --yes curvature 2>/dev/null || true
	$(PY) -m pip install --quiet -e '.[harness,peers,plot,vtk,progress,fast,dask,dev,docs]'
	@# compile the optional numba path into its cache now (~20 s), not inside a user's first call on a large mesh
	$(PY) -m curvature._jit_warm
	touch $@

lint: install ## ruff on the whole tree (the rules of pyproject.toml)
	$(VENV)/bin/ruff check .

test: install $(LINT) ## run the test suite without its slow tests (on every core), after make lint
	$(TEST_ENV) $(PY) -m pytest -q -m "not slow" $(TEST_ARGS)

test-slow: install ## run only the slow tests (every target's figures, clean-venv install, docs build, subprocesses, pools, clusters)
	$(TEST_ENV) $(PY) -m pytest -q -m slow $(TEST_ARGS)

test-full: install $(LINT) ## run every test, the slow ones too
	$(TEST_ENV) $(PY) -m pytest -q $(TEST_ARGS)

bench: install ## speed benchmarks (ring schemes, whole meshes vs libigl)
	$(PY) -m bench.run_bench $(BENCH_ARGS)

table1: install ## regenerate results/table1 (the paper's Table 1, regular vertices) from configs/table1.yaml
	$(PY) -m experiments.paper.table1 --config $(CONFIG_DIR)/table1.yaml --out $(RESULTS_DIR)/table1 $(WITH_SCHEMES)

table2: install ## regenerate results/table2 (the paper's Table 2, random spheres) from configs/table2.yaml
	$(PY) -m experiments.paper.table2 --config $(CONFIG_DIR)/table2.yaml --out $(RESULTS_DIR)/table2 $(WITH_SCHEMES)

table2-large: install ## random spheres up to N = 10^6 (configs/table2_large.yaml -> results/table2_large)
	$(PY) -m experiments.paper.table2 --config $(CONFIG_DIR)/table2_large.yaml --out $(RESULTS_DIR)/table2_large $(WITH_SCHEMES)

leaderboard: install ## the paper's schemes against libigl, trimesh, VTK and MeshLab on five protocols (configs/leaderboard.yaml -> results/leaderboard)
	$(PY) -m experiments.studies.leaderboard --config $(CONFIG_DIR)/leaderboard.yaml --out $(RESULTS_DIR)/leaderboard $(WITH_SCHEMES)

compare: install ## your schemes vs the paper, built-ins, peers: make compare SCHEMES="mod:fn ..." (runs/compare)
	$(PY) -m experiments.studies.compare --config $(CONFIG_DIR)/compare.yaml --out $(COMPARE_DIR)/compare $(WITH_SCHEMES)

meshers: install ## every scheme on marching-cubes, gmsh, Loop, remeshed, CAD and random meshes of exact surfaces (configs/meshers.yaml -> results/meshers)
	$(PY) -m experiments.studies.meshers --config $(CONFIG_DIR)/meshers.yaml --out $(RESULTS_DIR)/meshers $(WITH_SCHEMES)

experiments: $(EXPERIMENTS) ## every experiment beyond the tables, each also a target of its own:
counterexample: ## Section 6: the valence-4 ring does not see c in x^2 + cxy + y^2
theorem41: ## Theorem 4.1: valence-6 parallelogram rings, orders of every scheme
cubic: ## regular vertices with cubic terms, valences 3..10
surfaces: ## ellipsoid and torus, irregular meshes, non-umbilic errors
noise: ## normal noise sigma = c eta^p, p = 1, 2, 3
valence3: ## regular valence-3 vertices (the open problem)
twomesh: ## Borrelli et al.'s two-valence method against G5

$(EXPERIMENTS): install
	$(PY) -m experiments.studies.$@ --config $(CONFIG_DIR)/$@.yaml --out $(RESULTS_DIR)/$@ $(WITH_SCHEMES)

docs: install ## build the documentation site into site/ (MkDocs Material; experiment pages generated from results/; warnings are errors)
	$(PY) -m tools.docs --out site

readme: install ## splice the generated tables from results/ into README.md
	$(PY) -m tools.readme --readme $(README)

clean: ## remove the virtual environment and caches
	rm -rf $(VENV) .pytest_cache .hypothesis *.egg-info site
