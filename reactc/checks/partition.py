"""Partition proofs: the subspaces of each task are pairwise disjoint and cover every
reading of the declared domains, in the arithmetic of the C that runs (IEEE double, or
single under --real float). Failures carry a witness reading.

Three methods, each exact in that arithmetic, the first that fits deciding (decide.py):
- one real reading compared with constants: interval sweeps (intervals.py), a gap or an
  overlap counting only where it holds a machine number;
- finite domains (bool, bits, int ranges), while the product is small: every reading
  evaluated as the interpreter evaluates it (evaluate.py);
- anything else: z3's floating-point theory (solver.py), after the candidate readings
  (candidates.py).
Each named reading ranges over its machine domain (readings.py), independently of the
others. What a proof learnt is the task's TaskProof (proof.py), from which lowering
builds the C classifier. Every witness is evaluated with the interpreter's arithmetic
before it is printed; one that does not lie where the message says is a bug in reactc."""

from __future__ import annotations

from .. import ast as A
from ..diagnostics import Diagnostics, Note
from . import intervals as iv
from . import unfold
from .decide import Decision, decide
from .model import Model
from .proof import Proof, TaskProof, Witness
from .solver import Unprovable
from .witness import describe, nearest, number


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
