"""Typed expressions printed as Python over `arith.runtime()`: the text the interpreter
evaluates each period and the partition checker evaluates per enumerated reading. The
operators and built-ins print through the one table (`builtins`)."""

from __future__ import annotations

import math
from typing import Callable

from .. import ast as A
from .arith import operand_kind
from .builtins import FUNCTIONS, OPERATORS, unary_name


class PyExpr:
    """`kind(e)` is an expression's type kind (bool, int, real); `name(x)` the Python text
    of a Name or Field; `previous(n)` that of receptor n's previous reading."""

    def __init__(self, kind: Callable[[A.Expr], str], name: Callable[[A.Expr], str],
                 previous: Callable[[str], str], single: bool = False,
                 constant: Callable[[A.Expr], object] | None = None):
        self.kind, self.name, self.previous = kind, name, previous
        # single (--real float): every real result rounded to an IEEE single with f32(), as
        # the C computes it in float; `constant(e)` is e's folded value, or None, so that a
        # comparison with a constant compares with its exact value, as the C's cut does.
        self.single, self.constant = single, constant or (lambda e: None)

    def rounded(self, s: str) -> str:
        return f"f32({s})" if self.single else s

    def real(self, e: A.Expr) -> str:
        s = self.expr(e)
        if self.kind(e) != "int":
            return s
        return f"f32i({s})" if self.single else f"float({s})"

    def as_kind(self, e: A.Expr, kind: str) -> str:
        return self.real(e) if kind == "real" else self.expr(e)

    def expr(self, e: A.Expr) -> str:
        if isinstance(e, (A.Number, A.BoolLit)):
            if self.single and self.kind(e) == "real":
                return self.rounded(repr(float(e.value)))
            return repr(e.value)
        if isinstance(e, (A.Name, A.Field)):
            if self.single and isinstance(e, A.Name) and self.kind(e) == "real" and self.constant(e) is not None:
                return self.rounded(self.name(e))  # a real const: the C's literal is its nearest single
            return self.name(e)
        if isinstance(e, A.Unary):
            op = OPERATORS[unary_name(e.op)]
            k = "bool" if e.op == "not" else self.kind(e)
            return op.py[k]([self.expr(e.operand)])
        if isinstance(e, A.IfExpr):
            k = self.kind(e)
            return OPERATORS["if"].py[k]([self.expr(e.cond), self.as_kind(e.then, k), self.as_kind(e.other, k)])
        if isinstance(e, A.Binary):
            return self._binary(e)
        if isinstance(e, A.Call):
            return self._call(e)
        raise AssertionError(f"no Python for {type(e).__name__}")

    def _binary(self, e: A.Binary) -> str:
        op = OPERATORS[e.op]
        if op.operands == "bool":
            return op.py["bool"]([self.expr(e.left), self.expr(e.right)])
        k = operand_kind(self.kind(e.left), self.kind(e.right))
        a, b = self.as_kind(e.left, k), self.as_kind(e.right, k)
        if self.single and k == "real" and e.op in ("<", "<=", ">", ">="):
            a, b = self._exact_side(e, a, b)
        text = op.py[k]([a, b])
        return self.rounded(text) if op.rounds and k == "real" else text

    def _exact_side(self, e: A.Binary, a: str, b: str) -> tuple[str, str]:
        """A single compared with a constant: the constant's exact (double) value, which the
        C's cut at a single stands for (cexpr.CExpr._single_cut)."""
        left, right = self.constant(e.left), self.constant(e.right)
        if right is not None and left is None and math.isfinite(float(right)):
            return a, repr(float(right))
        if left is not None and right is None and math.isfinite(float(left)):
            return repr(float(left)), b
        return a, b

    def _call(self, e: A.Call) -> str:
        fn = FUNCTIONS[e.func]
        if fn.takes == "bool receptor":
            n = e.args[0].name  # type: ignore[attr-defined]
            return fn.py("bool", [self.name(e.args[0]), self.previous(n)])
        k = self.kind(e)
        args = [self.expr(a) for a in e.args] if fn.takes == "bool" else [self.as_kind(a, k) for a in e.args]
        text = fn.py(k, args)
        return self.rounded(text) if fn.rounds else text
