"""A user's own backend (real hardware) is one C file, added at make time; the generated
controller drives it in closed loop, and never by default."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from reactc.cli import main

# The module's fixtures build and run once: under xdist the module stays on one worker.
pytestmark = pytest.mark.xdist_group("test_user_backend")

ROOT = Path(__file__).resolve().parents[2]
SPEC = ROOT / "examples" / "distance" / "distance.react"
FAKE = ROOT / "tests" / "codegen" / "c" / "fake_hw.c"


def _make(out: Path, *args: str) -> None:
    done = subprocess.run(["make", "-s", "-C", str(out), *args], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr


@pytest.fixture(scope="module")
def built(runtime_build: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("hw")
    assert main(["compile", str(SPEC), "-o", str(out)]) == 0  # errors: in the setup's captured output
    _make(out, "BACKENDS=rt_backend_fake", f"BACKEND_SRC={FAKE}")
    return out


def _run(binary: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(binary), *args], capture_output=True, text=True, timeout=30)


def test_closed_loop_on_the_users_backend(built: Path, tmp_path: Path) -> None:
    trace = tmp_path / "t.csv"
    done = _run(built / "keep_distance", "--backend", "fake", "--trace", str(trace))
    assert done.returncode == 0, done.stderr
    rows = [r.split(",") for r in trace.read_text().splitlines()]
    header, first, last = rows[0], rows[1], rows[-1]
    dist = header.index("range")
    assert first[2] == "too_far" and first[3] == "approach"  # 1.5 m from the wall
    assert last[2:5] == ["in_band", "hold", "40"]  # settled, main reaction done
    assert 0.4 <= float(last[dist]) <= 0.6


def test_backend_settings_come_through(built: Path) -> None:
    done = _run(built / "keep_distance", "--backend", "fake", "--set", "wall=3")
    assert done.returncode == 1
    assert "wall out of reach" in done.stderr


def test_hardware_is_never_the_default(built: Path) -> None:
    done = _run(built / "keep_distance")
    assert done.returncode == 2
    assert "backend 'sim'" in done.stderr and "'range'" in done.stderr


def test_rebuilding_without_it_drops_it(built: Path, tmp_path: Path) -> None:
    out = tmp_path / "again"
    subprocess.run(["cp", "-r", str(built), str(out)], check=True)
    _make(out)
    done = _run(out / "keep_distance", "--backend", "fake")
    assert done.returncode == 2
    assert "unknown backend 'fake'" in done.stderr
