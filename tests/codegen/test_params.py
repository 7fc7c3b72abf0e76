"""--set of a param honours its kind and declared range, in the binary and the interpreter alike."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from reactc.cli import main

# The module's fixtures build and run once: under xdist the module stays on one worker.
pytestmark = pytest.mark.xdist_group("test_params")

SPEC = """controller pr
period 10 ms
param gain : real [0 .. 2] = 1
param n : int [1 .. 5] = 2
param enabled = true
effector e
task t { main reaction m { steps n { e += if enabled then gain else 0 } } }
"""


@pytest.fixture(scope="module")
def setup(runtime_build: Path, tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, Path]:
    d = tmp_path_factory.mktemp("params")
    spec, inp = d / "pr.react", d / "in.csv"
    spec.write_text(SPEC)
    inp.write_text("t\n0\n1\n2\n3\n4\n")
    assert main(["build", str(spec), "-o", str(d / "b"), "-q"]) == 0  # errors: in the setup's captured output
    return spec, inp, d / "b" / "pr"


@pytest.mark.parametrize("setting, code, last_e", [
    ("gain=1.5", 0, "3"), ("n=5", 0, "5"), ("enabled=false", 0, "0"),
    ("gain=3", 2, None), ("gain=-0.1", 2, None), ("n=6", 2, None), ("n=0", 2, None),
    ("n=2.5", 2, None), ("enabled=2", 2, None),
])
def test_set_param(setup, tmp_path: Path, setting: str, code: int, last_e: str | None, reactc) -> None:
    spec, inp, binary = setup
    c_trace, i_trace = tmp_path / "c.csv", tmp_path / "i.csv"
    c = subprocess.run([str(binary), "--backend", "replay", "--input", str(inp), "--trace", str(c_trace),
                        "--set", setting], capture_output=True, text=True)
    i = reactc("interp", str(spec), "--input", str(inp), "--trace", str(i_trace), "--set", setting)
    assert (c.returncode, i.returncode) == (code, code), c.stderr + i.stderr
    if code == 0:
        assert c_trace.read_bytes() == i_trace.read_bytes()
        assert c_trace.read_text().splitlines()[-1].split(",")[-1] == last_e
    else:
        assert setting.split("=")[0] in c.stderr and "error" in i.stderr
