"""The z3 encoding of partition predicates: readings as z3 variables over their declared
domains, the language's operators as z3 terms (C's truncating int division included),
and queries bounded by z3's deterministic resource limit, not by wall-clock time."""

from __future__ import annotations

import copy
import math
import os
from fractions import Fraction

from .. import ast as A
from ..expr.arith import edge, operand_kind
from ..expr.consteval import NotConstant
from .model import Model
from .witness import Reading

# z3's resource limit per query: a count of the solver's own steps, so that whether a
# spec checks does not depend on how busy the machine is. The partitions we know take
# under 10^6; the default leaves room for far larger ones.
DEFAULT_RLIMIT = 50_000_000
RLIMIT_ENV = "REACTC_SOLVER_RLIMIT"


class Unprovable(Exception):
    """The partition cannot be decided: the message says why, the node where."""

    def __init__(self, node: A.Node, message: str):
        super().__init__(message)
        self.node, self.message = node, message


def rlimit() -> int:
    text = os.environ.get(RLIMIT_ENV, "")
    return int(text) if text.isdigit() and int(text) > 0 else DEFAULT_RLIMIT


class Z3:
    """One partition's readings as z3 variables; `expr` encodes a predicate over them."""

    def __init__(self, model: Model, readings: dict[str, Reading], where: A.Node):
        import z3  # imported only when a partition needs it

        self.z3, self.m, self.readings, self.where = z3, model, readings, where
        self.ctx = z3.Context()  # a file's proof shares nothing with another's
        self.vars: dict[str, object] = {}
        self.domain = []
        for key, r in readings.items():
            label = key.replace(" ", "_")
            make = {"bool": z3.Bool, "int": z3.Int}.get(r.ty.kind, z3.Real)
            v = make(label, self.ctx)
            self.vars[key] = v
            if r.ty.lo is not None:
                self.domain.append(v >= self._const(r.ty.lo, r.ty.kind))
                self.domain.append(v <= self._const(r.ty.hi, r.ty.kind))

    def with_model(self, model: Model) -> "Z3":
        """The same readings, context and domain, encoding another spec's predicates (the
        refinement proof compares two specs over the readings they share)."""
        other = copy.copy(self)
        other.m = model
        return other

    def _const(self, value, kind: str):
        z3 = self.z3
        if isinstance(value, bool):
            return z3.BoolVal(value, self.ctx)
        if kind == "int":
            return z3.IntVal(int(value), self.ctx)
        if isinstance(value, float) and not math.isfinite(value):
            raise Unprovable(self.where, "a constant in this partition is infinite or NaN")
        return z3.RealVal(Fraction(value), self.ctx)

    def expr(self, e: A.Expr):
        z3 = self.z3
        kind = self.m.kind(e)
        if isinstance(e, (A.Number, A.BoolLit)):
            return self._const(e.value, kind)
        if isinstance(e, A.Name):
            if e.name in self.vars:
                return self.vars[e.name]
            try:
                return self._const(self.m.constant(e.name), kind)
            except NotConstant:
                raise Unprovable(e, f"the partition checker cannot reason about '{e.name}' here") from None
        if isinstance(e, A.Unary):
            x = self.expr(e.operand)
            return z3.Not(x) if e.op == "not" else -x
        if isinstance(e, A.IfExpr):
            return z3.If(self.expr(e.cond), self._as(e.then, kind), self._as(e.other, kind))
        if isinstance(e, A.Binary):
            return self._binary(e)
        if isinstance(e, A.Call):
            return self._call(e, kind)
        raise Unprovable(e, "the partition checker cannot reason about this expression")

    def _as(self, e: A.Expr, kind: str):
        x = self.expr(e)
        if kind == "real" and self.m.kind(e) == "int":
            return self.z3.ToReal(x)
        return x

    def _binary(self, e: A.Binary):
        z3, op = self.z3, e.op
        if op == "and":
            return z3.And(self.expr(e.left), self.expr(e.right))
        if op == "or":
            return z3.Or(self.expr(e.left), self.expr(e.right))
        kind = operand_kind(self.m.kind(e.left), self.m.kind(e.right))
        a, b = self._as(e.left, kind), self._as(e.right, kind)
        if op in ("==", "!=", "<", "<=", ">", ">="):
            return {"==": a == b, "!=": a != b, "<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b}[op]
        if op in ("+", "-", "*"):
            return {"+": a + b, "-": a - b, "*": a * b}[op]
        if op == "/" and kind == "real":
            return a / b
        if kind == "int":  # C truncating division and remainder
            ua, ub = z3.If(a >= 0, a, -a), z3.If(b >= 0, b, -b)
            q = z3.If((a >= 0) == (b >= 0), ua / ub, -(ua / ub))
            return q if op == "/" else a - b * q
        raise Unprovable(e, "the partition checker cannot reason about '%' of real readings; "
                         "compute it in a virtual")

    def _call(self, e: A.Call, kind: str):
        z3, f = self.z3, e.func
        if f in ("rise", "fall"):
            n = e.args[0].name  # type: ignore[attr-defined]
            true, false = edge(f, n, "prev " + n)
            return z3.And(self.vars[true], z3.Not(self.vars[false]))
        if f == "bits":
            out = z3.IntVal(0, self.ctx)
            one, zero = z3.IntVal(1, self.ctx), z3.IntVal(0, self.ctx)
            for a in e.args:
                out = out * 2 + z3.If(self.expr(a), one, zero)
            return out
        args = [self._as(a, kind) for a in e.args]
        if f == "abs":
            return z3.If(args[0] >= 0, args[0], -args[0])
        if f in ("min", "max"):
            out = args[0]
            for b in args[1:]:
                out = z3.If(b < out, b, out) if f == "min" else z3.If(b > out, b, out)
            return out
        if f == "clamp":
            lo = z3.If(args[1] > args[0], args[1], args[0])
            return z3.If(args[2] < lo, args[2], lo)
        if f in ("floor", "ceil"):
            x = self._as(e.args[0], "real")
            return z3.ToReal(z3.ToInt(x)) if f == "floor" else -z3.ToReal(z3.ToInt(-x))
        raise Unprovable(e, f"the partition checker cannot reason about {f}() of a reading; "
                         "compute it in a virtual and classify on that")

    # ---- queries --------------------------------------------------------------------
    def _solver(self):
        s = self.z3.Solver(ctx=self.ctx)
        s.set("rlimit", rlimit())
        s.add(*self.domain)
        return s

    def _undecided(self):
        return Unprovable(self.where, f"the solver could not decide this partition within its "
                          f"resource limit ({RLIMIT_ENV}={rlimit()}); simplify the predicates, "
                          f"or raise the limit, e.g. {RLIMIT_ENV}={rlimit() * 10}")

    def satisfiable_each(self, conds: list) -> list[bool]:
        """Which conditions can hold in the domain: one incremental solver for all of them
        (a fresh solver per condition costs ~1 ms each, most of the time at 1000 subspaces)."""
        s = self._solver()
        out = []
        for c in conds:
            s.push()
            s.add(c)
            res = s.check()
            s.pop()
            if res == self.z3.unknown:
                raise self._undecided()
            out.append(res == self.z3.sat)
        return out

    def solve(self, *constraints) -> dict[str, object] | None:
        """A reading satisfying every constraint, or None when there is none."""
        s = self._solver()
        s.add(*constraints)
        res = s.check()
        if res == self.z3.unknown:
            raise self._undecided()
        if res != self.z3.sat:
            return None
        return self._plain(self._values(s.model()), constraints)

    def holds(self, cond, witness: dict[str, object]) -> bool:
        return self.z3.is_true(self.z3.simplify(self.z3.substitute(cond, *self._subst(witness))))

    def _subst(self, witness: dict[str, object]):
        return [(v, self._const(witness[k], self.readings[k].ty.kind)) for k, v in self.vars.items()]

    def _values(self, mdl) -> dict[str, object]:
        out: dict[str, object] = {}
        for key, v in self.vars.items():
            kind = self.readings[key].ty.kind
            val = mdl.eval(v, model_completion=True)
            if kind == "bool":
                out[key] = self.z3.is_true(val)
            elif kind == "int":
                out[key] = val.as_long()
            elif self.z3.is_algebraic_value(val):
                out[key] = Fraction(val.approx(20).as_fraction())
            else:
                out[key] = Fraction(val.as_fraction())
        return out

    def _plain(self, values: dict[str, object], constraints) -> dict[str, object]:
        """Prefer witness values a user can type: a real the solver chose that is not a
        double is rounded to the nearest double where the witness still holds."""
        for key, v in list(values.items()):
            if not isinstance(v, Fraction) or Fraction(float(v)) == v:
                continue
            trial = dict(values, **{key: Fraction(float(v))})
            if all(self.holds(c, trial) for c in list(self.domain) + list(constraints)):
                values = trial
        return values
