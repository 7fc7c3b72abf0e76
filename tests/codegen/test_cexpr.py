"""cexpr.CExpr on its own: each kind of expression printed as C, with the language's int
faults made explicit only where they can happen (a checked rc_ helper, recorded), constants
folded where the checker folded them, ints widened to the real type, and under --real
float the single that keeps a comparison with a constant exact. The golden files and the
differential tests check the same C end to end; these say which rule printed what."""

from __future__ import annotations

import re
import struct
from pathlib import Path

import pytest

from reactc.cexpr import CExpr, const_macro
from reactc.cnames import Places
from reactc.driver import front_end
from reactc.expr.literals import single_cut

SPEC = """controller c
period 10 ms
const K = 3
effector out
receptor i : int [0 .. 100]
receptor j : int [-5 .. 5]
receptor x : real [0 .. 1]
receptor b : bool
{virtuals}
task t until time > 1 {{ main reaction r {{ repeat {{ out = 0 }} }} }}
"""

# virtual = expression: its C in double, and the helpers it calls
DOUBLE = {
    "i + j": ("rc_iadd(s, s->r.i, s->r.j)", {"rc_iadd"}),
    "1 + 2": ("(1 + 2)", set()),                      # constants: checked when folded
    "i * K": ("rc_imul(s, s->r.i, RC_K_K)", {"rc_imul"}),
    "i / 2": ("(s->r.i / 2)", set()),                 # a constant divisor other than 0 and -1
    "i / -1": ("rc_idiv(s, s->r.i, -1)", {"rc_idiv"}),  # INT_MIN / -1 overflows
    "i / j": ("rc_idiv(s, s->r.i, s->r.j)", {"rc_idiv"}),
    "-j": ("rc_ineg(s, s->r.j)", {"rc_ineg"}),
    "-K": ("(-RC_K_K)", set()),
    "abs(-3)": ("3", set()),
    "abs(j)": ("rc_iabs(s, s->r.j)", {"rc_iabs"}),
    "x + i": ("(s->r.x + (double)s->r.i)", set()),    # the int widened to the real type
    "x * 2": ("(s->r.x * 2.0)", set()),               # an int literal printed as a real one
    "x == x": ("(!isnan(s->r.x))", set()),            # compilers refuse the tautology
    "i < i": ("((void)s->r.i, false)", set()),
    "time + dt": ("(rc_now(s) + RC_DT)", {"rc_now"}),
    "rise(b)": ("(s->r.b && !s->prev.b)", set()),
    "if b then i else x": ("(s->r.b ? (double)s->r.i : s->r.x)", set()),
    "x <= 0.1": ("(s->r.x <= 0.1)", set()),
}

# the same under --real float, where it differs
FLOAT = {
    "x + i": "(s->r.x + (float)s->r.i)",
    "x * 2": "(s->r.x * 2.0f)",
    "if b then i else x": "(s->r.b ? (float)s->r.i : s->r.x)",
    "x < 0.1": "(s->r.x < 0.1f)",              # 0.1f is above 0.1: no single lies between
    "x <= 0.1": "(s->r.x <= 0.099999994f)",    # the single below 0.1, so that 0.1f is out
    "0.1 >= x": "(0.099999994f >= s->r.x)",    # the constant on the left: the mirrored cut
}


def printed(tmp_path: Path, exprs: list[str], real: str) -> dict[str, tuple[str, set[str]]]:
    """Each expression as a virtual of one spec, printed by CExpr: its C and its helpers."""
    virtuals = "\n".join(f"virtual v{k} = {e}" for k, e in enumerate(exprs))
    path = tmp_path / "c.react"
    path.write_text(SPEC.format(virtuals=virtuals))
    fe = front_end(str(path), real)
    assert fe.model is not None, [d.message for d in fe.diags.items]
    out = {}
    for e, v in zip(exprs, fe.model.spec.virtuals):
        helpers: set[str] = set()
        out[e] = (CExpr(fe.model, Places(fe.model), {}, helpers, real).expr(v.expr), helpers)
    return out


def test_each_rule_prints_its_c_in_double(tmp_path: Path) -> None:
    got = printed(tmp_path, list(DOUBLE), "double")
    assert got == {e: (c, h) for e, (c, h) in DOUBLE.items()}


def test_under_real_float_the_casts_literals_and_cuts_are_single(tmp_path: Path) -> None:
    got = printed(tmp_path, list(FLOAT), "float")
    assert {e: c for e, (c, _) in got.items()} == FLOAT


@pytest.mark.parametrize("real", ["double", "float"])
def test_the_helpers_recorded_are_the_helpers_called(tmp_path: Path, real: str) -> None:
    for e, (c, helpers) in printed(tmp_path, sorted(set(DOUBLE) | set(FLOAT)), real).items():
        assert set(re.findall(r"\b(rc_\w+)\(", c)) == helpers, e


def test_the_single_cuts_are_exact_on_the_real_line() -> None:
    """The cut printed for `x <= 0.1` holds of a single x exactly when x <= 0.1 does."""
    def single(v: float) -> float:
        return struct.unpack("f", struct.pack("f", v))[0]

    below, above = single(0.1) - 2 ** -27, single(0.1)  # the two singles around 0.1
    assert single(below) == below and below < 0.1 < above
    assert single_cut("<=", 0.1) == below and single_cut("<", 0.1) == above


def test_a_const_is_its_macro() -> None:
    assert const_macro("K") == "RC_K_K"
