"""Inputs that once crashed the front end: each now gets a located diagnostic and exit 1
(or, where the spec is valid, exit 0), never an internal error."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from reactc.cli import main

HEAD = "controller t\nperiod 10 ms\neffector m\n"
TASK = "task go { main reaction r { step { m += 1 } } }\n"


def partition_spec(pred: str) -> str:
    return (HEAD + "receptor A : bool\nreceptor B : bool\nreceptor d : real\n"
            "virtual v = bits(A, B)\n"
            "task go {\n  partition {\n"
            f"    P: {pred} -> halt ok\n    Q: otherwise -> continue\n  }}\n"
            "  main reaction r { step { m += 1 } }\n}\n")


CASES = {
    "bits_virtual_vs_1e400": (partition_spec("v == 1e400"), 1, r":10:13: error: this number is too large for a real"),
    "huge_real_times_dt": (partition_spec("d < dt * 1e400"), 1, r":10:17: error: this number is too large"),
    "400_digit_period": (f"controller t\nperiod {'9' * 400} ms\neffector m\n" + TASK, 1,
                         r":2:8: error: this integer is outside the 64-bit range of int"),
    "5000_digit_int": (HEAD + f"const k = {'7' * 5000}\n" + TASK, 1,
                       r":4:11: error: this integer is outside the 64-bit range of int"),
    "dt_in_predicate": (partition_spec("d < dt"), 0, r"^$"),
    "bits_virtual_vs_dt": (partition_spec("v == dt"), 0, r":10:5: warning: subspace P can never hold"),
}


@pytest.mark.parametrize("name", CASES)
def test_once_crashing_input_is_diagnosed(name: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    text, code, expected = CASES[name]
    spec = tmp_path / f"{name}.react"
    spec.write_text(text)
    assert main(["check", "-q", str(spec)]) == code
    err = capsys.readouterr().err
    assert "internal error" not in err and "Traceback" not in err, err
    assert re.search(expected, err, re.M), err


def test_an_endless_file_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "/dev/zero"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("reactc: error: cannot read /dev/zero") and "64 MiB" in err, err


# Found by the mutation campaign (tests/fuzz/campaign.py, seed 0, mutant 6580): a built-in
# called with the wrong number of arguments in a constant expression (const, param
# default, period) reached the constant evaluator before any arity check. The arity of
# each built-in is now one table (expr/arith.py) that both consult.
ARITY = ["const a = abs()", "const a = min()", "const a = clamp(1)", "const a = sqrt()",
         "const a = atan2(1)", "const a = floor(1, 2)", "param a = abs()"]


@pytest.mark.parametrize("decl", ARITY)
def test_constant_call_of_wrong_arity_is_diagnosed(decl: str, tmp_path: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "arity.react"
    spec.write_text(HEAD + decl + "\n" + TASK)
    code = main(["check", "-q", str(spec)])
    err = capsys.readouterr().err
    assert code == 1 and "internal error" not in err and re.search(r":4:\d+: error: ", err), err
