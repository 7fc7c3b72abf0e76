"""The partition proof is bounded by z3's deterministic resource limit, not by wall-clock
time: the same spec checks the same way on a busy machine, and a limit too small says so
at the partition, with the setting to raise."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "tests" / "diagnostics" / "partition_mixed_sound.react"  # decided by z3


@pytest.fixture
def check(reactc):
    """`reactc check SPEC` with REACTC_SOLVER_RLIMIT set to the limit given (None: unset)."""
    return lambda limit: reactc("check", str(SPEC), env={"REACTC_SOLVER_RLIMIT": limit})


def test_default_limit_decides_the_partition(check) -> None:
    done = check(None)
    assert done.returncode == 0, done.stderr
    assert "ok (1 task)" in done.stdout


def test_a_small_limit_is_an_error_at_the_partition(check) -> None:
    done = check("100")
    assert done.returncode == 1
    head = done.stderr.splitlines()[0]
    assert head.startswith(f"{SPEC}:9:3: error: the solver could not decide this partition")
    assert "REACTC_SOLVER_RLIMIT=100" in head and "REACTC_SOLVER_RLIMIT=1000" in head
    assert check("100").stderr == done.stderr  # the same verdict every time
