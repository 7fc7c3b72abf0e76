"""reactc's stdout and stderr: a closed pipe (`reactc check ... | head`) ends no command
early and changes no exit code; a full disk is an error (exit 2), never an internal one."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
REFINE = ROOT / "examples" / "conveyor" / "refine"
GOOD = ROOT / "examples" / "distance" / "distance.react"


def _into_a_closed_pipe(args: list[str], tmp_path: Path, stderr_too: bool = False) -> tuple[int, str]:
    """Run reactc with stdout (and maybe stderr) on a pipe nobody reads any more, as `| head`
    leaves it once it has its lines; the exit code and what stderr said."""
    read, write = os.pipe()
    os.close(read)
    err = tmp_path / "stderr"
    with open(err, "wb") as f:
        done = subprocess.run([sys.executable, "-m", "reactc", *args], stdout=write,
                              stderr=write if stderr_too else f)
    os.close(write)
    return done.returncode, err.read_text()


def test_check_into_a_closed_pipe_keeps_its_exit_code(tmp_path: Path) -> None:
    bad = tmp_path / "bad.react"
    bad.write_text(GOOD.read_text().replace("period", "perod", 1))
    assert _into_a_closed_pipe(["check", str(GOOD), str(GOOD)], tmp_path) == (0, "")
    code, err = _into_a_closed_pipe(["check", str(GOOD), str(bad), str(GOOD)], tmp_path)
    assert code == 1 and err.startswith(f"{bad}:") and "Traceback" not in err and "internal error" not in err
    assert _into_a_closed_pipe(["check", str(bad)], tmp_path, stderr_too=True) == (1, "")


@pytest.mark.parametrize("old,new,code", [("v1", "v2", 0), ("v2", "v3", 1)])
def test_refine_into_a_closed_pipe_keeps_its_exit_code(old: str, new: str, code: int, tmp_path: Path) -> None:
    got, err = _into_a_closed_pipe(["refine", str(REFINE / f"{old}.react"), str(REFINE / f"{new}.react")], tmp_path)
    assert got == code and "Traceback" not in err and "reactc: " not in err


def test_help_into_a_closed_pipe(tmp_path: Path) -> None:
    assert _into_a_closed_pipe(["--help"], tmp_path) == (0, "")


def test_a_full_stdout_is_exit_2_with_the_os_error() -> None:
    if not os.path.exists("/dev/full"):
        pytest.skip("this system has no /dev/full")
    with open("/dev/full", "wb") as full:
        done = subprocess.run([sys.executable, "-m", "reactc", "check", str(GOOD)], stdout=full,
                              stderr=subprocess.PIPE, text=True)
    assert (done.returncode, done.stderr) == (2, "reactc: error: cannot write to stdout: No space left on device\n")
