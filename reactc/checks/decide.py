"""The three ways of proving a partition, each exact in the machine's arithmetic, the first
that fits deciding: interval sweeps of one real reading compared with constants, every
reading of small finite domains evaluated as the interpreter evaluates it, and z3's
floating-point theory (after the candidate readings) for the rest."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

from .. import ast as A
from ..expr.builtins import FUNCTIONS
from ..expr.consteval import ConstError, NotConstant, evaluate
from . import intervals as iv
from .candidates import constants_in, plainer, samples
from .evaluate import Evaluator, namespace, python_text
from .model import Model
from .readings import Reading, readings_of
from .solver import Encoder, Query, Undecided, Unprovable, undecided_message
from .walk import children

ENUMERATION_LIMIT = 1 << 16      # readings
ENUMERATION_WORK = 4_000_000     # readings x predicates


def refuse_unprovable(call: A.Call) -> None:
    """A function of readings that no proof can follow in machine arithmetic."""
    fn = FUNCTIONS.get(call.func)
    if fn is not None and fn.refusal is not None:
        raise Unprovable(call, fn.refusal)


def finite_constants(model: Model, preds: list[A.Expr]) -> None:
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


def compared_constant(model: Model, op: str, side: A.Expr, real: str) -> float:
    """The value the C compares a real reading with in `x op side`: in double the side's
    value; in float, for < <= > >= with a side of consts, its exact double value (the C's
    cut at a single keeps the comparison exact), else the side computed in float."""
    try:
        value = evaluate(side, model.constant)
    except (NotConstant, ConstError):
        raise iv.NotIntervals() from None
    if isinstance(value, bool):
        raise iv.NotIntervals()
    if real == "double" or (op not in ("==", "!=") and model.fold(side) is not None):
        return float(value)
    return float(eval(python_text(model, side, real), namespace(model, real)))  # noqa: S307 - printed from the checked AST


# ---- what a method found ---------------------------------------------------------------

@dataclass
class Decision:
    """What one way of proving a partition found; indices are into the predicates."""

    method: str
    readings: dict[str, Reading]
    unfolded: list[str]
    evaluator: Evaluator
    overlaps: dict[tuple[int, int], dict] = field(default_factory=dict)
    gap: dict | None = None
    non_empty: list[bool] = field(default_factory=list)
    sets: tuple | None = None  # (key, per-predicate sets, what is left)
    table: dict[int, int] | None = None

    def fails(self, has_otherwise: bool) -> bool:
        return bool(self.overlaps) or (self.gap is not None and not has_otherwise)


def _domain(r: Reading, real: str) -> iv.Set:
    lo, hi = r.real_bounds(real)
    return [iv.Piece(lo, False, hi, False)]


def _by_intervals(model: Model, readings: dict[str, Reading], preds: list[A.Expr], ev: Evaluator,
                  real: str) -> Decision | None:
    """One real reading compared with constants: decide by interval sweeps, or None."""
    if len(readings) != 1:
        return None
    (key, r), = readings.items()
    if r.ty.kind != "real" or r.previous:
        return None
    try:
        sets = [iv.pred_set(p, key, lambda op, side: compared_constant(model, op, side, real)) for p in preds]
    except iv.NotIntervals:
        return None
    domain = _domain(r, real)
    sets = [iv.intersect(s, domain) for s in sets]
    d = Decision("intervals", readings, [], ev)
    hit = iv.first_overlap(sets, real)
    if hit is not None:
        i, j, x = hit
        d.overlaps[(i, j)] = {key: x}
    covered: iv.Set = []
    for s in sets:
        covered = iv.union(covered, s)
    left = iv.complement(covered, domain)
    gaps = iv.machine_pieces(left, real)
    if gaps:
        d.gap = {key: gaps[0].machine_point(real)}
    d.non_empty = [bool(iv.machine_pieces(s, real)) for s in sets]
    d.sets = (key, sets, left)
    return d


def _by_enumeration(readings: dict[str, Reading], preds: list[A.Expr], ev: Evaluator, unfolded: list[str],
                    real: str) -> Decision:
    d = Decision("enumeration", readings, unfolded, ev)
    keys = list(readings)
    hit = [False] * len(preds)
    table: dict[int, int] | None = {} if len(keys) == 1 else None
    for combo in itertools.product(*(r.values(real) for r in readings.values())):
        values = dict(zip(keys, combo))
        holding = ev.holding(values)
        if holding is None:
            table = None  # a fault reading for this value, not a gap: the C tests the predicates
            continue
        for i in holding:
            hit[i] = True
        if not holding and d.gap is None:
            d.gap = values
        for a, b in itertools.combinations(holding, 2):
            d.overlaps.setdefault((a, b), values)
        if table is not None and holding:
            table[int(combo[0])] = holding[0]
    d.non_empty, d.table = hit, table
    return d


def _by_solver(model: Model, where: A.Node, readings: dict[str, Reading], preds: list[A.Expr], ev: Evaluator,
               unfolded: list[str], real: str) -> Decision:
    """z3 decides what evaluating the candidate readings (samples) did not: a reading the
    interpreter's arithmetic puts in two subspaces, in none, or in a subspace is an answer
    by itself; only where none was found is z3 asked to prove there is none."""
    d = Decision("solver", readings, unfolded, ev)
    hit = [False] * len(preds)
    defs = [v.expr for v in model.virtual_order if v.name in unfolded]
    for values in samples(readings, constants_in(model, preds + defs), real, len(preds)):
        held = ev.holding(values)
        if held is None:
            continue
        for i in held:
            hit[i] = True
        if len(held) >= 2 and not d.overlaps:
            d.overlaps[(held[0], held[1])] = values
        if not held and d.gap is None:
            d.gap = values
    enc = Encoder(model, readings, unfolded, real)
    conds = [enc.expr(p) for p in preds]
    no_fault = [f"(not {c.fault})" for c in conds if c.fault is not None] + [f"(not {f})" for f in enc.faults]
    base = enc.domain + enc.checked(preds) + no_fault
    terms = [c.term for c in conds]
    joined = " ".join(terms)
    formulas = terms + [f"((_ at-least 2) {joined})" if len(terms) >= 2 else "false",
                        f"(not (or {joined}))" if len(terms) >= 2 else f"(not {terms[0]})" if terms else "true"]
    q = Query(enc, base, formulas, where)
    labels = [s.ident.name if s.ident is not None else "?" for s in _subspaces_of(where)]
    try:
        if len(terms) >= 2 and not d.overlaps:
            w = q.ask("whether two subspaces overlap", q.formulas[-2])
            if w is not None:
                held = _agreed(ev, w, lambda h: h is not None and len(h) >= 2, "in two subspaces")
                d.overlaps[(held[0], held[1])] = w
        if d.gap is None:
            w = q.ask("whether a reading lies in no subspace", q.formulas[-1])
            if w is not None:
                _agreed(ev, w, lambda h: h == [], "in no subspace")
                d.gap = w
        for i, f in enumerate(q.formulas[:len(terms)]):
            if not hit[i]:
                what = f"whether subspace {labels[i] if i < len(labels) else i + 1} can hold"
                hit[i] = q.ask(what, f) is not None
    except Undecided as e:
        raise Unprovable(where, undecided_message(e.what)) from None
    for pair, w in list(d.overlaps.items()):
        d.overlaps[pair] = plainer(ev, w, lambda h: h is not None and pair[0] in h and pair[1] in h)
    if d.gap is not None:
        d.gap = plainer(ev, d.gap, lambda h: h == [])
    d.non_empty = hit
    return d


def _subspaces_of(where: A.Node) -> list[A.Subspace]:
    """The subspaces with a predicate, in order, of the partition a proof is about."""
    if isinstance(where, A.Partition):
        return [s for s in where.subspaces if not s.is_otherwise]
    return []


def _agreed(ev: Evaluator, w: dict, same, where: str) -> list[int]:
    """z3's reading, evaluated as the interpreter evaluates it, lies where z3 says: else
    the encoding and the machine disagree, a bug in reactc."""
    held = ev.holding(w)
    if not same(held):
        raise AssertionError(f"z3 found the reading {w} {where}, but the interpreter's arithmetic puts it in "
                             f"{held if held is not None else 'a fault'}: the floating-point encoding is wrong")
    return held  # type: ignore[return-value]


def decide(model: Model, where: A.Node, preds: list[A.Expr], unfolded: list[str] = (),  # type: ignore[assignment]
           real: str | None = None) -> Decision:
    """Prove preds disjoint and complete over their readings' machine domains, with the
    virtuals `unfolded` computed from their definitions: by interval sweeps, enumeration
    or z3, whichever fits first."""
    real = real or model.real
    defs = [v.expr for v in model.virtual_order if v.name in unfolded]
    finite_constants(model, preds + defs)
    readings = {k: r for k, r in readings_of(model, preds + defs, refuse_unprovable).items() if k not in unfolded}
    ev = Evaluator(model, preds, readings, list(unfolded), real)
    if not unfolded:
        swept = _by_intervals(model, readings, preds, ev, real)
        if swept is not None:
            return swept
    finite = all(r.finite for r in readings.values())
    size = math.prod(r.size for r in readings.values()) if finite else 0
    if finite and size <= ENUMERATION_LIMIT and size * max(len(preds), 1) <= ENUMERATION_WORK:
        return _by_enumeration(readings, preds, ev, list(unfolded), real)
    return _by_solver(model, where, readings, preds, ev, list(unfolded), real)
