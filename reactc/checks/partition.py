"""Partition proofs: the subspaces of each task are pairwise disjoint and cover every
reading of the declared domains. Failures carry a witness reading.

Finite domains (bool, bits, int ranges) are enumerated while the product is small;
otherwise z3 decides, with one query for disjointness and one for completeness. Each
named reading ranges over its whole declared domain, independently of the others."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Callable, Iterable

from .. import ast as A
from ..diagnostics import Diagnostics, Note
from .model import Model, Ty
from .pyexpr import RUNTIME, PyExpr
from . import intervals as iv
from .walk import subexprs

ENUMERATION_LIMIT = 1 << 16      # readings
ENUMERATION_WORK = 4_000_000     # readings x predicates
_NONLINEAR = {"sqrt", "sin", "cos", "tan", "atan2"}


@dataclass
class Reading:
    """One variable of the proof: a receptor, virtual, param, or a receptor's previous value."""

    key: str  # the spec name, or "prev G1"
    name: str  # the declared name
    ty: Ty
    previous: bool = False

    @property
    def finite(self) -> bool:
        return self.ty.kind == "bool" or (self.ty.kind == "int" and self.ty.lo is not None)

    @property
    def size(self) -> int:
        if self.ty.kind == "bool":
            return 2
        return int(self.ty.hi) - int(self.ty.lo) + 1  # type: ignore[arg-type]

    def values(self) -> Iterable[int | bool]:
        if self.ty.kind == "bool":
            return (False, True)
        return range(int(self.ty.lo), int(self.ty.hi) + 1)  # type: ignore[arg-type]


class _Unprovable(Exception):
    def __init__(self, node: A.Node, message: str):
        self.node, self.message = node, message


def _readings(model: Model, preds: list[A.Expr]) -> dict[str, Reading]:
    out: dict[str, Reading] = {}
    for p in preds:
        for x in subexprs(p):
            if isinstance(x, A.Call) and x.func in ("rise", "fall"):
                n = x.args[0].name  # type: ignore[attr-defined]
                ty = model.symbols[n].ty
                out.setdefault(n, Reading(n, n, ty))  # type: ignore[arg-type]
                out.setdefault("prev " + n, Reading("prev " + n, n, ty, previous=True))  # type: ignore[arg-type]
            elif isinstance(x, A.Call) and x.func in _NONLINEAR:
                if any(isinstance(y, A.Name) and model.symbols.get(y.name) is not None
                       and model.symbols[y.name].kind != "const" for y in subexprs(x)):
                    raise _Unprovable(x, f"the partition checker cannot reason about {x.func}() of a "
                                      "reading; compute it in a virtual and classify on that")
            elif isinstance(x, A.Name):
                sym = model.symbols.get(x.name)
                if sym is not None and sym.kind in ("receptor", "virtual", "param"):
                    out.setdefault(x.name, Reading(x.name, x.name, sym.ty))  # type: ignore[arg-type]
    return out


# ---- witnesses, in the spec's own terms -----------------------------------------------

def _bits_parts(model: Model, name: str) -> list[str] | None:
    sym = model.symbols.get(name)
    if sym is None or sym.kind != "virtual":
        return None
    e = sym.decl.expr  # type: ignore[attr-defined]
    if isinstance(e, A.Call) and e.func == "bits" and all(isinstance(a, A.Name) for a in e.args):
        return [a.name for a in e.args]  # type: ignore[attr-defined]
    return None


def _fmt_number(v: object) -> str:
    if isinstance(v, bool):
        return "1" if v else "0"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, Fraction):
        f = float(v)
        if Fraction(f) == v:
            return repr(f).removesuffix(".0") if f.is_integer() else repr(f)
        return f"{f!r} (exactly {v})"
    if isinstance(v, float):
        return repr(v)
    return str(v)


def format_witness(model: Model, readings: dict[str, Reading], values: dict[str, object]) -> str:
    parts = []
    for key, r in readings.items():
        v = values[key]
        if r.previous:
            parts.append(f"previous {r.name} = {_fmt_number(v)}")
            continue
        bits = _bits_parts(model, r.name)
        if bits is not None and isinstance(v, int) and not isinstance(v, bool):
            n = len(bits)
            pattern = format(v, f"0{n}b")
            inner = ", ".join(f"{b} = {c}" for b, c in zip(bits, pattern))
            parts.append(f"{r.name} = 0b{pattern} ({inner})")
        else:
            parts.append(f"{r.name} = {_fmt_number(v)}")
    return ", ".join(parts) if parts else "(any reading)"


def _label(s: A.Subspace) -> str:
    return s.ident.name if s.ident is not None else "fault"


# ---- nearest subspaces to a gap witness ---------------------------------------------

def _distance(model: Model, pred: A.Expr, value_of: Callable[[A.Expr], float | None]) -> float:
    """How far the witness is from satisfying pred: sum of the failing comparisons' gaps."""
    total = 0.0
    for x in subexprs(pred):
        if isinstance(x, A.Binary) and x.op in ("<", "<=", ">", ">=", "==", "!="):
            a, b = value_of(x.left), value_of(x.right)
            if a is None or b is None:
                continue
            holds = {"<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b, "==": a == b, "!=": a != b}[x.op]
            if not holds:
                total += abs(a - b) if a != b else 1e-12
    return total


# ---- enumeration --------------------------------------------------------------------

class _Enumerator:
    def __init__(self, model: Model, readings: dict[str, Reading]):
        self.m, self.readings = model, readings
        self.args = {k: f"a{i}" for i, k in enumerate(readings)}

    def _name(self, e: A.Expr) -> str:
        if isinstance(e, A.Call):  # rise / fall
            n = e.args[0].name  # type: ignore[attr-defined]
            cur, prev = self.args[n], self.args["prev " + n]
            return f"({cur} and not {prev})" if e.func == "rise" else f"({prev} and not {cur})"
        assert isinstance(e, A.Name)
        if e.name in self.args:
            return self.args[e.name]
        return repr(self.m.const_values[e.name])

    def compile(self, pred: A.Expr) -> Callable[..., bool]:
        body = PyExpr(self.m, self._name).expr(pred)
        src = f"lambda {', '.join(self.args.values()) or '_=None'}: {body}"
        return eval(src, dict(RUNTIME))  # noqa: S307 - source built from the checked AST

    def run(self, subs: list[A.Subspace]) -> tuple[dict, dict, dict[int, bool]]:
        """Returns (first overlap witness per pair, first gap witness, which subspaces are non-empty)."""
        fns = [self.compile(s.pred) for s in subs]  # type: ignore[arg-type]
        overlaps: dict[tuple[int, int], dict] = {}
        gap: dict = {}
        hit: dict[int, bool] = {}
        keys = list(self.readings)
        for combo in itertools.product(*(r.values() for r in self.readings.values())):
            holding = []
            for i, f in enumerate(fns):
                try:
                    if f(*combo):
                        holding.append(i)
                except (ZeroDivisionError, ValueError, OverflowError):
                    holding = None
                    break
            if holding is None:
                continue  # a run-time fault for this reading, not a gap
            for i in holding:
                hit[i] = True
            if not holding and not gap:
                gap = dict(zip(keys, combo))
            for a, b in itertools.combinations(holding, 2):
                overlaps.setdefault((a, b), dict(zip(keys, combo)))
        return overlaps, gap, hit


# ---- z3 -----------------------------------------------------------------------------

class _Z3:
    def __init__(self, model: Model, readings: dict[str, Reading]):
        import z3  # imported only when a partition needs it

        self.z3, self.m, self.readings = z3, model, readings
        self.vars: dict[str, object] = {}
        self.domain = []
        for key, r in readings.items():
            label = key.replace(" ", "_")
            if r.ty.kind == "bool":
                v = z3.Bool(label)
            elif r.ty.kind == "int":
                v = z3.Int(label)
            else:
                v = z3.Real(label)
            self.vars[key] = v
            if r.ty.lo is not None:
                self.domain.append(v >= self._const(r.ty.lo, r.ty.kind))
                self.domain.append(v <= self._const(r.ty.hi, r.ty.kind))

    def _const(self, value, kind: str):
        z3 = self.z3
        if isinstance(value, bool):
            return z3.BoolVal(value)
        if kind == "int":
            return z3.IntVal(int(value))
        if isinstance(value, float) and not math.isfinite(value):
            raise _Unprovable(self.m.spec, "a constant in this partition is infinite or NaN")
        return z3.RealVal(Fraction(value))

    def expr(self, e: A.Expr):
        z3 = self.z3
        ty = self.m.types[e].kind
        if isinstance(e, (A.Number, A.BoolLit)):
            return self._const(e.value, "real" if ty == "real" else ty)
        if isinstance(e, A.Name):
            if e.name in self.vars:
                return self.vars[e.name]
            return self._const(self.m.const_values[e.name], ty)
        if isinstance(e, A.Unary):
            x = self.expr(e.operand)
            return z3.Not(x) if e.op == "not" else -x
        if isinstance(e, A.IfExpr):
            return z3.If(self.expr(e.cond), self._as(e.then, ty), self._as(e.other, ty))
        if isinstance(e, A.Binary):
            return self._binary(e)
        if isinstance(e, A.Call):
            return self._call(e, ty)
        raise _Unprovable(e, "the partition checker cannot reason about this expression")

    def _as(self, e: A.Expr, kind: str):
        x = self.expr(e)
        if kind == "real" and self.m.types[e].kind == "int":
            return self.z3.ToReal(x)
        return x

    def _binary(self, e: A.Binary):
        z3, op = self.z3, e.op
        if op == "and":
            return z3.And(self.expr(e.left), self.expr(e.right))
        if op == "or":
            return z3.Or(self.expr(e.left), self.expr(e.right))
        lt, rt = self.m.types[e.left].kind, self.m.types[e.right].kind
        kind = "int" if lt == rt == "int" else ("bool" if lt == "bool" else "real")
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
        raise _Unprovable(e, "the partition checker cannot reason about '%' of real readings; "
                          "compute it in a virtual")

    def _call(self, e: A.Call, kind: str):
        z3 = self.z3
        f = e.func
        if f in ("rise", "fall"):
            n = e.args[0].name  # type: ignore[attr-defined]
            cur, prev = self.vars[n], self.vars["prev " + n]
            return z3.And(cur, z3.Not(prev)) if f == "rise" else z3.And(prev, z3.Not(cur))
        if f == "bits":
            out = z3.IntVal(0)
            for a in e.args:
                out = out * 2 + z3.If(self.expr(a), z3.IntVal(1), z3.IntVal(0))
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
        raise _Unprovable(e, f"the partition checker cannot reason about {f}() of a reading; "
                          "compute it in a virtual and classify on that")

    def _model_values(self, mdl) -> dict[str, object]:
        out: dict[str, object] = {}
        for key, v in self.vars.items():
            r = self.readings[key]
            val = mdl.eval(v, model_completion=True)
            if r.ty.kind == "bool":
                out[key] = self.z3.is_true(val)
            elif r.ty.kind == "int":
                out[key] = val.as_long()
            elif self.z3.is_algebraic_value(val):
                out[key] = Fraction(val.approx(20).as_fraction())
            else:
                out[key] = Fraction(val.as_fraction())
        return out

    def satisfiable_each(self, conds: list) -> list[bool]:
        """Which conditions can hold in the domain: one incremental solver for all of them
        (a fresh solver per condition costs ~1 ms each, most of the time at 1000 subspaces)."""
        s = self.z3.Solver()
        s.set("timeout", 20000)
        s.add(*self.domain)
        out = []
        for c in conds:
            s.push()
            s.add(c)
            res = s.check()
            s.pop()
            if res == self.z3.unknown:
                raise _Unprovable(self.m.spec, "the solver could not decide this partition in 20 s")
            out.append(res == self.z3.sat)
        return out

    def _plain(self, values: dict[str, object], constraints) -> dict[str, object]:
        """Prefer witness values a user can type: a real the solver chose that is not a
        double is rounded to the nearest double where the witness still holds."""
        z3 = self.z3
        for key, v in list(values.items()):
            if not isinstance(v, Fraction) or Fraction(float(v)) == v:
                continue
            trial = dict(values, **{key: Fraction(float(v))})
            inside = [self._const(trial[k], self.readings[k].ty.kind) for k in self.vars]
            subst = list(zip(self.vars.values(), inside))
            if all(z3.is_true(z3.simplify(z3.substitute(c, *subst)))
                   for c in list(self.domain) + list(constraints)):
                values = trial
        return values

    def solve(self, *constraints) -> dict[str, object] | None:
        s = self.z3.Solver()
        s.set("timeout", 20000)
        s.add(*self.domain, *constraints)
        res = s.check()
        if res == self.z3.sat:
            return self._plain(self._model_values(s.model()), constraints)
        if res == self.z3.unknown:
            raise _Unprovable(self.m.spec, "the solver could not decide this partition in 20 s")
        return None


# ---- the check ----------------------------------------------------------------------

def _check_partition(model: Model, task: A.Task, part: A.Partition, diags: Diagnostics) -> None:
    subs = [s for s in part.subspaces if not s.is_otherwise]
    otherwise = next((s for s in part.subspaces if s.is_otherwise), None)
    preds = [s.pred for s in subs]  # type: ignore[misc]
    try:
        readings = _readings(model, preds)  # type: ignore[arg-type]
        finite = all(r.finite for r in readings.values())
        size = math.prod(r.size for r in readings.values()) if finite else 0
        solved = _by_intervals(model, readings, preds)  # type: ignore[arg-type]
        if solved is not None:
            overlaps, values_gap, non_empty = solved
        elif finite and size <= ENUMERATION_LIMIT and size * max(len(subs), 1) <= ENUMERATION_WORK:
            en = _Enumerator(model, readings)
            overlaps, gap, hit = en.run(subs)
            non_empty = [hit.get(i, False) for i in range(len(subs))]
            values_gap = gap or None
        else:
            zs = _Z3(model, readings)
            conds = [zs.expr(p) for p in preds]  # type: ignore[arg-type]
            overlaps = {}
            if len(conds) >= 2:
                w = zs.solve(zs.z3.AtLeast(*conds, 2))
                if w is not None:
                    holding = [i for i, c in enumerate(conds) if _holds(zs, c, w)]
                    overlaps[(holding[0], holding[1])] = w
            values_gap = zs.solve(zs.z3.Not(zs.z3.Or(*conds))) if conds else {}
            if values_gap == {} and not readings:
                values_gap = None
            non_empty = zs.satisfiable_each(conds)
    except _Unprovable as e:
        diags.error(e.node.span, e.message)
        return

    for (i, j), w in overlaps.items():
        a, b = subs[i], subs[j]
        diags.error(b.span, f"subspaces {_label(a)} and {_label(b)} overlap",
                    Note(f"witness: {format_witness(model, readings, w)} lies in both"),
                    Note(f"{_label(a)} is here", a.span))
    if values_gap is not None and otherwise is None:
        notes = [Note(f"witness: {format_witness(model, readings, values_gap)} lies in no subspace")]
        for s in _nearest(model, subs, readings, values_gap):
            notes.append(Note(f"nearest subspace: {_label(s)}", s.span))
        notes.append(Note("add a subspace for it, or a catch-all 'NAME: otherwise -> REACTION'"))
        diags.error(part.span, f"the partition of task '{task.name}' does not cover every reading", *notes)
    for s, ok in zip(subs, non_empty):
        if not ok:
            diags.warning(s.span, f"subspace {_label(s)} can never hold over the declared domains")
            model.empty_subspaces.add((task.name, _label(s)))
    if otherwise is not None and values_gap is None:
        diags.warning(otherwise.span, f"'otherwise' subspace {_label(otherwise)} is empty: "
                      "the other subspaces already cover every reading")
        model.empty_subspaces.add((task.name, _label(otherwise)))


def _by_intervals(model: Model, readings: dict[str, Reading], preds: list[A.Expr]):
    """One real reading compared with constants: decide by interval sweeps, or None."""
    if len(readings) != 1:
        return None
    (key, r), = readings.items()
    if r.ty.kind != "real" or r.previous:
        return None
    lookup = lambda n: model.const_values[n]  # noqa: E731 - names other than key are consts
    try:
        sets = [iv.pred_set(p, key, lookup) for p in preds]
    except (iv.NotIntervals, KeyError):
        return None
    domain = iv.REAL_LINE if r.ty.lo is None else [iv.Piece(float(r.ty.lo), False, float(r.ty.hi), False)]
    sets = [iv.intersect(s, domain) for s in sets]
    overlaps = {}
    hit = iv.first_overlap(sets)
    if hit is not None:
        i, j, x = hit
        overlaps[(i, j)] = {key: Fraction(x)}
    covered: iv.Set = []
    for s in sets:
        covered = iv.union(covered, s)
    gaps = iv.complement(covered, domain)
    values_gap = {key: Fraction(gaps[0].point())} if gaps else None
    return overlaps, values_gap, [bool(s) for s in sets]


def _holds(zs: _Z3, cond, witness: dict[str, object]) -> bool:
    z3 = zs.z3
    subst = []
    for key, v in zs.vars.items():
        val = witness[key]
        subst.append((v, z3.BoolVal(val) if isinstance(val, bool) else
                      (z3.IntVal(val) if isinstance(val, int) else z3.RealVal(val))))
    return z3.is_true(z3.simplify(z3.substitute(cond, *subst)))


def _nearest(model: Model, subs: list[A.Subspace], readings: dict[str, Reading],
             witness: dict[str, object]) -> list[A.Subspace]:
    env = {k: float(v) for k, v in witness.items() if not readings[k].previous}

    def value_of(e: A.Expr) -> float | None:
        if isinstance(e, A.Number):
            return float(e.value)
        if isinstance(e, A.Name):
            if e.name in env:
                return env[e.name]
            if e.name in model.const_values:
                return float(model.const_values[e.name])
        if isinstance(e, A.Unary) and e.op == "-":
            v = value_of(e.operand)
            return -v if v is not None else None
        return None

    scored = sorted(((_distance(model, s.pred, value_of), i) for i, s in enumerate(subs)))  # type: ignore[arg-type]
    return [subs[i] for _, i in scored[:2]]


def check_partitions(model: Model, diags: Diagnostics) -> None:
    for task in model.spec.tasks:
        if task.partition is not None:
            _check_partition(model, task, task.partition, diags)
