"""Typed expressions printed as C99 that compiles cleanly under -Wconversion, with the
language's faults made explicit: an int operation that can overflow or divide by zero
calls a checked helper (rc_iadd, rc_idiv, ...) that flags the fault and gives 0, as
arith defines it. The helpers an expression calls are recorded in `helpers`."""

from __future__ import annotations

import math

from . import ast as A
from .checks.model import Model
from .cnames import Places, mangle
from .expr.arith import operand_kind
from .expr.builtins import ARITHMETIC, FUNCTIONS, OPERATORS, CText, strip_parens, unary_name
from .expr.literals import c_literal, c_real, int_to_float32, single_cut

_MIRROR = {"<": ">", "<=": ">=", ">": "<", ">=": "<="}  # v op x is x _MIRROR[op] v

__all__ = ["CExpr", "const_macro", "strip_parens"]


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
        return self.m.fold(e)

    def call(self, helper: str, *args: str) -> str:
        self.helpers.add(helper)
        return f"{helper}({', '.join(args)})"

    def as_real(self, e: A.Expr) -> str:
        if isinstance(e, A.Number) and self.kind(e) == "int":  # 2 -> 2.0 rather than (double)2
            v = int_to_float32(e.value) if self.real == "float" else float(e.value)  # one rounding, as a cast
            return c_real(v, self.real)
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
            op = OPERATORS[unary_name(e.op)]
            k = "bool" if e.op == "not" else self.kind(e)
            checked = k == "int" and self.constant(e.operand) is None
            return op.c[k]([self.expr(e.operand)], self.text(checked))
        if isinstance(e, A.IfExpr):
            k = self.kind(e)
            return OPERATORS["if"].c[k]([self.expr(e.cond), self.as_kind(e.then, k), self.as_kind(e.other, k)],
                                        self.text())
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

    def text(self, checked: bool = True) -> CText:
        """What the table's C texts need: the helper recorder, <math.h>'s suffix, and
        whether an int operation may fault."""
        return CText(self.call, self.math, checked)

    def _binary(self, e: A.Binary) -> str:
        op = OPERATORS[e.op]
        if op.operands == "bool":
            return op.c["bool"]([self.expr(e.left), self.expr(e.right)], self.text())
        k = operand_kind(self.kind(e.left), self.kind(e.right))
        a, b = self.as_kind(e.left, k), self.as_kind(e.right, k)
        if e.op in _MIRROR and k == "real" and self.real == "float":
            a, b = self._single_cut(e, e.op, a, b)
        if e.op in ("==", "!=", "<", "<=", ">", ">=") and a == b:
            return self._self_compare(e.op, a, k)  # x op x: C compilers reject the tautology
        checked = k == "int" and e.op in ARITHMETIC and not self._cannot_fault(e)
        return op.c[k]([a, b], self.text(checked))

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
        fn = FUNCTIONS[e.func]
        if fn.takes == "bool receptor":
            r = mangle(e.args[0].name)  # type: ignore[attr-defined]
            return fn.c("bool", [f"s->r.{r}", f"s->prev.{r}"], self.text())
        if fn.takes == "bool":
            return fn.c("int", [self.expr(a) for a in e.args], self.text())
        k = self.kind(e)
        if e.func == "abs" and k == "int":
            folded = self.constant(e)
            if folded is not None:  # checked when folded: print the value
                return c_literal(folded, "int")
        return fn.c(k, [strip_parens(self.as_kind(a, k)) for a in e.args], self.text())
