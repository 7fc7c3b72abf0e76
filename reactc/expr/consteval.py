"""Compile-time evaluation of constant expressions, by the rules of `arith`, through the
one table of built-ins and operators (`builtins`)."""

from __future__ import annotations

import math
from typing import Callable

from .. import ast as A
from . import arith
from .arith import Fault, Value, is_int
from .builtins import FUNCTIONS, OPERATORS, unary_name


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
        op = OPERATORS[unary_name(e.op)]
        return _faulting(e, _by_kind(op.value, "bool" if e.op == "not" else _kind(v)), v)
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


def _by_kind(entries, kind: str):
    """The entry for kind; an ill-typed constant (the type pass reports it) takes Python's
    meaning of the operator, as a real."""
    return entries.get(kind) or entries.get("real") or entries["bool"]


def _binary(e: A.Binary, a: Value, b: Value) -> Value:
    op = OPERATORS[e.op]
    if op.operands == "bool":
        return op.value["bool"](a, b)
    kind = arith.operand_kind(_kind(a), _kind(b))
    if kind == "real":
        a, b = float(a), float(b)
    node = e.right if kind == "int" and e.op in "/%" and b == 0 else e
    return _faulting(node, _by_kind(op.value, kind), a, b)


def _kind(v: Value) -> str:
    return "bool" if isinstance(v, bool) else ("int" if isinstance(v, int) else "real")


def _call(e: A.Call, args: list[Value]) -> Value:
    fn = FUNCTIONS.get(e.func)
    if fn is None:  # the names pass reports it
        raise NotConstant()
    problem = fn.arity_problem(len(args))
    if problem:
        raise ConstError(e, problem)
    if fn.value is None:
        raise NotConstant()
    kind = fn.kind([_kind(a) for a in args])
    if fn.takes == "number" and kind == "real":
        args = [float(a) for a in args]
    return _faulting(e, fn.value, kind, *args)
