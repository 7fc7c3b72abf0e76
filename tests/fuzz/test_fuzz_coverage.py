"""A bounded, reproducible run of the coverage-guided front-end fuzzer (tests/fuzz/): a
fixed libFuzzer seed and run count from the seed corpus, in a scratch corpus so the
repository's stays as it is. `make fuzz` is the unbounded run."""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FUZZER = ROOT / "tests" / "fuzz" / "fuzz_frontend.py"
RUNS = 300  # about 20 s on one core


@pytest.mark.analysis
@pytest.mark.skipif(importlib.util.find_spec("atheris") is None,
                    reason="atheris is not installed (pip install '.[dev]' on Python 3.11)")
def test_bounded_coverage_guided_run_finds_nothing(tmp_path: Path) -> None:
    scratch = tmp_path / "corpus"
    scratch.mkdir()
    done = subprocess.run([sys.executable, str(FUZZER), str(scratch), str(ROOT / "tests" / "fuzz" / "corpus"),
                           "-seed=1", f"-runs={RUNS}", "-timeout=60", "-max_total_time=300",
                           f"-artifact_prefix={tmp_path}/"],
                          capture_output=True, text=True, timeout=600)
    crashes = sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(("crash-", "timeout-", "oom-")))
    tail = "\n".join(done.stderr.splitlines()[-40:])
    assert done.returncode == 0 and not crashes, f"the fuzzer found {crashes}:\n{tail}"
    assert f"Done {RUNS} runs" in done.stderr, tail


def test_the_seed_corpus_holds_every_seed_spec() -> None:
    """The corpus starts from every example, diagnostics case and golden spec."""
    sys.path.insert(0, str(ROOT))
    from tests.fuzz.frontend import CORPUS, seed_specs

    corpus = {p.read_bytes() for p in CORPUS.iterdir()}
    missing = [str(p.relative_to(ROOT)) for p in seed_specs() if p.read_bytes() not in corpus]
    assert not missing, f"copy these into tests/fuzz/corpus (make fuzz-corpus): {missing}"
