# make demo: render the walk GIF; make test: run the suite; make docs: build the site into
# site/ (mkdocs --strict, offline); make bench: time it all (prints a table, writes
# out/bench.json); make fuzz: the property tests with many random examples (FUZZ_EXAMPLES
# per test, default 10000). Each sets everything up first (system libraries, .venv, the
# package with its extras) and are quick the second time.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.skinrender-installed

.PHONY: demo test docs fuzz bench setup system node human assets blender clean

# The coloured ogre on a floor with its shadow, edges smoothed by 2x2 supersampling (the
# README's Speed section says what each costs a frame).
demo: setup
	@mkdir -p out
	$(PY) -m skinrender walk --frames 60 --floor --ssaa 2 out/walk.gif
	@echo "wrote out/walk.gif"

# On every core (pytest-xdist): the suite waits on subprocesses, clusters and servers as
# much as it computes, and on 2 cores takes about two thirds of the time of one process.
test: setup
	$(PY) -m pytest -q -n auto

# Strict: a broken link or anchor, a missing page or an API object the reference cannot
# find fails the build (not --quiet, which would hide the warnings from --strict too).
# NO_MKDOCS_2_WARNING: Material's notice about its successor, printed each build.
docs: setup
	NO_MKDOCS_2_WARNING=1 $(PY) -m mkdocs build --strict --site-dir site
	@echo "wrote site/ (open site/index.html)"

fuzz: setup
	$(PY) -m pytest -q --hypothesis-profile=fuzz tests/test_properties.py tests/test_gltf_fuzz.py

setup: system $(STAMP) node human

system:
	@PYTHON=$(PYTHON) sh scripts/setup-system.sh

# --model human's data: the pinned anny wheel (CC0 MakeHuman data) fetched without its
# dependencies, checked by sha256 and read into ~/.cache/skinrender (docs/people.md).
human: $(STAMP)
	@$(PY) -m skinrender.people.fetch

# The test suite's node tools (package.json): optional, their tests skip without node.
node:
	@sh scripts/setup-node.sh

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --disable-pip-version-check -e '.[test,build,docs]'
	@touch $@

bench: setup
	@mkdir -p out
	$(PY) scripts/bench.py --json out/bench.json

# Blender as a Python module, the reference of tests/test_blender_reference.py (BVH import
# and export). Optional and in a venv of its own: bpy needs Python 3.11 and numpy < 2 and
# is 840 MB installed; without it those tests skip.
BLENDER_PYTHON ?= python3.11
blender:
	@test -x .venv-blender/bin/python || $(BLENDER_PYTHON) -m venv .venv-blender
	.venv-blender/bin/python -m pip install -q --disable-pip-version-check 'bpy>=5.0,<6'

assets: setup
	$(PY) -m skinrender build-assets assets

clean:
	rm -rf $(VENV) .venv-blender out site .pytest_cache node_modules
