"""Partition proofs: the subspaces of each task are pairwise disjoint and cover every
reading of the declared domains. Failures carry a witness reading.

One real reading compared with constants is decided exactly by interval sweeps; finite
domains (bool, bits, int ranges) are enumerated while the product is small; anything
else goes to z3 (solver.py). Each named reading ranges over its whole declared domain,
independently of the others. What a proof learnt is kept in the model as the
partition's Classification, from which lowering builds the C classifier."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from fractions import Fraction
from typing import Callable

from .. import ast as A
from ..diagnostics import Diagnostics, Note
from ..expr.arith import Fault, runtime
from ..expr.consteval import ConstError, NotConstant, evaluate
from ..expr.pyexpr import PyExpr
from . import intervals as iv
from . import unfold
from .model import Classification, Model
from .solver import Z3, Unprovable
from .walk import children, subexprs
from .witness import Reading, describe, nearest, number

ENUMERATION_LIMIT = 1 << 16      # readings
ENUMERATION_WORK = 4_000_000     # readings x predicates
_NONLINEAR = {"sqrt", "sin", "cos", "tan", "atan2"}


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
                    raise Unprovable(x, f"the partition checker cannot reason about {x.func}() of a "
                                     "reading; compute it in a virtual and classify on that")
            elif isinstance(x, A.Name):
                sym = model.symbols.get(x.name)
                if sym is not None and sym.kind in ("receptor", "virtual", "param"):
                    out.setdefault(x.name, Reading(x.name, x.name, sym.ty))  # type: ignore[arg-type]
    return out


def _finite_constants(model: Model, preds: list[A.Expr]) -> None:
    """Every constant a predicate compares with is a finite number: an infinite or NaN one
    (1e308 * 10) leaves nothing for the proof to stand on, whichever method decides."""
    todo = list(preds)
    while todo:
        e = todo.pop()
        try:
            v = evaluate(e, model.constant)
        except NotConstant:  # it reads something: look at its parts
            todo.extend(children(e))
            continue
        except ConstError:
            continue  # reported by the type pass
        if isinstance(v, float) and not math.isfinite(v):
            raise Unprovable(e, f"this constant is {'NaN' if math.isnan(v) else 'infinite'}; "
                             "a partition predicate compares readings with finite numbers")


def _label(s: A.Subspace) -> str:
    return s.ident.name if s.ident is not None else "fault"


# ---- enumeration --------------------------------------------------------------------

class _Enumerator:
    def __init__(self, model: Model, readings: dict[str, Reading]):
        self.m, self.readings = model, readings
        self.args = {k: f"a{i}" for i, k in enumerate(readings)}
        self.ns = runtime()

    def _name(self, e: A.Expr) -> str:
        assert isinstance(e, A.Name)
        if e.name in self.args:
            return self.args[e.name]
        return repr(self.m.constant(e.name))

    def compile(self, pred: A.Expr) -> Callable[..., bool]:
        body = PyExpr(self.m.kind, self._name, lambda n: self.args["prev " + n]).expr(pred)
        src = f"lambda {', '.join(self.args.values()) or '_=None'}: {body}"
        return eval(src, dict(self.ns))  # noqa: S307 - source built from the checked AST

    def run(self, preds: list[A.Expr], conditions: list[A.Expr]):
        """(first overlap witness per pair, first gap witness, which subspaces are
        non-empty, and for one reading the subspace of each value or None). Readings
        where a condition fails are outside the domain."""
        fns = [self.compile(p) for p in preds]
        inside = [self.compile(c) for c in conditions]
        overlaps: dict[tuple[int, int], dict] = {}
        gap: dict = {}
        hit: dict[int, bool] = {}
        keys = list(self.readings)
        table: dict[int, int] | None = {} if len(keys) == 1 else None
        for combo in itertools.product(*(r.values() for r in self.readings.values())):
            try:
                if not all(f(*combo) for f in inside):
                    continue
            except Fault:
                continue
            holding: list[int] | None = []
            for i, f in enumerate(fns):
                try:
                    if f(*combo):
                        holding.append(i)  # type: ignore[union-attr]
                except Fault:
                    holding = None
                    break
            if holding is None:
                table = None  # a run-time fault for this reading, not a gap
                continue
            for i in holding:
                hit[i] = True
            if not holding and not gap:
                gap = dict(zip(keys, combo))
            for a, b in itertools.combinations(holding, 2):
                overlaps.setdefault((a, b), dict(zip(keys, combo)))
            if table is not None and holding:
                table[int(combo[0])] = holding[0]
        return overlaps, gap or None, [hit.get(i, False) for i in range(len(preds))], table


# ---- interval sweeps ------------------------------------------------------------------

def _by_intervals(model: Model, readings: dict[str, Reading], preds: list[A.Expr]):
    """One real reading compared with constants: decide by interval sweeps, or None."""
    if len(readings) != 1:
        return None
    (key, r), = readings.items()
    if r.ty.kind != "real" or r.previous:
        return None
    try:
        sets = [iv.pred_set(p, key, model.constant) for p in preds]
    except iv.NotIntervals:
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
    return overlaps, values_gap, [bool(s) for s in sets], (key, sets, gaps)


# ---- the check ----------------------------------------------------------------------

def _by_solver(model: Model, part: A.Partition, readings: dict[str, Reading], preds: list[A.Expr],
               conditions: list[A.Expr]):
    zs = Z3(model, readings, part)
    zs.domain.extend(zs.expr(c) for c in conditions)
    conds = [zs.expr(p) for p in preds]
    overlaps = {}
    if len(conds) >= 2:
        w = zs.solve(zs.z3.AtLeast(*conds, 2))
        if w is not None:
            holding = [i for i, c in enumerate(conds) if zs.holds(c, w)]
            overlaps[(holding[0], holding[1])] = w
    values_gap = zs.solve(zs.z3.Not(zs.z3.Or(*conds))) if conds else {}
    if values_gap == {} and not readings:
        values_gap = None
    return overlaps, values_gap, zs.satisfiable_each(conds)


@dataclass
class _Decision:
    """What one way of proving a partition found."""

    readings: dict[str, Reading]
    overlaps: dict[tuple[int, int], dict]
    gap: dict | None
    non_empty: list[bool]
    swept: tuple | None = None
    table: dict[int, int] | None = None

    def fails(self, has_otherwise: bool) -> bool:
        return bool(self.overlaps) or (self.gap is not None and not has_otherwise)


def _decide(model: Model, part: A.Partition, preds: list[A.Expr], conditions: list[A.Expr]) -> _Decision:
    """Prove preds disjoint and complete over their readings' domains (where every
    condition holds): by interval sweeps, enumeration or z3, whichever fits first."""
    _finite_constants(model, preds + conditions)
    readings = _readings(model, preds + conditions)
    finite = all(r.finite for r in readings.values())
    size = math.prod(r.size for r in readings.values()) if finite else 0
    solved = None if conditions else _by_intervals(model, readings, preds)
    if solved is not None:
        overlaps, gap, non_empty, swept = solved
        return _Decision(readings, overlaps, gap, non_empty, swept=swept)
    if finite and size <= ENUMERATION_LIMIT and size * max(len(preds), 1) <= ENUMERATION_WORK:
        overlaps, gap, non_empty, table = _Enumerator(model, readings).run(preds, conditions)
        return _Decision(readings, overlaps, gap, non_empty, table=table)
    return _Decision(readings, *_by_solver(model, part, readings, preds, conditions))


def _seen_through(model: Model, part: A.Partition, preds: list[A.Expr]) -> tuple[_Decision, list[str]] | None:
    """The proof again with the virtuals the predicates name unfolded into their
    definitions, and those virtuals; None when there are none or it cannot be decided."""
    defs = unfold.definitions(model)
    names = unfold.mentions(model, preds, defs)
    if not names:
        return None
    u = unfold.Unfolder(model, defs)
    seen = [u.expr(p) for p in preds]
    try:
        return _decide(model, part, seen, u.conditions), names
    except Unprovable:
        return None


def _virtual_values(model: Model, decision: _Decision, names: list[str], witness: dict) -> str:
    """`(close = 0, gap = 2.9)`: the unfolded virtuals at a witness given in receptors."""
    en = _Enumerator(model, decision.readings)
    u = unfold.Unfolder(model, unfold.definitions(model))
    args = [float(witness[k]) if isinstance(witness[k], Fraction) else witness[k] for k in decision.readings]
    parts = []
    for n in names:
        try:
            value = en.compile(u.virtual(n))(*args)
        except Fault as e:
            value = e.reason
        bits = model.bits_definition(n)
        shown = f"0b{int(value):0{len(bits.args)}b}" if bits is not None else number(value)
        parts.append(f"{n} = {shown}")
    return f" ({', '.join(parts)})"


def _check_partition(model: Model, task: A.Task, part: A.Partition, diags: Diagnostics) -> None:
    rules = list(part.subspaces)
    subs = [s for s in rules if not s.is_otherwise]
    otherwise = next((s for s in rules if s.is_otherwise), None)
    preds: list[A.Expr] = [s.pred for s in subs]  # type: ignore[misc]
    through: list[str] = []
    try:
        d = _decide(model, part, preds, [])
    except Unprovable as e:
        diags.error(e.node.span, e.message)
        return
    classified = True
    if d.fails(otherwise is not None):  # maybe only because the virtuals were taken as free
        again = _seen_through(model, part, preds)
        if again is not None:
            (d, through), classified = again, False

    def witness(w: dict) -> str:
        return describe(model, d.readings, w) + (_virtual_values(model, d, through, w) if through else "")

    for (i, j), w in d.overlaps.items():
        a, b = subs[i], subs[j]
        diags.error(b.span, f"subspaces {_label(a)} and {_label(b)} overlap",
                    Note(f"witness: {witness(w)} lies in both"),
                    Note(f"{_label(a)} is here", a.span))
    if d.gap is not None and otherwise is None:
        notes = [Note(f"witness: {witness(d.gap)} lies in no subspace")]
        for s in nearest(model, subs, d.readings, d.gap):
            notes.append(Note(f"nearest subspace: {_label(s)}", s.span))
        notes.append(Note("add a subspace for it, or a catch-all 'NAME: otherwise -> REACTION'"))
        diags.error(part.span, f"the partition of task '{task.name}' does not cover every reading", *notes)
    empty = set()
    for s, ok in zip(subs, d.non_empty):
        if not ok:
            diags.warning(s.span, f"subspace {_label(s)} can never hold over the declared domains")
            empty.add(rules.index(s))
    if otherwise is not None and d.gap is None:
        diags.warning(otherwise.span, f"'otherwise' subspace {_label(otherwise)} is empty: "
                      "the other subspaces already cover every reading")
        empty.add(rules.index(otherwise))
    if classified:
        model.classifications[task.name] = _classification(rules, subs, empty, d.readings, d.swept, d.table)
    else:  # proven over the receptors: the C tests the predicates themselves, in order
        model.classifications[task.name] = Classification(tuple(rules), frozenset(empty))


def _classification(rules, subs, empty, readings, swept, table) -> Classification:
    """The proof's facts, per subspace in source order (an otherwise gets what is left)."""
    reading = next(iter(readings)) if len(readings) == 1 else None
    intervals = None
    if swept is not None:
        _, sets, left = swept
        by_sub = dict(zip(map(id, subs), sets))
        intervals = tuple(by_sub.get(id(r), left) for r in rules)
    if table is not None:
        other = next((i for i, r in enumerate(rules) if r.is_otherwise), None)
        index = {id(s): rules.index(s) for s in subs}
        r = readings[reading]  # type: ignore[index]
        by_value = {v: index[id(subs[j])] for v, j in table.items()}
        if other is not None:
            for v in r.values():
                by_value.setdefault(int(v), other)
        table = by_value
    return Classification(tuple(rules), frozenset(empty), reading, intervals, table)


def check_partitions(model: Model, diags: Diagnostics) -> None:
    for task in model.spec.tasks:
        if task.partition is not None:
            _check_partition(model, task, task.partition, diags)
