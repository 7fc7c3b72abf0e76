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
	@$(PY) -m pip install -q -e ".[falsify]" || echo "warning: could not install the falsify extra" \
	  "(cma, optuna); reactc falsify --method cmaes/tpe and its tests are unavailable"
	@$(PY) -m pip install -q -e ".[bench]" || echo "warning: could not install the bench extra" \
	  "(psy-taliro); bench/falsify.py skips psy-taliro's rows"
	@$(PY) -m pip install -q -e ".[lsp]" || echo "warning: could not install the lsp extra" \
	  "(pygls); reactc lsp and its tests are unavailable"
	touch $@

venv: $(STAMP)

runtime: $(STAMP)
	$(MAKE) -s -C runtime EIGEN_INC="$$($(PY) -m reactc.resources eigen)"

# $(call apt_tool,TEST,PACKAGES,FOR WHAT,WITHOUT IT): when the shell command TEST fails, install
# the Debian PACKAGES with apt where we are root and may, else say plainly what is given up.
# (No commas in the arguments: they would split them.)
define apt_tool
@{ $(1); } >/dev/null 2>&1 || { \
  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
    echo "installing $(2) $(3)"; \
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq $(2)) >/dev/null 2>&1 \
      || echo "warning: could not install $(2); $(4)"; \
  else echo "warning: $(2) not found; $(4) (apt-get install $(2))"; fi; }
endef

# Graphviz's dot renders `reactc graph`'s SVG and PNG (its DOT output needs nothing).
graphviz:
	$(call apt_tool,command -v dot,graphviz,for reactc graph,reactc graph writes .dot only)

# clang is used by the strict-C tests, frama-c (Eva) by the analysis test, the Cortex-M
# toolchain and QEMU by the embedded tests (docs/embedded.md), chromium by the report page's
# browser test, node/npm and vim by the editors' tests; install them where they are missing
# and we may.
tools: graphviz
	$(call apt_tool,command -v clang,clang,for the strict-C tests,the strict-C tests run with gcc only)
	$(call apt_tool,command -v frama-c,frama-c-base,for the Eva analysis test,the Eva test is skipped)
	$(call apt_tool,command -v arm-none-eabi-gcc && command -v qemu-system-arm,gcc-arm-none-eabi \
	  libnewlib-arm-none-eabi qemu-system-arm,for the embedded tests,the embedded and qemu tests are skipped)
	$(call apt_tool,command -v chromium,chromium,for the report page's browser test,the browser test is skipped)
	$(call apt_tool,command -v node && command -v npm,nodejs npm,for the editors' tests (the TextMate \
	  engine and the VS Code package),the editors' engine tests are skipped)
	$(call apt_tool,command -v vim,vim,for the Vim syntax test,the Vim syntax test is skipped)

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

# Every speed bench, whose figures docs/performance.md quotes (long: sweep_speed.py alone
# runs 10,500 episodes several times; bench/curves.py redraws docs/images/performance/). The studies of
# docs/results.md and docs/refinement.md are `make results` and `make refinement`.
bench: runtime
	$(PY) bench/check_scale.py
	$(PY) bench/compile_scale.py
	$(PY) bench/fmt_scale.py
	$(PY) bench/step_time.py
	$(PY) bench/sim_speed.py
	$(PY) bench/sweep_speed.py
	$(PY) bench/realtime_jitter.py
	$(PY) bench/mujoco_speed.py
	$(PY) bench/footprint.py
	$(PY) bench/curves.py

# docs/embedded.md's table: text, rodata, state, stack, instructions per step (host, cortex-m4).
footprint: runtime
	$(PY) bench/footprint.py

# The robustness curves of docs/results.md: reactive against open-loop, 1,000 episodes per
# point (about 5 minutes on two cores), then the stress tests of docs/results.md and
# docs/refinement.md (two-error maps, baselines, ablation, v4: bench/stress.py, about an
# hour on two shared cores). One study: $(PY) bench/results.py --study NAME, or
# $(PY) bench/stress.py --study NAME.
results: runtime
	$(PY) bench/results.py
	$(PY) bench/stress.py

# docs/refinement.md: v1, v2 and v3 of the conveyor on identical worlds, 200 episodes per
# point (500 on noisy.toml). One study: $(PY) bench/refinement.py --study NAME.
refinement: runtime
	$(PY) bench/refinement.py

clean:
	rm -rf runtime/build examples/*/build out .pytest_cache
