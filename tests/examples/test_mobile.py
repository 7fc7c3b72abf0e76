"""The mobile example (examples/mobile, docs/mujoco.md): a planar base with three IR
rangefinders drives around an obstacle to its goal in a walled arena without touching a
wall. Skipped, with the reason, where the reactc[mujoco] extra is not installed."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from reactc.resources import mujoco_paths

ROOT = Path(__file__).resolve().parents[2]
MOBILE = ROOT / "examples" / "mobile"
SPEC = MOBILE / "mobile.react"
ARENA = MOBILE / "arena.xml"


def _reactc(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "reactc", *args], capture_output=True, text=True, cwd=ROOT)


def test_mobile_checks_clean(reactc) -> None:
    done = reactc("check", str(SPEC), cwd=ROOT)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "ok (1 task)" in done.stdout
    assert "warning" not in done.stdout + done.stderr


@pytest.mark.mujoco
@pytest.mark.skipif(mujoco_paths() is None, reason="the reactc[mujoco] extra is not installed "
                    "(pip install 'reactc[mujoco]'; make test installs it where it can)")
def test_mobile_reaches_the_goal_without_touching_a_wall(tmp_path: Path) -> None:
    report = tmp_path / "report.json"
    trace = tmp_path / "trace.csv"
    done = _reactc("run", str(SPEC), "--backend", "mujoco", "--model", str(ARENA),
                   "--report", str(report), "--trace", str(trace))
    assert done.returncode == 0, done.stdout + done.stderr
    assert "outcome: reached, no impact" in done.stdout   # the model names its success
    got = json.loads(report.read_text())
    assert got["halt"] == "ok"
    assert got["impact"] is False and got["reached"] is True and "grasped" not in got
    assert got["max_contact_force"] == 0
    x, y, _ = got["final"]["chassis"]
    assert (x - 2.0) ** 2 + (y - 0.0) ** 2 < 0.05 ** 2   # at the goal marker
    # It did have to avoid the obstacle: the front rangefinder's reaction ran.
    assert ",turn_away," in trace.read_text()
