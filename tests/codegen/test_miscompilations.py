"""Specs that once compiled to C the strict compilers refused: each checks, compiles with
gcc and clang at the strict flags of tests/codegen/test_strict_c.py, and runs like the reference
interpreter on a replay input."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from reactc import interp
from reactc.build import runtime_build_dir
from reactc.cnames import prefix_of
from reactc.diagnostics import render_all
from reactc.driver import front_end
from reactc.emit import render, write_atomically
from reactc.lower import lower
from reactc.facts import strict_cflags

ROOT = Path(__file__).resolve().parent.parent.parent
STRICT = strict_cflags()

# A lone `a == b` in a chain classifier once printed `if ((a == b))`: clang's
# -Wparentheses-equality refuses it.
LONE_EQUALITY = """controller eq
period 1 ms
receptor a : int [0 .. 3]
receptor b : int [0 .. 3]
effector e
task t {
  partition {
    same: a == b -> continue
    differ: a != b -> nudge
  }
  main reaction r { steps 5 { e += 1 } }
  reaction nudge { step { e -= 1 } }
}
"""
LONE_EQUALITY_INPUT = "t,a,b\n0,1,1\n1,1,2\n2,3,3\n3,0,2\n4,2,2\n5,1,1\n"

# One subspace covering a real reading's whole domain reads no state: `s` was unused.
WHOLE_DOMAIN = """controller whole
period 1 ms
receptor x : real [0 .. 1]
effector e
task t {{
  partition {{
    all: x >= 0 and x <= 1 -> continue{otherwise}
  }}
  main reaction r {{ steps 3 {{ e += x }} }}
}}
"""
WHOLE_DOMAIN_INPUT = "t,x\n0,0.5\n1,1\n2,0\n3,0.25\n"

# The same for an `on` event and an `until`.
EVENT_AND_UNTIL = """controller ev
period 1 ms
memory k : int = 0
receptor b : int [0 .. 3]
effector e
on b == 2 { k += 1 }
task t until k == 2 {
  main reaction r { repeat { e += 1 } }
}
"""
EVENT_AND_UNTIL_INPUT = "t,b\n0,0\n1,2\n2,1\n3,2\n4,0\n5,0\n"

CASES = {
    "event_and_until_equality": (EVENT_AND_UNTIL, EVENT_AND_UNTIL_INPUT),
    "lone_equality": (LONE_EQUALITY, LONE_EQUALITY_INPUT),
    "whole_domain": (WHOLE_DOMAIN.format(otherwise=""), WHOLE_DOMAIN_INPUT),
    "whole_domain_beside_empty_otherwise": (
        WHOLE_DOMAIN.format(otherwise="\n    rest: otherwise -> halt error \"never\""), WHOLE_DOMAIN_INPUT),
}


@pytest.mark.parametrize("case", list(CASES))
def test_builds_strictly_and_runs(case: str, tmp_path: Path, runtime_build: Path) -> None:
    text, replay = CASES[case]
    spec = tmp_path / "spec.react"
    spec.write_text(text)
    fe = front_end(str(spec))
    assert fe.model is not None, render_all(fe.source, fe.diags)
    controller = lower(fe.model, str(spec), fe.source.text)
    out = tmp_path / "out"
    write_atomically(render(controller, str(runtime_build_dir())), out)
    prefix = prefix_of(fe.model.spec.name)
    for cc in [c for c in ("gcc", "clang") if shutil.which(c)]:
        done = subprocess.run([cc, *STRICT, f"-I{ROOT / 'runtime' / 'include'}", "-c", f"{prefix}.c", "main.c"],
                              cwd=out, capture_output=True, text=True)
        assert done.returncode == 0 and done.stderr == "", f"{cc}:\n{done.stderr}"
    done = subprocess.run(["make", "-s", "-C", str(out), prefix], capture_output=True, text=True)
    assert done.returncode == 0, done.stdout + done.stderr
    inp, trace = tmp_path / "in.csv", tmp_path / "trace.csv"
    inp.write_text(replay)
    ran = subprocess.run([str(out / prefix), "--backend", "replay", "--input", str(inp), "--trace", str(trace)],
                         capture_output=True, text=True, timeout=60)
    with open(tmp_path / "interp.csv", "w") as f:
        code = interp.run(controller, inp, f)
    assert (ran.returncode, trace.read_text()) == (code, (tmp_path / "interp.csv").read_text()), ran.stderr
