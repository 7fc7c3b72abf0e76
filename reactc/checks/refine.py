"""Refinement proofs, the paper's incremental design method made checkable: NEW's
partition of a task refines OLD's when every reading NEW classifies into a subspace,
OLD classifies into one subspace, the same for all of them: every NEW subspace lies
inside exactly one OLD subspace. The readings are those the two specs share, with every
virtual that can be unfolded computed from its definition (so NEW may classify on
virtuals OLD never had), in the arithmetic of the C (double, or single under --real
float), as the partition proofs are. A reading that OLD calls a fault lies in no OLD
subspace; one that NEW calls a fault is not classified by NEW, so it does not count.

A NEW subspace that meets two OLD ones, or none, is an error at that subspace with a
witness reading for each. A reading whose type or domain differs between the two specs
makes the partitions incomparable: an error at NEW's declaration that names the change."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

from .. import ast as A
from ..diagnostics import Diagnostics, Note
from . import unfold
from .evaluate import Evaluator
from .model import BOOL, Model
from .candidates import constants_in, samples
from .decide import ENUMERATION_LIMIT, finite_constants, refuse_unprovable
from .readings import Reading, readings_of
from .solver import Encoder, Query, Undecided, Unprovable, undecided_message
from .walk import names_in
from .witness import describe


@dataclass
class TaskRefinement:
    """One task's verdict: for each OLD subspace, the NEW subspaces inside it."""

    task: str
    inside: dict[str, list[str]] = field(default_factory=dict)
    refines: bool = True


def _predicates(model: Model, part: A.Partition) -> tuple[list[A.Subspace], list[A.Expr]]:
    """The subspaces and their predicates, an otherwise as the negation of the others."""
    subs = list(part.subspaces)
    named = [s.pred for s in subs if s.pred is not None]
    preds = []
    for s in subs:
        if s.pred is not None:
            preds.append(s.pred)
            continue
        anyone: A.Expr = A.BoolLit(s.span, False)
        model.types[anyone] = BOOL
        for p in named:
            anyone = A.Binary(s.span, "or", anyone, p)  # type: ignore[arg-type]
            model.types[anyone] = BOOL
        none = A.Unary(s.span, "not", anyone)
        model.types[none] = BOOL
        preds.append(none)
    return subs, preds


def _unfolded(model: Model, preds: list[A.Expr]) -> list[str]:
    """Every virtual the predicates read that can be computed from the readings."""
    defs = unfold.definitions(model)
    named = [n.name for p in preds for n in names_in(p) if isinstance(n, A.Name) and n.name in defs]
    return unfold.closure(model, named, defs)


def _label(s: A.Subspace) -> str:
    return s.ident.name if s.ident is not None else "fault"


class _Side:
    """One spec's partition of the task over the shared readings."""

    def __init__(self, model: Model, part: A.Partition):
        self.m = model
        self.subs, self.preds = _predicates(model, part)
        self.unfolded = _unfolded(model, self.preds)
        defs = [v.expr for v in model.virtual_order if v.name in self.unfolded]
        finite_constants(model, self.preds + defs)
        self.defs = defs
        self.readings = {k: r for k, r in readings_of(model, self.preds + defs, refuse_unprovable).items()
                         if k not in self.unfolded}


class _Meets:
    """Which OLD subspaces each NEW subspace meets, with a witness reading for each pair
    (None for 'in no OLD subspace')."""

    def __init__(self, new: _Side, old: _Side, part: A.Partition, real: str):
        self.readings: dict[str, Reading] = {**old.readings, **new.readings}
        self.new, self.old, self.real = new, old, real
        self.ev_new = Evaluator(new.m, new.preds, self.readings, new.unfolded, real)
        self.ev_old = Evaluator(old.m, old.preds, self.readings, old.unfolded, real)
        self.meets: dict[int, dict[int | None, dict]] = {i: {} for i in range(len(new.preds))}
        finite = all(r.finite for r in self.readings.values())
        size = math.prod(r.size for r in self.readings.values()) if finite else 0
        if finite and size <= ENUMERATION_LIMIT:
            self._note_all(itertools.product(*(r.values(real) for r in self.readings.values())))
        else:
            self._sample()
            self._solve(part)

    def _note(self, values: dict) -> None:
        held_new = self.ev_new.holding(values)
        if held_new is None:
            return  # a fault reading for NEW: it classifies nothing there
        held_old = self.ev_old.holding(values) or [None]  # a fault for OLD: in no OLD subspace
        for i in held_new:
            for j in held_old:
                self.meets[i].setdefault(j, values)

    def _note_all(self, combos) -> None:
        keys = list(self.readings)
        for combo in combos:
            self._note(dict(zip(keys, combo)))

    def _sample(self) -> None:
        constants = constants_in(self.new.m, self.new.preds + self.new.defs)
        constants += constants_in(self.old.m, self.old.preds + self.old.defs)
        for values in samples(self.readings, constants, self.real, len(self.new.preds) + len(self.old.preds)):
            self._note(values)

    def _solve(self, part: A.Partition) -> None:
        en = Encoder(self.new.m, self.readings, self.new.unfolded, self.real)
        eo = Encoder(self.old.m, self.readings, self.old.unfolded, self.real, share=en)
        cn = [en.expr(p) for p in self.new.preds]
        co = [eo.expr(p) for p in self.old.preds]
        new_ok = en.domain + en.checked(self.new.preds) + [f"(not {f})" for f in en.faults] + [
            f"(not {c.fault})" for c in cn if c.fault is not None]
        old_fault = eo.faults + [c.fault for c in co if c.fault is not None] + [
            f"(not {c})" for c in eo.checked(self.old.preds)]
        old_ok = f"(not (or false {' '.join(old_fault)}))"
        in_old = [f"(and {old_ok} {c.term})" for c in co]
        outside = f"(not (and {old_ok} (or false {' '.join(c.term for c in co)})))"
        formulas = [c.term for c in cn] + in_old + [outside]
        q = Query(en, new_ok, formulas, part)
        n = len(cn)
        try:
            for i in range(n):
                for j in range(len(co)):
                    if j not in self.meets[i]:
                        self._ask(q, f"whether NEW's {_label(self.new.subs[i])} meets OLD's "
                                  f"{_label(self.old.subs[j])}", i, j, q.formulas[i], q.formulas[n + j])
                if None not in self.meets[i]:
                    self._ask(q, f"whether NEW's {_label(self.new.subs[i])} leaves OLD's subspaces", i, None,
                              q.formulas[i], q.formulas[-1])
        except Undecided as e:
            raise Unprovable(part, undecided_message(e.what)) from None

    def _ask(self, q: Query, what: str, i: int, j: int | None, *formulas) -> None:
        w = q.ask(what, *formulas)
        if w is None:
            return
        held_new, held_old = self.ev_new.holding(w), self.ev_old.holding(w)
        if held_new is None or i not in held_new or (j is None and held_old) or (
                j is not None and (held_old is None or j not in held_old)):
            raise AssertionError(f"z3 found the reading {w} for {what}, but the interpreter's arithmetic puts it "
                                 f"in NEW's {held_new} and OLD's {held_old}: the encoding is wrong")
        self.meets[i][j] = w


def _changed(old: Model, new: Model, readings: dict[str, Reading]) -> list[tuple[str, A.Node, A.Node]]:
    """The readings whose type or domain differs: (what changed, NEW's and OLD's declaration)."""
    out = []
    for key, r in readings.items():
        if r.previous:
            continue
        a, b = old.symbols.get(r.name), new.symbols.get(r.name)
        if a is None or b is None:
            continue
        if a.kind != b.kind or a.ty != b.ty:
            what = (f"{b.kind} {r.name} is {b.kind} {b.ty} here but {a.kind} {a.ty} in OLD" if a.kind != b.kind
                    else f"{b.kind} {r.name} is {b.ty} here but {a.ty} in OLD")
            out.append((what, b.decl, a.decl))
    return out


def refine(old: Model, new: Model, old_path: str, diags: Diagnostics) -> list[TaskRefinement]:
    """Prove, task by task, that NEW's partitions refine OLD's; failures go to diags (at
    NEW's subspaces, or at NEW's declaration of a reading whose type or domain changed).
    Only tasks that both specs have, each with a partition, are compared."""
    out = []
    for task in new.spec.tasks:
        old_task = old.task(task.name)
        if task.partition is None or old_task is None or old_task.partition is None:
            continue
        verdict = TaskRefinement(task.name)
        out.append(verdict)
        try:
            new_side, old_side = _Side(new, task.partition), _Side(old, old_task.partition)
            changes = _changed(old, new, {**old_side.readings, **new_side.readings})
            if changes:
                verdict.refines = False
                for what, here, there in changes:
                    span = getattr(here, "ident", here).span
                    diags.error(span, f"task '{task.name}' cannot refine OLD's: {what}, so the partitions "
                                "classify different readings",
                                Note(f"OLD declares it at {old_path}:{there.span.line}:{there.span.col}"))
                continue
            meets = _Meets(new_side, old_side, task.partition, new.real)
        except Unprovable as e:
            diags.error(e.node.span, f"cannot decide the refinement of task '{task.name}': {e.message}")
            verdict.refines = False
            continue
        _verdict(verdict, meets, new_side, old_side, old_path, diags)
    return out


def _verdict(verdict: TaskRefinement, meets: _Meets, new: _Side, old: _Side, old_path: str,
             diags: Diagnostics) -> None:
    task = verdict.task
    for i, s in enumerate(new.subs):
        where = meets.meets[i]
        olds = [j for j in where if j is not None]
        if len(olds) == 1 and None not in where:
            verdict.inside.setdefault(_label(old.subs[olds[0]]), []).append(_label(s))
            continue
        if not where:
            continue  # a NEW subspace that can never hold refines anything
        verdict.refines = False
        notes = []
        for j, w in sorted(where.items(), key=lambda kv: (kv[0] is None, kv[0] or 0)):
            text = describe(new.m, meets.readings, w, meets.real)
            if j is None:
                notes.append(Note(f"witness: {text} lies in {_label(s)} and in no subspace of OLD"))
            else:
                o = old.subs[j]
                notes.append(Note(f"witness: {text} lies in {_label(s)} and in OLD's {_label(o)} "
                                  f"({old_path}:{o.span.line}:{o.span.col})"))
        what = "meets more than one subspace" if len(olds) > 1 else "is not inside a subspace"
        diags.error(s.span, f"subspace {_label(s)} of task '{task}' {what} of the old "
                    "partition, so the new partition does not refine it", *notes)


def mapping_text(r: TaskRefinement) -> str:
    """`grasp: V01, V10, V11 refine V1; V00 refines V00`."""
    parts = []
    for old, news in r.inside.items():
        parts.append(f"{', '.join(news)} {'refines' if len(news) == 1 else 'refine'} {old}")
    return f"{r.task}: {'; '.join(parts)}" if parts else f"{r.task}: (no subspace can hold)"
