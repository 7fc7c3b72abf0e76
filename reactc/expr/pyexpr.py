"""Typed expressions printed as Python over `arith.runtime()`: the text the interpreter
evaluates each period and the partition checker evaluates per enumerated reading."""

from __future__ import annotations

import math
from typing import Callable

from .. import ast as A
from .arith import edge, operand_kind

_INT_OP = {"+": "i_add", "-": "i_sub", "*": "i_mul", "/": "i_div", "%": "i_mod"}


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
            if e.op == "not":
                return f"(not {self.expr(e.operand)})"
            if self.kind(e) == "int":
                return f"i_neg({self.expr(e.operand)})"
            return f"(-{self.expr(e.operand)})"
        if isinstance(e, A.IfExpr):
            k = self.kind(e)
            return f"({self.as_kind(e.then, k)} if {self.expr(e.cond)} else {self.as_kind(e.other, k)})"
        if isinstance(e, A.Binary):
            return self._binary(e)
        if isinstance(e, A.Call):
            return self._call(e)
        raise AssertionError(f"no Python for {type(e).__name__}")

    def _binary(self, e: A.Binary) -> str:
        op = e.op
        if op in ("and", "or"):
            return f"({self.expr(e.left)} {op} {self.expr(e.right)})"
        k = operand_kind(self.kind(e.left), self.kind(e.right))
        a, b = self.as_kind(e.left, k), self.as_kind(e.right, k)
        if op in ("==", "!=", "<", "<=", ">", ">="):
            if self.single and k == "real" and op not in ("==", "!="):
                a, b = self._exact_side(e, a, b)
            return f"({a} {op} {b})"
        if k == "int":
            return f"{_INT_OP[op]}({a}, {b})"
        if op == "/":
            return self.rounded(f"r_div({a}, {b})")
        if op == "%":
            return self.rounded(f"r_mod({a}, {b})")
        return self.rounded(f"({a} {op} {b})")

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
        f, args = e.func, e.args
        if f == "bits":
            n = len(args)
            parts = [f"({self.expr(a)} << {n - 1 - i})" for i, a in enumerate(args[:-1])]
            return "(" + " | ".join(parts + [f"int({self.expr(args[-1])})"]) + ")"
        if f in ("rise", "fall"):
            n = args[0].name  # type: ignore[attr-defined]
            true, false = edge(f, self.name(args[0]), self.previous(n))
            return f"({true} and not {false})"
        k = self.kind(e)
        conv = [self.as_kind(a, k) for a in args]
        if f == "abs":
            return f"i_abs({conv[0]})" if k == "int" else f"c_fabs({conv[0]})"
        if f in ("min", "max"):
            out = conv[0]
            for a in conv[1:]:
                out = f"c_{f}({out}, {a})"
            return out
        if f == "clamp":
            return f"c_min(c_max({conv[0]}, {conv[1]}), {conv[2]})"
        if f == "atan2":
            return self.rounded(f"c_atan2({self.real(args[0])}, {self.real(args[1])})")
        if f in ("floor", "ceil"):  # exact in either type
            return f"c_{f}({self.real(args[0])})"
        return self.rounded(f"c_{f}({self.real(args[0])})")
