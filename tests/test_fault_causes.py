"""A fault names its cause: the receptor and the value it read, the virtual out of its
range, the int overflow or division by zero, the steps count below 1, the effector that
would be infinite. The binary (stderr and --report) and the interpreter say the same."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from reactc.build import compile_to, make
from reactc.cnames import prefix_of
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
    compile_to(fe, tmp_path / "out")
    binary = make(tmp_path / "out", prefix_of(fe.model.spec.name))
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
