"""Every example spec checks clean, builds, and agrees with the interpreter on its replay input."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
REPLAYS = sorted((ROOT / "examples").glob("*/*.csv"))


@pytest.mark.parametrize("spec", sorted((ROOT / "examples").glob("*/*.react")), ids=lambda p: p.parent.name)
def test_example_checks_clean(spec: Path, reactc) -> None:
    done = reactc("check", str(spec), cwd=ROOT)
    assert done.returncode == 0, done.stderr
    assert done.stderr == "" and ": ok (" in done.stdout


@pytest.mark.parametrize("replay", REPLAYS, ids=lambda p: p.parent.name)
def test_example_binary_and_interpreter_agree(replay: Path, runtime_build: Path, tmp_path: Path, reactc) -> None:
    (spec,) = replay.parent.glob("*.react")
    out = tmp_path / "build"
    built = reactc("build", str(spec), "-o", str(out), cwd=ROOT)
    assert built.returncode == 0, built.stderr
    (binary,) = [p for p in out.iterdir() if p.is_file() and p.stat().st_mode & 0o111 and p.suffix == ""]
    c_trace, i_trace = tmp_path / "c.csv", tmp_path / "i.csv"
    ran = subprocess.run([str(binary), "--backend", "replay", "--input", str(replay), "--trace", str(c_trace)],
                         capture_output=True, text=True)
    interp = reactc("interp", str(spec), "--input", str(replay), "--trace", str(i_trace), cwd=ROOT)
    assert ran.returncode == interp.returncode
    assert ran.returncode in (0, 1), ran.stderr  # the example's input is meant to reach a halt
    assert c_trace.read_bytes() == i_trace.read_bytes()
    rows = c_trace.read_text().splitlines()
    assert rows[0].startswith("t,task,subspace,reaction,step,")
    assert len(rows) > 2


def test_interpreter_trace_is_whole_or_untouched(tmp_path: Path, reactc) -> None:
    """Like the binary: malformed input is exit 2 with file:line, and the old trace stays."""
    spec = ROOT / "examples" / "distance" / "distance.react"
    bad, trace = tmp_path / "bad.csv", tmp_path / "trace.csv"
    bad.write_text("t,range\n0,0.5\n0.01,abc\n")
    trace.write_text("an earlier trace\n")
    done = reactc("interp", str(spec), "--input", str(bad), "--trace", str(trace), cwd=ROOT)
    assert done.returncode == 2
    assert f"{bad}:3: column 'range': 'abc' is not a number" in done.stderr
    assert trace.read_text() == "an earlier trace\n"
