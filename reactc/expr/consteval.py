"""Compile-time evaluation of constant expressions, by the rules of `arith`."""

from __future__ import annotations

import math
from typing import Callable

from .. import ast as A
from . import arith
from .arith import Fault, Value, is_int


class NotConstant(Exception):
    """The expression names something not known at compile time."""


class ConstError(Exception):
    """Evaluating the expression fails: the message says why, the node where."""

    def __init__(self, node: A.Node, message: str):
        super().__init__(message)
        self.node, self.message = node, message


def evaluate(e: A.Expr, lookup: Callable[[str], Value]) -> Value:
    """The value of e; names resolve through lookup, which raises NotConstant if unknown.
    An int result outside the int64 range, or an int division by zero, is a ConstError."""
    if isinstance(e, A.Number):
        problem = literal_problem(e.value)
        if problem:
            raise ConstError(e, problem)
        return e.value
    if isinstance(e, A.BoolLit):
        return e.value
    if isinstance(e, A.Name):
        return lookup(e.name)
    if isinstance(e, A.Unary):
        v = evaluate(e.operand, lookup)
        if e.op == "not":
            return not v
        return _faulting(e, arith.int_neg, v) if is_int(v) else -v
    if isinstance(e, A.IfExpr):
        c = evaluate(e.cond, lookup)
        a, b = evaluate(e.then, lookup), evaluate(e.other, lookup)
        if is_int(a) != is_int(b):
            a, b = float(a), float(b)
        return a if c else b
    if isinstance(e, A.Binary):
        return _binary(e, evaluate(e.left, lookup), evaluate(e.right, lookup))
    if isinstance(e, A.Call):
        return _call(e, [evaluate(a, lookup) for a in e.args])
    raise NotConstant()


def literal_problem(v: Value) -> str | None:
    """Why a number literal cannot be a value of the language, or None."""
    if is_int(v) and not arith.in_range(v):  # type: ignore[arg-type]
        return ("this integer is outside the 64-bit range of int "
                f"[{arith.INT_MIN} .. {arith.INT_MAX}]")
    if isinstance(v, float) and math.isinf(v):
        return "this number is too large for a real (a double reaches about 1.8e308)"
    return None


def _faulting(node: A.Node, f, *args):
    try:
        return f(*args)
    except Fault as err:
        raise ConstError(node, err.reason) from None


def _binary(e: A.Binary, a: Value, b: Value) -> Value:
    op = e.op
    if op == "and":
        return bool(a) and bool(b)
    if op == "or":
        return bool(a) or bool(b)
    kind = arith.operand_kind(_kind(a), _kind(b))
    if kind == "real":
        a, b = float(a), float(b)
    if op in ("==", "!=", "<", "<=", ">", ">="):
        return {"==": a == b, "!=": a != b, "<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b}[op]
    if kind == "int":
        node = e.right if op in "/%" and b == 0 else e
        return _faulting(node, {"+": arith.int_add, "-": arith.int_sub, "*": arith.int_mul,
                                "/": arith.int_div, "%": arith.int_mod}[op], a, b)
    if op == "/":
        return arith.real_div(a, b)  # type: ignore[arg-type]
    if op == "%":
        return arith.real_mod(a, b)  # type: ignore[arg-type]
    return {"+": a + b, "-": a - b, "*": a * b}[op]  # type: ignore[operator]


def _kind(v: Value) -> str:
    return "bool" if isinstance(v, bool) else ("int" if isinstance(v, int) else "real")


def _call(e: A.Call, args: list[Value]) -> Value:
    f = e.func
    problem = arith.arity_problem(f, len(args)) if f in arith.ARITY else None
    if problem:
        raise ConstError(e, problem)
    if f in ("rise", "fall"):
        raise NotConstant()
    if f == "bits":
        return arith.bits(*(bool(a) for a in args))
    ints = all(is_int(a) for a in args)
    xs = args if ints else [float(a) for a in args]
    if f == "abs":
        return _faulting(e, arith.int_abs, xs[0]) if ints else arith.fabs(xs[0])  # type: ignore[arg-type]
    if f in ("min", "max"):
        fn = arith.c_min if f == "min" else arith.c_max
        out = xs[0]
        for a in xs[1:]:
            out = fn(out, a)
        return out
    if f == "clamp":
        return arith.c_min(arith.c_max(xs[0], xs[1]), xs[2])
    reals = [float(a) for a in args]
    return {"atan2": arith.atan2, "sqrt": arith.sqrt, "sin": arith.sin, "cos": arith.cos,
            "tan": arith.tan, "floor": arith.floor, "ceil": arith.ceil}[f](*reals)
