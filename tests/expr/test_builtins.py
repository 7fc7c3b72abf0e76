"""The one table of built-ins and operators (reactc/expr/builtins.py): every entry has every
part, and its parts agree. For each entry, kind and sample arguments (NaN, infinities, -0,
the int64 ends and the single's range included), the value function, the Python text (as
the interpreter evaluates it, rounded to a single under float) and the SMT-LIB encoding
(z3 simplifying the ground term, in binary64 and binary32) give the same value, bit for bit,
and fault at the same arguments."""

from __future__ import annotations

import itertools
import math
import struct

import pytest

from reactc.expr import arith
from reactc.expr.arith import Fault
from reactc.expr.builtins import FUNCTIONS, OPERATORS, VALUES, CText, Smt, Sort
from reactc.expr.literals import int_to_float32, to_float32

z3 = pytest.importorskip("z3")

REALS = [0.0, -0.0, 1.0, -1.5, 0.1, 2.5, -2.5, 3.0, 1e300, -1e300, 3.4028234663852886e38, 1e-310,
         math.inf, -math.inf, math.nan]
INTS = [0, 1, -1, 7, -7, 2, 3, arith.INT_MAX, arith.INT_MIN, 2**53 + 1]
BOOLS = [False, True]


def test_every_function_has_every_part() -> None:
    for name, f in FUNCTIONS.items():
        assert f.name == name and f.doc is not None
        lo, hi = f.arity
        assert 1 <= lo <= hi, name
        assert f.takes in ("number", "bool", "bool receptor"), name
        assert callable(f.kind) and callable(f.py) and callable(f.c), name
        assert f.value is not None or f.takes == "bool receptor", f"{name} has no value function"
        assert (f.smt is None) != (f.refusal is None), f"{name}: an SMT encoding or a refusal, one of them"
        if f.refusal is not None:
            assert f"{name}()" in f.refusal, f.refusal


def test_every_operator_has_every_part_for_every_kind_it_takes() -> None:
    for name, op in OPERATORS.items():
        kinds = set(op.value)
        assert kinds, name
        assert set(op.py) == kinds and set(op.c) == kinds and set(op.smt) == kinds, name
        for k in kinds:
            assert callable(op.py[k]) and callable(op.c[k]), (name, k)
            assert callable(op.smt[k]) or isinstance(op.smt[k], str), (name, k)


def test_the_names_exist_once() -> None:
    """The checker's name lists are the table's (names, the language server, the editors)."""
    from reactc.checks import model

    assert model.BUILTIN_FUNCS == set(FUNCTIONS)
    assert set(model.BUILTIN_VALUES) == set(VALUES)


# ---- agreement ----------------------------------------------------------------------------

def _same(a, b) -> bool:
    if isinstance(a, float) and isinstance(b, float):
        if math.isnan(a) or math.isnan(b):
            return math.isnan(a) and math.isnan(b)
        return a == b and math.copysign(1, a) == math.copysign(1, b)
    return a == b and type(a) is type(b)


class Machine:
    """One arithmetic: the table's parts evaluated in double or single."""

    def __init__(self, real: str):
        self.real, self.sort, self.single = real, Sort(real), real == "float"
        self.ctx = z3.Context()
        self.ns = {**arith.runtime(), "f32": to_float32, "f32i": int_to_float32}

    def arg(self, v, kind: str):
        if kind == "real" and self.single:
            return to_float32(float(v))
        return float(v) if kind == "real" else v

    def py_literal(self, v, kind: str) -> str:
        if kind == "real":
            return f"float({repr(float(v))!r})" if not math.isfinite(v) else repr(float(v))
        return repr(v)

    def smt_literal(self, v, kind: str) -> str:
        if kind == "bool":
            return "true" if v else "false"
        if kind == "int":
            return f"#x{v & (2**64 - 1):016x}"
        return self.sort.literal(v)

    def holds(self, formula: str) -> bool:
        """Whether a ground SMT-LIB formula is true (z3 decides it in this test's context)."""
        s = z3.Solver(ctx=self.ctx)
        s.add(z3.parse_smt2_string(f"(assert {formula})", ctx=self.ctx))
        return s.check() == z3.sat

    def smt_agrees(self, smt: Smt, kind: str, want) -> bool:
        """The term is exactly `want` (SMT-LIB `=` tells -0 from +0; a NaN is any NaN)."""
        if kind == "real" and math.isnan(want):
            return self.holds(f"(fp.isNaN {smt.term})")
        return not self.holds(f"(not (= {smt.term} {self.smt_literal(want, kind)}))")

    def expected(self, value, kind: str, args: list, rounds: bool):
        """The value function's result, as the C computes it in this arithmetic."""
        try:
            v = value(*args)
        except Fault:
            return Fault
        if kind == "real" and self.single and rounds:
            v = to_float32(v)
        return v


def _check(m: Machine, kind: str, arg_kinds: list[str], value, py, smt, rounds: bool, args) -> None:
    vals = [m.arg(a, k) for a, k in zip(args, arg_kinds)]
    want = m.expected(value, kind, vals, rounds)
    text = py([m.py_literal(v, k) for v, k in zip(vals, arg_kinds)])
    if rounds and kind == "real" and m.single:
        text = f"f32({text})"
    try:
        got = eval(text, dict(m.ns))  # noqa: S307 - the table's own text
    except Fault:
        got = Fault
    assert (want is Fault and got is Fault) or _same(want, got), (text, want, got)
    if smt is None or isinstance(smt, str):
        return
    term = smt([Smt(m.smt_literal(v, k)) for v, k in zip(vals, arg_kinds)], m.sort)
    assert m.holds(term.fault or "false") == (want is Fault), (term, want)
    if want is not Fault:
        assert m.smt_agrees(term, kind, want), (term.term, want)


def _samples(kind: str, n: int) -> list[tuple]:
    pool = {"real": REALS, "int": INTS, "bool": BOOLS}[kind]
    if n == 1:
        return [(x,) for x in pool]
    if n == 2:
        return list(itertools.product(pool, repeat=2))
    return list(itertools.product(pool[:7], repeat=n))


@pytest.mark.parametrize("real", ["double", "float"])
@pytest.mark.parametrize("name", sorted(OPERATORS))
def test_an_operator_means_one_thing_in_every_form(name: str, real: str) -> None:
    m, op = Machine(real), OPERATORS[name]
    for kind in op.value:
        result = op.kind(kind)
        if name == "if":
            arg_kinds = ["bool", kind, kind]
        else:
            arg_kinds = [kind] * op.arity
        for args in _samples(kind, op.arity) if name != "if" else [
                (c, a, b) for c in BOOLS for a, b in _samples(kind, 2)[:40]]:
            _check(m, result, arg_kinds, op.value[kind], op.py[kind], op.smt[kind], op.rounds, args)


@pytest.mark.parametrize("real", ["double", "float"])
@pytest.mark.parametrize("name", sorted(n for n, f in FUNCTIONS.items() if f.takes == "number"))
def test_a_function_means_one_thing_in_every_form(name: str, real: str) -> None:
    m, f = Machine(real), FUNCTIONS[name]
    n = f.arity[0]
    for kind in ("int", "real"):
        result = f.kind([kind] * n)
        for args in _samples(kind, n):
            args = tuple(float(a) for a in args) if result == "real" else args
            _check(m, result, [result] * n, lambda *xs: f.value(result, *xs), lambda a: f.py(result, a),
                   None if f.smt is None else (lambda a, s: f.smt(result, a, s)), f.rounds, args)


@pytest.mark.parametrize("real", ["double", "float"])
def test_bits_and_edges_mean_one_thing_in_every_form(real: str) -> None:
    m = Machine(real)
    for n in (1, 3):
        for flags in itertools.product(BOOLS, repeat=n):
            _check(m, "int", ["bool"] * n, lambda *xs: FUNCTIONS["bits"].value("int", *xs),
                   lambda a: FUNCTIONS["bits"].py("int", a), lambda a, s: FUNCTIONS["bits"].smt("int", a, s),
                   False, flags)
    for name in ("rise", "fall"):
        f = FUNCTIONS[name]
        for now, before in itertools.product(BOOLS, repeat=2):
            want = (now and not before) if name == "rise" else (before and not now)
            _check(m, "bool", ["bool", "bool"], lambda *_: want, lambda a: f.py("bool", a),
                   lambda a, s: f.smt("bool", a, s), False, (now, before))


def test_the_c_texts_take_the_real_types_math_names() -> None:
    calls: list[str] = []

    def call(helper: str, *args: str) -> str:
        calls.append(helper)
        return f"{helper}({', '.join(args)})"

    assert FUNCTIONS["sqrt"].c("real", ["x"], CText(call, "f")) == "sqrtf(x)"
    assert FUNCTIONS["abs"].c("real", ["x"], CText(call, "")) == "fabs(x)"
    assert FUNCTIONS["min"].c("real", ["a", "b", "c"], CText(call, "")) == "rc_fmin(rc_fmin(a, b), c)"
    assert OPERATORS["%"].c["real"](["(a)", "b"], CText(call, "f")) == "fmodf(a, b)"
    assert OPERATORS["+"].c["int"](["a", "b"], CText(call, "", checked=True)) == "rc_iadd(s, a, b)"
    assert OPERATORS["+"].c["int"](["a", "b"], CText(call, "", checked=False)) == "(a + b)"
    assert calls == ["rc_fmin", "rc_fmin", "rc_iadd"]


def test_the_sort_literals_are_the_ieee_bits() -> None:
    assert Sort("double").literal(1.0) == "((_ to_fp 11 53) #x3ff0000000000000)"
    assert Sort("float").literal(1.0) == "((_ to_fp 8 24) #x3f800000)"
    assert Sort("float").value(struct.unpack("<I", struct.pack("<f", 0.1))[0]) == to_float32(0.1)
