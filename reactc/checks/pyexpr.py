"""Python source for typed expressions, with the generated C's arithmetic.

Used to evaluate partition predicates over finite domains quickly (compiled once,
called per reading) and by the reference interpreter."""

from __future__ import annotations

import math
from typing import Callable

from .. import ast as A
from .consteval import c_div, c_max, c_min, c_mod
from .model import Model


class Unsupported(Exception):
    def __init__(self, node: A.Node, message: str):
        self.node, self.message = node, message


def _trunc_div(a: int, b: int) -> int:
    if b == 0:
        raise ZeroDivisionError
    return c_div(a, b)


def _trunc_mod(a: int, b: int) -> int:
    if b == 0:
        raise ZeroDivisionError
    return c_mod(a, b)


def _fdiv(a: float, b: float) -> float:
    try:
        return a / b
    except ZeroDivisionError:
        if a == 0 or math.isnan(a):
            return math.nan
        return math.copysign(math.inf, a) * math.copysign(1.0, b)


def _fmod(a: float, b: float) -> float:
    try:
        return math.fmod(a, b)
    except (ValueError, ZeroDivisionError):
        return math.nan


def _safe(f: Callable[[float], float]) -> Callable[[float], float]:
    def g(x: float) -> float:
        try:
            return float(f(x))
        except (ValueError, OverflowError):
            if f is math.floor or f is math.ceil:
                return x  # floor/ceil of inf or nan is itself, as in C
            return math.nan
    return g


RUNTIME: dict[str, object] = {
    "c_div": _trunc_div, "c_mod": _trunc_mod, "c_fdiv": _fdiv, "c_fmod": _fmod,
    "c_min": c_min, "c_max": c_max, "math": math,
    "c_sqrt": _safe(math.sqrt), "c_sin": _safe(math.sin), "c_cos": _safe(math.cos),
    "c_tan": _safe(math.tan), "c_floor": _safe(math.floor), "c_ceil": _safe(math.ceil),
    "c_atan2": math.atan2, "c_fabs": math.fabs,
}


class PyExpr:
    """Translate expressions to Python source; `name` maps a spec name to its Python text."""

    def __init__(self, model: Model, name: Callable[[A.Expr], str]):
        self.m, self.name = model, name

    def is_int(self, e: A.Expr) -> bool:
        return self.m.types[e].kind == "int"

    def real(self, e: A.Expr) -> str:
        s = self.expr(e)
        return f"float({s})" if self.is_int(e) else s

    def expr(self, e: A.Expr) -> str:
        if isinstance(e, A.Number):
            return repr(e.value)
        if isinstance(e, A.BoolLit):
            return repr(e.value)
        if isinstance(e, (A.Name, A.Field)):
            return self.name(e)
        if isinstance(e, A.Unary):
            return f"(not {self.expr(e.operand)})" if e.op == "not" else f"(-{self.expr(e.operand)})"
        if isinstance(e, A.IfExpr):
            mixed = self.m.types[e].kind == "real"
            a = self.real(e.then) if mixed else self.expr(e.then)
            b = self.real(e.other) if mixed else self.expr(e.other)
            return f"({a} if {self.expr(e.cond)} else {b})"
        if isinstance(e, A.Binary):
            return self._binary(e)
        if isinstance(e, A.Call):
            return self._call(e)
        raise AssertionError(f"no Python for {type(e).__name__}")

    def _binary(self, e: A.Binary) -> str:
        op = e.op
        if op in ("and", "or"):
            return f"({self.expr(e.left)} {op} {self.expr(e.right)})"
        ints = self.is_int(e.left) and self.is_int(e.right)
        if op in ("==", "!=", "<", "<=", ">", ">="):
            if self.m.types[e.left].kind == "bool" or ints:
                return f"({self.expr(e.left)} {op} {self.expr(e.right)})"
            return f"({self.real(e.left)} {op} {self.real(e.right)})"
        if ints:
            if op == "/":
                return f"c_div({self.expr(e.left)}, {self.expr(e.right)})"
            if op == "%":
                return f"c_mod({self.expr(e.left)}, {self.expr(e.right)})"
            return f"({self.expr(e.left)} {op} {self.expr(e.right)})"
        a, b = self.real(e.left), self.real(e.right)
        if op == "/":
            return f"c_fdiv({a}, {b})"
        if op == "%":
            return f"c_fmod({a}, {b})"
        return f"({a} {op} {b})"

    def _call(self, e: A.Call) -> str:
        f, args = e.func, e.args
        if f == "bits":
            n = len(args)
            parts = [f"({self.expr(a)} << {n - 1 - i})" if i < n - 1 else f"int({self.expr(a)})"
                     for i, a in enumerate(args)]
            return "(" + " | ".join(parts) + ")"
        if f in ("rise", "fall"):
            return self.name(e)
        ints = self.m.types[e].kind == "int"
        conv = self.expr if ints else self.real
        if f == "abs":
            return f"abs({conv(args[0])})" if ints else f"c_fabs({conv(args[0])})"
        if f in ("min", "max"):
            out = conv(args[0])
            for a in args[1:]:
                out = f"c_{f}({out}, {conv(a)})"
            return out
        if f == "clamp":
            return f"c_min(c_max({conv(args[0])}, {conv(args[1])}), {conv(args[2])})"
        if f == "atan2":
            return f"c_atan2({self.real(args[0])}, {self.real(args[1])})"
        return f"c_{f}({self.real(args[0])})"
