# Developer entry points: `make demo` runs the conveyor demo, `make test` runs every test.
# Both set themselves up from nothing: a virtual environment, the package, the C runtime.

PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.reactc-installed

.PHONY: all venv runtime demo test test-core bench footprint results refinement clean tools graphviz fuzz fuzz-corpus analyze

all: test

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -e ".[dev]"
	@$(PY) -m pip install -q -e ".[cluster]" || echo "warning: could not install the cluster extra" \
	  "(Dask distributed); reactc sweep --scheduler and its test are unavailable"
	@$(PY) -m pip install -q -e ".[mujoco]" || echo "warning: could not install the mujoco extra" \
	  "(MuJoCo's headers and library); --backend mujoco and its tests are unavailable"
	@$(PY) -m pip install -q -e ".[lsp]" || echo "warning: could not install the lsp extra" \
	  "(pygls); reactc lsp and its tests are unavailable"
	touch $@

venv: $(STAMP)

runtime: $(STAMP)
	$(MAKE) -s -C runtime EIGEN_INC="$$($(PY) -m reactc.resources eigen)"

# Graphviz's dot renders `reactc graph`'s SVG and PNG (its DOT output needs nothing).
graphviz:
	@command -v dot >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing graphviz for reactc graph"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq graphviz) >/dev/null 2>&1 \
	      || echo "warning: could not install graphviz; reactc graph writes .dot only"; \
	  else echo "warning: Graphviz's dot not found; reactc graph writes .dot only (apt-get install graphviz)"; fi; }

# clang is used by the strict-C tests, frama-c (Eva) by the analysis test, the Cortex-M
# toolchain and QEMU by the embedded tests (docs/embedded.md), chromium by the report page's
# browser test, node/npm and vim by the editors' tests; install them where they are missing
# and we may.
tools: graphviz
	@command -v clang >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing clang for the strict-C tests"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang) >/dev/null 2>&1 \
	      || echo "warning: could not install clang; strict-C tests run with gcc only"; \
	  else echo "warning: clang not found; strict-C tests run with gcc only"; fi; }
	@command -v frama-c >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing frama-c-base for the Eva analysis test"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq frama-c-base) >/dev/null 2>&1 \
	      || echo "warning: could not install frama-c-base; the Eva test is skipped"; \
	  else echo "warning: frama-c not found; the Eva test is skipped"; fi; }
	@{ command -v arm-none-eabi-gcc >/dev/null 2>&1 && command -v qemu-system-arm >/dev/null 2>&1; } || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing gcc-arm-none-eabi, newlib and qemu-system-arm for the embedded tests"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq gcc-arm-none-eabi \
	      libnewlib-arm-none-eabi qemu-system-arm) >/dev/null 2>&1 \
	      || echo "warning: could not install the Cortex-M toolchain or QEMU; the qemu tests are skipped"; \
	  else echo "warning: arm-none-eabi-gcc or qemu-system-arm not found; the embedded and qemu tests are skipped"; fi; }
	@command -v chromium >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing chromium for the report page's browser test"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) >/dev/null 2>&1 \
	      || echo "warning: could not install chromium; the browser test is skipped"; \
	  else echo "warning: chromium not found; the browser test is skipped"; fi; }
	@{ command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1; } || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing nodejs and npm for the editors' tests (the TextMate engine, the VS Code package)"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq nodejs npm) >/dev/null 2>&1 \
	      || echo "warning: could not install nodejs and npm; the editors' engine tests are skipped"; \
	  else echo "warning: node or npm not found; the editors' engine tests are skipped"; fi; }
	@command -v vim >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing vim for the Vim syntax test"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq vim) >/dev/null 2>&1 \
	      || echo "warning: could not install vim; the Vim syntax test is skipped"; \
	  else echo "warning: vim not found; the Vim syntax test is skipped"; fi; }

# Frama-C's Eva on every shipped example: alarms and unproven properties, per spec.
analyze: $(STAMP)
	$(PY) tests/analysis/eva.py --out out/analysis examples/*/*.react

demo: runtime graphviz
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

# The core suite alone: without the tests of the extras (MuJoCo, the cross toolchain and
# QEMU, the browser, Dask, the editors' engines from npm), the long analyses (Eva,
# coverage-guided fuzzing) and the slow builds (a standalone runtime copy from nothing).
EXTRAS := mujoco or qemu or browser or cluster or analysis or editors or slow
test-core: runtime
	$(PY) -m pytest $(PYTEST_XDIST) -m "not ($(EXTRAS))" $(PYTEST_ARGS)

# Coverage-guided fuzzing of the front end (atheris): unbounded, or FUZZ_TIME seconds.
# New inputs go to out/fuzz/corpus, crashes to out/fuzz/crash-*; tests/fuzz/corpus is the
# seed corpus (copy what is worth keeping there; fuzz-corpus adds the seed specs).
FUZZ_TIME ?=
fuzz: $(STAMP)
	@$(PY) -c "import atheris" 2>/dev/null || $(PY) -m pip install -q atheris
	mkdir -p out/fuzz/corpus
	$(PY) tests/fuzz/fuzz_frontend.py out/fuzz/corpus tests/fuzz/corpus -timeout=60 \
	  -artifact_prefix=out/fuzz/ $(if $(FUZZ_TIME),-max_total_time=$(FUZZ_TIME))

fuzz-corpus:
	for f in examples/*/*.react examples/*/*/*.react tests/diagnostics/*.react tests/golden/*/spec.react; do \
	  [ -L "$$f" ] || cp "$$f" tests/fuzz/corpus/"$$(echo "$$f" | tr / _)"; done

bench: runtime
	$(PY) bench/check_scale.py
	$(PY) bench/mujoco_speed.py

# docs/embedded.md's table: text, rodata, state, stack, instructions per step (host, cortex-m4).
footprint: runtime
	$(PY) bench/footprint.py

# The robustness curves of docs/results.md: reactive against open-loop, 1,000 episodes per
# point (about 5 minutes on two cores). One study: $(PY) bench/results.py --study NAME.
results: runtime
	$(PY) bench/results.py

# docs/refinement.md: v1, v2 and v3 of the conveyor on identical worlds, 200 episodes per
# point (500 on noisy.toml). One study: $(PY) bench/refinement.py --study NAME.
refinement: runtime
	$(PY) bench/refinement.py

clean:
	rm -rf runtime/build examples/*/build out .pytest_cache
