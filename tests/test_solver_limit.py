"""The partition proof is bounded by z3's deterministic resource limit, not by wall-clock
time: the same spec checks the same way on a busy machine, and a limit too small says so
at the partition, with the setting to raise."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "tests" / "diagnostics" / "partition_mixed_sound.react"  # decided by z3


def check(limit: str | None) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env.pop("REACTC_SOLVER_RLIMIT", None)
    if limit is not None:
        env["REACTC_SOLVER_RLIMIT"] = limit
    return subprocess.run([sys.executable, "-m", "reactc", "check", str(SPEC)], capture_output=True,
                          text=True, env=env)


def test_default_limit_decides_the_partition() -> None:
    done = check(None)
    assert done.returncode == 0, done.stderr
    assert "ok (1 task)" in done.stdout


def test_a_small_limit_is_an_error_at_the_partition() -> None:
    done = check("100")
    assert done.returncode == 1
    head = done.stderr.splitlines()[0]
    assert head.startswith(f"{SPEC}:9:3: error: the solver could not decide this partition")
    assert "REACTC_SOLVER_RLIMIT=100" in head and "REACTC_SOLVER_RLIMIT=1000" in head
    assert check("100").stderr == done.stderr  # the same verdict every time
