"""A fault names its cause: the receptor and the value it read, the virtual out of its
range, the int overflow or division by zero, the steps count below 1, the effector that
would be infinite. The binary (stderr and --report) and the interpreter say the same."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from reactc.compilation import Compilation
from reactc.driver import front_end

HEAD = "controller fc\nperiod 1 s\neffector e\nreceptor d : real [0 .. 4]\n"
CASES = {
    "reading": ("task t { main reaction r { steps 3 { e += d } } }\n", "0\n5\n",
                "receptor d read a value outside its declared domain real [0 .. 4] (it read 5)"),
    "nan_reading": ("task t { main reaction r { steps 3 { e += d } } }\n", "1\nnan\n",
                    "receptor d read a value outside its declared domain real [0 .. 4] (it read nan)"),
    "virtual": ("virtual g : real [0 .. 1] = d / 2\n"
                "task t { partition { lo: g < 0.5 -> continue\n hi: g >= 0.5 -> R }\n"
                "main reaction r { steps 3 { e += 1 } }\nreaction R { step { e -= 1 } } }\n", "1\n3\n",
                "virtual g is NaN or outside its declared range real [0 .. 1]"),
    "overflow": ("memory k : int = 9223372036854775807\n"
                 "task t { main reaction r { steps 3 { k = k + 1; e = 1 } } }\n", "0\n",
                 "an int result outside the 64-bit range"),
    "division": ("memory k : int = 0\ntask t { main reaction r { steps 3 { e = 10 / k } } }\n", "0\n",
                 "an int division or remainder by zero"),
    "steps": ("param n : int = 0\ntask t { main reaction r { steps n { e += 1 } } }\n", "0\n",
              "a steps count below 1"),
    "effector": ("task t { main reaction r { steps 3 { e = 1 / (d - 1) } } }\n", "0\n1\n",
                 "effector e would be infinite or NaN"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_the_fault_message_names_the_cause(case: str, tmp_path: Path, runtime_build: Path, reactc) -> None:
    body, rows, expected = CASES[case]
    spec = tmp_path / "fc.react"
    spec.write_text(HEAD + body)
    fe = front_end(str(spec))
    assert fe.model is not None, [d.message for d in fe.diags.items]
    binary = Compilation(fe).build(tmp_path / "out")
    inp = tmp_path / "in.csv"
    inp.write_text("t,d\n" + "".join(f"{i},{x}\n" for i, x in enumerate(rows.split())))
    report = tmp_path / "r.json"
    ran = subprocess.run([str(binary), "--backend", "replay", "--input", str(inp), "--report", str(report)],
                         capture_output=True, text=True)
    assert ran.returncode == 3, ran.stderr
    assert f"fc: fault: {expected}\n" in ran.stderr
    assert json.loads(report.read_text())["message"] == expected
    interp = reactc("interp", str(spec), "--input", str(inp))
    assert interp.returncode == 3
    assert interp.stderr == ran.stderr  # the same words, the same period count


# Runs of three or more bool receptors are read in a loop over a table; a run, an int
# between two runs, and the first fault reading in declaration order still names the cause.
MIXED = ("controller fc\nperiod 1 s\neffector e\n"
         "receptor a : bool\nreceptor b : bool\nreceptor c : bool\nreceptor n : int [0 .. 3]\n"
         "receptor x : bool\nreceptor y : bool\nreceptor z : bool\n"
         "virtual v = bits(a, b, c, x, y, z) + n\n"
         "task t { main reaction r { steps 9 { e = v } } }\n")
GOOD = "1,0,1,2,0,1,1"


@pytest.mark.parametrize("bad,expected", [
    ("1,2,1,2,0,7,1", "receptor b read a value outside its declared domain bool (it read 2)"),
    ("1,0,1,9,0,7,1", "receptor n read a value outside its declared domain int [0 .. 3] (it read 9)"),
    ("1,0,1,2,0,1,0.5", "receptor z read a value outside its declared domain bool (it read 0.5)"),
    ("nan,0,1,2,0,1,1", "receptor a read a value outside its declared domain bool (it read nan)"),
])
def test_bool_runs_read_in_a_loop_name_the_first_fault(bad: str, expected: str, tmp_path: Path,
                                                       runtime_build: Path, reactc) -> None:
    spec = tmp_path / "fc.react"
    spec.write_text(MIXED)
    fe = front_end(str(spec))
    assert fe.model is not None, [d.message for d in fe.diags.items]
    binary = Compilation(fe).build(tmp_path / "out")
    assert "rc_bool_reads[6]" in (tmp_path / "out" / "fc.c").read_text()  # both runs in the table
    inp = tmp_path / "in.csv"
    inp.write_text("t,a,b,c,n,x,y,z\n0," + GOOD + "\n1," + GOOD.replace("1,0,1,2", "0,1,1,3") + "\n2," + bad + "\n")
    trace = tmp_path / "t.csv"
    ran = subprocess.run([str(binary), "--backend", "replay", "--input", str(inp), "--trace", str(trace)],
                         capture_output=True, text=True)
    assert ran.returncode == 3, ran.stderr
    assert f"fc: fault: {expected}\n" in ran.stderr
    rows = [line.split(",") for line in trace.read_text().splitlines()]
    col = rows[0].index("v")
    assert [r[col] for r in rows[1:3]] == [str(0b101011 + 2), str(0b011011 + 3)]  # read right
    interp = reactc("interp", str(spec), "--input", str(inp))
    assert interp.returncode == 3 and interp.stderr == ran.stderr
