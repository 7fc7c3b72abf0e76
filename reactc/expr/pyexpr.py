"""Typed expressions printed as Python over `arith.runtime()`: the text the interpreter
evaluates each period and the partition checker evaluates per enumerated reading."""

from __future__ import annotations

from typing import Callable

from .. import ast as A
from .arith import edge, operand_kind

_INT_OP = {"+": "i_add", "-": "i_sub", "*": "i_mul", "/": "i_div", "%": "i_mod"}


class PyExpr:
    """`kind(e)` is an expression's type kind (bool, int, real); `name(x)` the Python text
    of a Name or Field; `previous(n)` that of receptor n's previous reading."""

    def __init__(self, kind: Callable[[A.Expr], str], name: Callable[[A.Expr], str],
                 previous: Callable[[str], str]):
        self.kind, self.name, self.previous = kind, name, previous

    def real(self, e: A.Expr) -> str:
        s = self.expr(e)
        return f"float({s})" if self.kind(e) == "int" else s

    def as_kind(self, e: A.Expr, kind: str) -> str:
        return self.real(e) if kind == "real" else self.expr(e)

    def expr(self, e: A.Expr) -> str:
        if isinstance(e, (A.Number, A.BoolLit)):
            return repr(e.value)
        if isinstance(e, (A.Name, A.Field)):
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
            return f"({a} {op} {b})"
        if k == "int":
            return f"{_INT_OP[op]}({a}, {b})"
        if op == "/":
            return f"r_div({a}, {b})"
        if op == "%":
            return f"r_mod({a}, {b})"
        return f"({a} {op} {b})"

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
            return f"c_atan2({self.real(args[0])}, {self.real(args[1])})"
        return f"c_{f}({self.real(args[0])})"
