"""Partition proofs: the subspaces of each task are pairwise disjoint and cover every
reading of the declared domains, in the arithmetic of the C that runs (IEEE double, or
single under --real float). Failures carry a witness reading.

Three methods, each exact in that arithmetic, the first that fits deciding:
- one real reading compared with constants: interval sweeps (intervals.py), a gap or an
  overlap counting only where it holds a machine number;
- finite domains (bool, bits, int ranges), while the product is small: every reading
  evaluated as the interpreter evaluates it (evaluate.py);
- anything else: z3's floating-point theory (solver.py).
Each named reading ranges over its machine domain (readings.py), independently of the
others. What a proof learnt is the task's TaskProof (proof.py), from which lowering
builds the C classifier. Every witness is evaluated with the interpreter's arithmetic
before it is printed; one that does not lie where the message says is a bug in reactc."""

from __future__ import annotations

import itertools
import math
import random
from dataclasses import dataclass, field

from .. import ast as A
from ..diagnostics import Diagnostics, Note
from ..expr.arith import Value
from ..expr.builtins import FUNCTIONS
from ..expr.consteval import ConstError, NotConstant, evaluate
from ..expr.literals import next_real, to_real
from . import intervals as iv
from . import unfold
from .evaluate import Evaluator, namespace, python_text
from .model import Model
from .proof import Proof, TaskProof, Witness
from .readings import Reading, as_read, readings_of
from .solver import Encoder, Query, Undecided, Unprovable, undecided_message
from .walk import children
from .witness import describe, nearest, number

ENUMERATION_LIMIT = 1 << 16      # readings
ENUMERATION_WORK = 4_000_000     # readings x predicates
TABLE_ROWS = 4096                # a decision table kept in the proof: at most this many readings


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


SAMPLE_WORK = 200_000  # readings x predicates tried before z3 is asked


def constants_in(model: Model, exprs: list[A.Expr]) -> list[float]:
    """The finite numbers the expressions name (literals, consts, constant parts)."""
    out: set[float] = set()
    todo = list(exprs)
    while todo:
        e = todo.pop()
        v = model.fold(e) if not isinstance(e, A.Number) else e.value
        if v is not None and not isinstance(v, bool) and math.isfinite(v):
            out.add(float(v))
        else:
            todo.extend(children(e))
    return sorted(out)


def _candidates(r: Reading, constants: list[float], real: str) -> list[Value]:
    """Values of a reading worth trying first: the plain ones, the domain's ends, and the
    predicates' constants with their neighbouring machine numbers."""
    if r.ty.kind == "bool":
        return [False, True]
    if r.ty.kind == "int":
        lo, hi = r.int_bounds(real)
        picks = [0, 1, -1, 2, lo, hi] + [int(f(c)) + d for c in constants if abs(c) < 9e18
                                            for f in (math.floor, math.ceil) for d in (-1, 0, 1)]
        return [v for v in dict.fromkeys(picks) if lo <= v <= hi and (r.represented(real) or as_read(v, real) == v)]
    lo, hi = r.real_bounds(real)
    picks = [0.0, 1.0, -1.0, 0.5, -0.5, 2.0]
    for c in constants:
        x = to_real(c, real)
        picks += [x, next_real(x, real, True), next_real(x, real, False), -x, x / 2, x * 2, x + 1, x - 1]
    picks += [lo, hi, next_real(lo, real, True), next_real(hi, real, False)]
    out = dict.fromkeys(to_real(v, real) for v in picks if not math.isnan(v))  # the plainest first
    return [v for v in out if lo <= v <= hi]


def samples(readings: dict[str, Reading], constants: list[float], real: str, n_preds: int):
    """Readings to evaluate before asking z3: every combination of the candidates, or as
    many of them as SAMPLE_WORK allows, drawn the same way every time."""
    keys = list(readings)
    pools = [_candidates(r, constants, real) for r in readings.values()]
    budget = max(1, SAMPLE_WORK // max(n_preds, 1))
    if math.prod(len(p) for p in pools) <= budget:
        for combo in itertools.product(*pools):
            yield dict(zip(keys, combo))
        return
    rng = random.Random(0)
    for _ in range(budget):
        yield {k: rng.choice(p) for k, p in zip(keys, pools)}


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
        d.overlaps[pair] = _plainer(ev, w, lambda h: h is not None and pair[0] in h and pair[1] in h)
    if d.gap is not None:
        d.gap = _plainer(ev, d.gap, lambda h: h == [])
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


def _plainer(ev: Evaluator, w: dict, same) -> dict:
    """The witness with each number replaced by a plainer one (0, 1, a decimal of fewer
    digits) where the interpreter's arithmetic still puts it where `same` says."""
    for key, r in ev.readings.items():
        v = w[key]
        if r.ty.kind == "bool":
            continue
        for guess in _plain_numbers(v, r.ty.kind):
            if guess == v and math.copysign(1.0, guess) == math.copysign(1.0, v):
                break  # nothing plainer holds: v is as plain as it gets
            trial = dict(w, **{key: guess})
            if _in_domain(r, guess, ev.real) and same(ev.holding(trial)):
                w = trial
                break
    return w


def _plain_numbers(v, kind: str):
    """Numbers a person would rather read than v, the plainest first: 0, 1, 0.5, powers
    of ten (of v's sign first), then v itself in fewer digits."""
    if kind == "int":
        yield from (c for c in (0, 1, -1, 2, -2, 10, -10, 100) if c != v)
        return
    sign = -1.0 if math.copysign(1.0, v) < 0 else 1.0
    yield from (0.0, sign, -sign, sign * 0.5, -sign * 0.5, sign * 2.0, -sign * 2.0)
    for k in sorted(range(-30, 31), key=abs):
        yield sign * 10.0 ** k
    if math.isfinite(v):
        for digits in range(1, 17):
            yield float(f"{v:.{digits}g}")


def _in_domain(r: Reading, v: Value, real: str) -> bool:
    if r.ty.kind == "real":
        lo, hi = r.real_bounds(real)
        return to_real(v, real) == v and lo <= v <= hi  # type: ignore[arg-type]
    lo, hi = r.int_bounds(real)
    return lo <= v <= hi  # type: ignore[operator]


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


def _seen_through(model: Model, part: A.Partition, preds: list[A.Expr]) -> Decision | None:
    """The proof again with the virtuals the predicates name unfolded into their
    definitions (computed from them, as each period computes them); None when there are
    none or it cannot be decided."""
    defs = unfold.definitions(model)
    names = unfold.mentions(model, preds, defs)
    if not names:
        return None
    try:
        return decide(model, part, preds, unfold.closure(model, names, defs))
    except Unprovable:
        return None


# ---- the check ----------------------------------------------------------------------

def _label(s: A.Subspace) -> str:
    return s.ident.name if s.ident is not None else "fault"


def _text(model: Model, d: Decision, names: list[str], values: dict) -> str:
    """The witness in the spec's terms, with each unfolded virtual's value beside it."""
    text = describe(model, d.readings, values, d.evaluator.real)
    if not names:
        return text
    parts = []
    for n in names:
        value = d.evaluator.value_of(n, values)
        bits = model.bits_definition(n)
        shown = (f"0b{int(value):0{len(bits.args)}b}" if bits is not None and not isinstance(value, str)
                 else number(value, d.evaluator.real))
        parts.append(f"{n} = {shown}")
    return f"{text} ({', '.join(parts)})"


def _verified(d: Decision, values: dict, inside: tuple[int, ...], text: str, task: str) -> None:
    """The witness lies where the message will say, in the interpreter's arithmetic: else
    the proof and the machine disagree, which is a bug in reactc, not in the spec."""
    held = d.evaluator.holding(values)
    ok = held == [] if not inside else held is not None and all(i in held for i in inside)
    if not ok:
        where = "in no subspace" if not inside else f"in subspaces {', '.join(str(i + 1) for i in inside)}"
        raise AssertionError(f"the {d.method} proof of task '{task}' gave the witness {text} as lying {where}, "
                             f"but the interpreter's arithmetic puts it in {held if held is not None else 'a fault'}")


def _prove(model: Model, task: A.Task, part: A.Partition, diags: Diagnostics) -> TaskProof:
    rules = list(part.subspaces)
    subs = [s for s in rules if not s.is_otherwise]
    otherwise = next((s for s in rules if s.is_otherwise), None)
    preds: list[A.Expr] = [s.pred for s in subs]  # type: ignore[misc]
    tp = TaskProof(task.name, tuple(rules), model.real)
    try:
        d = decide(model, part, preds)
        if d.fails(otherwise is not None):  # maybe only because the virtuals were taken as free
            again = _seen_through(model, part, preds)
            if again is not None:
                d, tp.classified = again, False
    except Unprovable as e:
        diags.error(e.node.span, e.message)
        tp.refusal = e.message
        return tp
    names = unfold.mentions(model, preds, unfold.definitions(model)) if d.unfolded else []
    index = {i: rules.index(s) for i, s in enumerate(subs)}
    for (i, j), w in d.overlaps.items():
        text = _text(model, d, names, w)
        _verified(d, w, (i, j), text, task.name)
        a, b = subs[i], subs[j]
        tp.overlaps[(index[i], index[j])] = Witness(w, text, (index[i], index[j]))
        diags.error(b.span, f"subspaces {_label(a)} and {_label(b)} overlap",
                    Note(f"witness: {text} lies in both"),
                    Note(f"{_label(a)} is here", a.span))
    if d.gap is not None:
        text = _text(model, d, names, d.gap)
        _verified(d, d.gap, (), text, task.name)
        tp.gap = Witness(d.gap, text)
    if d.gap is not None and otherwise is None:
        notes = [Note(f"witness: {tp.gap.text} lies in no subspace")]  # type: ignore[union-attr]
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
    tp.method, tp.readings, tp.unfolded, tp.empty, tp.evaluator = (
        d.method, d.readings, tuple(d.unfolded), frozenset(empty), d.evaluator)
    if len(d.readings) == 1:
        tp.reading = next(iter(d.readings))
    if tp.classified:
        _facts(tp, rules, subs, d)
    return tp


def _facts(tp: TaskProof, rules: list[A.Subspace], subs: list[A.Subspace], d: Decision) -> None:
    """The proof's sets and table, per subspace in source order (an otherwise gets what is left)."""
    if d.sets is not None:
        _, sets, left = d.sets
        by_sub = dict(zip(map(id, subs), sets))
        tp.sets = tuple(by_sub.get(id(r), left) for r in rules)
        tp.uncovered = iv.machine_pieces(left, tp.real)
    if d.table is not None and tp.reading is not None:
        other = next((i for i, r in enumerate(rules) if r.is_otherwise), None)
        index = {id(s): rules.index(s) for s in subs}
        by_value = {v: index[id(subs[j])] for v, j in d.table.items()}
        if other is not None:
            for v in d.readings[tp.reading].values(tp.real):
                by_value.setdefault(int(v), other)
        tp.table = by_value


def check_partitions(model: Model, diags: Diagnostics) -> None:
    proof = Proof(model.real)
    for task in model.spec.tasks:
        if task.partition is not None:
            proof.tasks[task.name] = _prove(model, task, task.partition, diags)
    model.proof = proof
