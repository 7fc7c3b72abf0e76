# Developer entry points: `make demo` runs the conveyor demo, `make test` runs every test.
# Both set themselves up from nothing: a virtual environment, the package, the C runtime.

PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.reactc-installed

.PHONY: all venv runtime demo test bench clean tools

all: test

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e ".[dev]"
	touch $@

venv: $(STAMP)

runtime: $(STAMP)
	$(MAKE) -s -C runtime EIGEN_INC="$$($(PY) -m reactc.resources eigen)"

# clang is used by the strict-C tests; install it where it is missing and we may.
tools:
	@command -v clang >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing clang for the strict-C tests"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang) >/dev/null 2>&1 \
	      || echo "warning: could not install clang; strict-C tests run with gcc only"; \
	  else echo "warning: clang not found; strict-C tests run with gcc only"; fi; }

demo: runtime
	$(VENV)/bin/reactc check examples/conveyor/conveyor.react
	$(VENV)/bin/reactc run examples/conveyor/conveyor.react --backend sim \
	  --scenario examples/conveyor/scenarios/nominal.toml \
	  --trace out/nominal.csv --report out/nominal.json

# One pytest worker per core (pytest-xdist); loadgroup keeps the tests of a module that builds
# all its binaries in one fixture (marked xdist_group) on one worker, so they are built once.
# PYTEST_XDIST= runs in one process; PYTEST_ARGS adds options: make test PYTEST_ARGS="-k sim".
PYTEST_XDIST ?= -n auto --dist loadgroup

test: runtime tools
	$(PY) -m pytest $(PYTEST_XDIST) $(PYTEST_ARGS)

bench: runtime
	$(PY) bench/check_scale.py

clean:
	rm -rf runtime/build examples/*/build out .pytest_cache
