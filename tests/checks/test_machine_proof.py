"""The partition proof is about the machine's arithmetic (docs/language.md, "Machine
arithmetic"): what the solver's encoding assumes is checked against the interpreter's
arithmetic, ints that meet reals convert as C converts them, the z3 queries stay in a
context of their own, and an undecided query is a located error that names it."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from reactc.cli import main
from reactc.driver import front_end
from reactc.expr import builtins

ROOT = Path(__file__).resolve().parents[2]


def spec(tmp_path: Path, decls: str, rules: list[str], name: str = "m") -> Path:
    p = tmp_path / f"{name}.react"
    body = "\n".join(f"    {r}" for r in rules)
    p.write_text(f"controller {name}\nperiod 2 ms\neffector m\n{decls}\ntask t {{\n  partition {{\n{body}\n  }}\n"
                 "  main reaction R { step { m = 1 } }\n  reaction C { step { m = 2 } }\n}\n")
    return p


def test_a_square_that_no_single_has_leaves_no_gap(tmp_path: Path) -> None:
    """a * a == 2 holds for no single (the singles either side of sqrt(2) square to
    1.9999999 and 2.0000002): z3 proves it, as no sampled reading could. (In double it is
    true too, but the proof takes z3 half a minute: a 53-bit multiplier.)"""
    rules = ["LOW: a * a < 2 -> continue", "HIGH: a * a > 2 -> C"]
    fe = front_end(str(spec(tmp_path, "receptor a : real", rules)), "float")
    assert not fe.diags.items, [d.message for d in fe.diags.items]
    assert fe.proof.tasks["t"].method == "solver"
    fe = front_end(str(spec(tmp_path, "receptor a : real", [r.replace("2", "4") for r in rules])), "float")
    assert fe.proof.tasks["t"].gap is not None and fe.proof.tasks["t"].gap.values == {"a": 2.0}


def test_an_encoding_that_disagrees_with_the_machine_is_a_bug_in_reactc(tmp_path: Path, monkeypatch,
                                                                        capsys: pytest.CaptureFixture[str]) -> None:
    """A z3 model that the interpreter's arithmetic does not put where z3 says is never
    printed as a witness: reactc says it has a bug."""
    path = spec(tmp_path, "receptor a : real", ["LOW: a * a < 2 -> continue", "HIGH: a * a > 2 -> C"])
    monkeypatch.setenv("REACTC_SOLVER_RLIMIT", "5000000")  # enough for a + a
    monkeypatch.setitem(builtins.OPERATORS["*"].smt, "real", builtins.OPERATORS["+"].smt["real"])  # a * a as a + a
    monkeypatch.delenv("REACTC_TRACEBACK", raising=False)
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("reactc: internal error: AssertionError: z3 found the reading"), err
    assert "a bug in reactc" in err and "witness" not in err


def test_an_int_meets_a_real_as_c_converts_it(tmp_path: Path) -> None:
    """(double)n rounds 2^53 + 1 to 2^53 (a tie, to even): an int64 param has that value,
    and there the real comparison and the int one part. A receptor's int is read as a
    double, so it never has it."""
    rules = ["P: n * 1.0 > 9007199254740992.0 -> continue", "N: n <= 9007199254740992 -> C"]
    fe = front_end(str(spec(tmp_path, "param n : int = 0\nreceptor x : bool", rules)))
    assert fe.proof.tasks["t"].gap is not None
    assert fe.proof.tasks["t"].gap.text == "n = 9007199254740993"
    fe = front_end(str(spec(tmp_path, "receptor n : int", rules)))
    assert not fe.diags.items, [d.message for d in fe.diags.items]


@pytest.mark.parametrize("real", ["double", "float"])
def test_the_proof_stays_in_its_own_z3_context(tmp_path: Path, real: str) -> None:
    """z3py's floating-point helpers build terms in z3's main context unless told
    otherwise: the proof parses SMT-LIB text in a context of its own, and never makes one."""
    path = spec(tmp_path, "receptor a : real\nreceptor b : real", ["P: a - b > 1 -> continue", "N: not (a - b > 1) -> C"])
    probe = textwrap.dedent(f"""
        import z3, z3.z3 as inner
        from reactc.driver import front_end
        fe = front_end({str(path)!r}, {real!r})
        assert fe.model is not None and fe.proof.tasks["t"].method == "solver"
        assert inner._main_ctx is None, "the proof used z3's main context"
        print("ok")
    """)
    done = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr


def test_an_undecided_query_is_located_and_named(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.setenv("REACTC_SOLVER_RLIMIT", "100")
    fe = front_end(str(spec(tmp_path, "receptor a : real", ["LOW: a * a < 2 -> continue", "HIGH: a * a > 2 -> C"])))
    (err,) = fe.diags.errors
    assert err.span.line == 6 and "within its resource limit" in err.message
    assert "the query was whether two subspaces overlap" in err.message
