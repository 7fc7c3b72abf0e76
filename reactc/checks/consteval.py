"""Compile-time evaluation of constant expressions, with C's arithmetic on ints."""

from __future__ import annotations

import math
from typing import Callable

from .. import ast as A

Value = int | float | bool


class NotConstant(Exception):
    """The expression names something not known at compile time."""


class ConstError(Exception):
    """Evaluating the expression fails: the message says why, the span where."""

    def __init__(self, node: A.Node, message: str):
        self.node, self.message = node, message


def c_div(a: int, b: int) -> int:
    """C99 integer division: truncates toward zero."""
    q = abs(a) // abs(b)
    return q if (a >= 0) == (b >= 0) else -q


def c_mod(a: int, b: int) -> int:
    return a - b * c_div(a, b)


def _is_int(v: Value) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def evaluate(e: A.Expr, lookup: Callable[[str], Value]) -> Value:
    """The value of e; names resolve through lookup, which raises NotConstant if unknown."""
    if isinstance(e, A.Number):
        return e.value
    if isinstance(e, A.BoolLit):
        return e.value
    if isinstance(e, A.Name):
        return lookup(e.name)
    if isinstance(e, A.Unary):
        v = evaluate(e.operand, lookup)
        return (not v) if e.op == "not" else -v
    if isinstance(e, A.IfExpr):
        c = evaluate(e.cond, lookup)
        a, b = evaluate(e.then, lookup), evaluate(e.other, lookup)
        if _is_int(a) != _is_int(b):
            a, b = float(a), float(b)
        return a if c else b
    if isinstance(e, A.Binary):
        return _binary(e, evaluate(e.left, lookup), evaluate(e.right, lookup))
    if isinstance(e, A.Call):
        return _call(e, [evaluate(a, lookup) for a in e.args])
    raise NotConstant()


def _binary(e: A.Binary, a: Value, b: Value) -> Value:
    op = e.op
    if op == "and":
        return bool(a) and bool(b)
    if op == "or":
        return bool(a) or bool(b)
    ints = _is_int(a) and _is_int(b)
    if not ints and op in "+-*/%":
        a, b = float(a), float(b)
    if op == "+":
        return a + b
    if op == "-":
        return a - b
    if op == "*":
        return a * b
    if op in "/%":
        if b == 0:
            if ints:
                raise ConstError(e.right, "integer division by zero")
            return _float_div_zero(op, float(a), float(b))
        if ints:
            return c_div(a, b) if op == "/" else c_mod(a, b)  # type: ignore[arg-type]
        return a / b if op == "/" else math.fmod(a, b)
    x, y = (float(a), float(b)) if not ints and not isinstance(a, bool) else (a, b)
    return {"==": x == y, "!=": x != y, "<": x < y, "<=": x <= y, ">": x > y, ">=": x >= y}[op]


def _float_div_zero(op: str, a: float, b: float) -> float:
    if op == "%" or a == 0 or math.isnan(a):
        return math.nan
    neg = (a < 0) != (math.copysign(1.0, b) < 0)
    return -math.inf if neg else math.inf


def _call(e: A.Call, args: list[Value]) -> Value:
    f = e.func
    if f in ("rise", "fall"):
        raise NotConstant()
    if f == "bits":
        out = 0
        for a in args:
            out = (out << 1) | (1 if a else 0)
        return out
    if all(_is_int(a) for a in args) and f in ("abs", "min", "max", "clamp"):
        if f == "abs":
            return abs(args[0])
        if f == "clamp":
            return c_min(c_max(args[0], args[1]), args[2])
        fn = c_min if f == "min" else c_max
        out = args[0]
        for a in args[1:]:
            out = fn(out, a)
        return out
    xs = [float(a) for a in args]
    if f == "abs":
        return abs(xs[0])
    if f == "min" or f == "max":
        fn = c_min if f == "min" else c_max
        out = xs[0]
        for a in xs[1:]:
            out = fn(out, a)
        return out
    if f == "clamp":
        return c_min(c_max(xs[0], xs[1]), xs[2])
    try:
        if f == "atan2":
            return math.atan2(xs[0], xs[1])
        if f == "sqrt":
            return math.sqrt(xs[0]) if xs[0] >= 0 else math.nan
        return {"sin": math.sin, "cos": math.cos, "tan": math.tan, "floor": math.floor,
                "ceil": math.ceil}[f](xs[0]) * 1.0
    except (ValueError, OverflowError):
        return math.nan


def c_min(a, b):
    """min as the generated C computes it: (b < a) ? b : a."""
    return b if b < a else a


def c_max(a, b):
    return b if b > a else a
