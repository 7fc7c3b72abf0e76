"""Typed expressions printed as C99 that compiles cleanly under -Wconversion, with the
language's faults made explicit: an int operation that can overflow or divide by zero
calls a checked helper (rc_iadd, rc_idiv, ...) that flags the fault and gives 0, as
arith defines it. The helpers an expression calls are recorded in `helpers`."""

from __future__ import annotations

import math

from . import ast as A
from .checks.model import Model
from .checks.walk import names_in
from .cnames import Places, mangle
from .expr.arith import edge, operand_kind
from .expr.consteval import ConstError, NotConstant, evaluate
from .expr.literals import c_literal, c_real, single_cut

_MIRROR = {"<": ">", "<=": ">=", ">": "<", ">=": "<="}  # v op x is x _MIRROR[op] v
_CHECKED = {"+": "rc_iadd", "-": "rc_isub", "*": "rc_imul", "/": "rc_idiv", "%": "rc_imod"}


def strip_parens(c: str) -> str:
    """Drop one pair of parentheses that encloses the whole expression."""
    if not (c.startswith("(") and c.endswith(")")):
        return c
    depth = 0
    for i, ch in enumerate(c):
        depth += ch == "("
        depth -= ch == ")"
        if depth == 0 and i < len(c) - 1:
            return c
    return c[1:-1]


def const_macro(name: str) -> str:
    """A const as a macro of the generated code: under RC_, where no spec name reaches."""
    return f"RC_K_{mangle(name)}"


class CExpr:
    """`local` maps step variables to their C names; `helpers` collects the rc_ helpers used."""

    def __init__(self, model: Model, places: Places, local: dict[str, str], helpers: set[str],
                 real: str = "double"):
        self.m, self.places, self.local, self.helpers = model, places, local, helpers
        self.real = real  # the C type of a real: double, or float under --real float
        self.math = "f" if real == "float" else ""  # <math.h>'s suffix for that type: tanf

    def literal(self, v, kind: str) -> str:
        return c_literal(v, kind, self.real)

    def kind(self, e: A.Expr) -> str:
        return self.m.kind(e)

    def constant(self, e: A.Expr):
        """e's value when it is known at compile time (names only consts), else None."""
        if any(isinstance(n, A.Field) or self.m.symbols.get(n.name) is None
               or self.m.symbols[n.name].kind != "const" for n in names_in(e)):
            return None
        try:
            return evaluate(e, self.m.constant)
        except (NotConstant, ConstError):
            return None

    def call(self, helper: str, *args: str) -> str:
        self.helpers.add(helper)
        return f"{helper}({', '.join(args)})"

    def as_real(self, e: A.Expr) -> str:
        if isinstance(e, A.Number) and self.kind(e) == "int":
            return c_real(float(e.value), self.real)  # 2 -> 2.0 rather than (double)2
        s = self.expr(e)
        return f"({self.real}){s}" if self.kind(e) == "int" else s

    def as_kind(self, e: A.Expr, kind: str) -> str:
        return self.as_real(e) if kind == "real" else self.expr(e)

    def expr(self, e: A.Expr) -> str:
        if isinstance(e, A.Number):
            return self.literal(e.value, self.kind(e))
        if isinstance(e, A.BoolLit):
            return "true" if e.value else "false"
        if isinstance(e, A.Name):
            return self._name(e.name)
        if isinstance(e, A.Field):
            return self.places.place(e.base, e.component).c
        if isinstance(e, A.Unary):
            if e.op == "not":
                return f"(!{self.expr(e.operand)})"
            if self.kind(e) == "int" and self.constant(e.operand) is None:
                return self.call("rc_ineg", "s", strip_parens(self.expr(e.operand)))
            return f"(-{self.expr(e.operand)})"
        if isinstance(e, A.IfExpr):
            k = self.kind(e)
            return f"({self.expr(e.cond)} ? {self.as_kind(e.then, k)} : {self.as_kind(e.other, k)})"
        if isinstance(e, A.Binary):
            return self._binary(e)
        if isinstance(e, A.Call):
            return self._call(e)
        raise AssertionError(f"no C for {type(e).__name__}")

    def _name(self, name: str) -> str:
        if name in self.local:
            return self.local[name]
        if name == "time":
            return self.call("rc_now", "s")
        if name == "dt":
            return "RC_DT"
        if self.m.symbols[name].kind == "const":
            return const_macro(name)
        return self.places.place(name).c

    def _binary(self, e: A.Binary) -> str:
        op = e.op
        if op in ("and", "or"):
            cop = "&&" if op == "and" else "||"
            return f"({self.expr(e.left)} {cop} {self.expr(e.right)})"
        k = operand_kind(self.kind(e.left), self.kind(e.right))
        a, b = self.as_kind(e.left, k), self.as_kind(e.right, k)
        if op in _MIRROR and k == "real" and self.real == "float":
            a, b = self._single_cut(e, op, a, b)
        if op in ("==", "!=", "<", "<=", ">", ">="):
            if a == b:  # x op x: C compilers reject the tautology, so say what it means
                return self._self_compare(op, a, k)
            return f"({a} {op} {b})"
        if k == "int" and not self._cannot_fault(e):
            return self.call(_CHECKED[op], "s", strip_parens(a), strip_parens(b))
        if op == "%" and k == "real":
            return f"fmod{self.math}({strip_parens(a)}, {strip_parens(b)})"
        return f"({a} {op} {b})"

    def _single_cut(self, e: A.Binary, op: str, a: str, b: str) -> tuple[str, str]:
        """A float compared with a constant: the constant as the single that keeps the
        comparison exact on the real line (single_cut), as the partition's proof has it."""
        right, left = self.constant(e.right), self.constant(e.left)
        if right is not None and left is None and math.isfinite(float(right)):
            return a, c_real(single_cut(op, float(right)), "float")
        if left is not None and right is None and math.isfinite(float(left)):
            return c_real(single_cut(_MIRROR[op], float(left)), "float"), b
        return a, b

    def _cannot_fault(self, e: A.Binary) -> bool:
        """An int operation on constants was checked when it was folded; a division by a
        constant other than 0 and -1 can neither divide by zero nor overflow."""
        if self.constant(e) is not None:
            return True
        if e.op in ("/", "%"):
            divisor = self.constant(e.right)
            return divisor is not None and divisor not in (0, -1)
        return False

    @staticmethod
    def _self_compare(op: str, a: str, kind: str) -> str:
        """`a op a`, evaluating a once: true for == <= >= and false for != < >, except that
        a real NaN is equal to nothing."""
        holds = op in ("==", "<=", ">=")
        if kind == "real" and op in ("==", "<=", ">=", "!="):
            return f"({'!' if op != '!=' else ''}isnan({strip_parens(a)}))"
        return f"((void){a}, {'true' if holds else 'false'})"

    def _call(self, e: A.Call) -> str:
        f, args = e.func, e.args
        if f == "bits":
            n = len(args)
            parts = [f"((int64_t){self.expr(a)} << {n - 1 - i})" for i, a in enumerate(args[:-1])]
            return "(" + " | ".join(parts + [f"(int64_t){self.expr(args[-1])}"]) + ")"
        if f in ("rise", "fall"):
            r = mangle(args[0].name)  # type: ignore[attr-defined]
            true, false = edge(f, f"s->r.{r}", f"s->prev.{r}")
            return f"({true} && !{false})"
        k = self.kind(e)
        conv = [strip_parens(self.as_kind(a, k)) for a in args]
        pre = "rc_i" if k == "int" else "rc_f"
        if f == "abs":
            if k != "int":
                return f"fabs{self.math}({conv[0]})"
            folded = self.constant(e)
            if folded is not None:  # checked when folded: print the value
                return c_literal(folded, "int")
            return self.call("rc_iabs", "s", conv[0])
        if f in ("min", "max"):
            out = conv[0]
            for a in conv[1:]:
                out = self.call(f"{pre}{f}", out, a)
            return out
        if f == "clamp":
            return self.call(f"{pre}min", self.call(f"{pre}max", conv[0], conv[1]), conv[2])
        if f == "atan2":
            return (f"atan2{self.math}({strip_parens(self.as_real(args[0]))}, "
                    f"{strip_parens(self.as_real(args[1]))})")
        return f"{f}{self.math}({strip_parens(self.as_real(args[0]))})"
