"""Refinement proofs, the paper's incremental design method made checkable: NEW's
partition of a task refines OLD's when every NEW subspace lies inside exactly one OLD
subspace, over the readings the two specs share (virtuals unfolded into them, so NEW may
classify on virtuals OLD never had). A NEW subspace that meets two OLD ones, or none, is
an error at that subspace with a witness reading for each."""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

from .. import ast as A
from ..diagnostics import Diagnostics, Note
from ..expr.arith import Fault
from . import unfold
from .model import BOOL, Model
from .partition import ENUMERATION_LIMIT, _Enumerator, _readings
from .solver import Z3, Unprovable
from .witness import Reading, describe


@dataclass
class TaskRefinement:
    """One task's verdict: for each OLD subspace, the NEW subspaces inside it."""

    task: str
    inside: dict[str, list[str]] = field(default_factory=dict)
    refines: bool = True


def _predicates(model: Model, part: A.Partition) -> tuple[list[A.Subspace], list[A.Expr], list[A.Expr]]:
    """The subspaces, their predicates (an otherwise as the negation of the others) with
    the virtuals unfolded, and the conditions their declared ranges add."""
    subs = list(part.subspaces)
    named = [s.pred for s in subs if s.pred is not None]
    u = unfold.Unfolder(model, unfold.definitions(model))
    preds = []
    for s in subs:
        if s.pred is not None:
            preds.append(u.expr(s.pred))
            continue
        anyone: A.Expr = A.BoolLit(s.span, False)
        model.types[anyone] = BOOL
        for p in named:
            anyone = A.Binary(s.span, "or", anyone, u.expr(p))  # type: ignore[arg-type]
            model.types[anyone] = BOOL
        none = A.Unary(s.span, "not", anyone)
        model.types[none] = BOOL
        preds.append(none)
    return subs, preds, u.conditions


def _label(s: A.Subspace) -> str:
    return s.ident.name if s.ident is not None else "fault"


class _Meets:
    """Which OLD subspaces each NEW subspace meets, with a witness reading for each pair
    (None for 'in no OLD subspace')."""

    def __init__(self, new: Model, old: Model, part: A.Partition, new_preds, old_preds, conditions):
        self.readings: dict[str, Reading] = {**_readings(old, old_preds[1]), **_readings(new, new_preds)}
        self.meets: dict[int, dict[int | None, dict]] = {i: {} for i in range(len(new_preds))}
        finite = all(r.finite for r in self.readings.values())
        size = math.prod(r.size for r in self.readings.values()) if finite else 0
        if finite and size <= ENUMERATION_LIMIT:
            self._enumerate(new, old, new_preds, old_preds, conditions)
        else:
            self._solve(new, old, part, new_preds, old_preds, conditions)

    def _enumerate(self, new, old, new_preds, old_preds, conditions) -> None:
        en_new, en_old = _Enumerator(new, self.readings), _Enumerator(old, self.readings)
        fn_new = [en_new.compile(p) for p in new_preds]
        fn_old = [en_old.compile(p) for p in old_preds[1]]
        inside = [en.compile(c) for en, c in conditions(en_new, en_old)]
        keys = list(self.readings)
        for combo in itertools.product(*(r.values() for r in self.readings.values())):
            try:
                if not all(f(*combo) for f in inside):
                    continue
                held_new = [i for i, f in enumerate(fn_new) if f(*combo)]
                held_old = [j for j, f in enumerate(fn_old) if f(*combo)]
            except Fault:
                continue  # a fault reading for one of them: never classified
            for i in held_new:
                for j in held_old or [None]:
                    self.meets[i].setdefault(j, dict(zip(keys, combo)))

    def _solve(self, new, old, part, new_preds, old_preds, conditions) -> None:
        zn = Z3(new, self.readings, part)
        zo = zn.with_model(old)
        for enc, c in conditions(zn, zo):
            zn.domain.append(enc.expr(c))
        cn = [zn.expr(p) for p in new_preds]
        co = [zo.expr(p) for p in old_preds[1]]
        for i, c in enumerate(cn):
            for j, o in enumerate(co):
                w = zn.solve(c, o)
                if w is not None:
                    self.meets[i][j] = w
            w = zn.solve(c, zn.z3.Not(zn.z3.Or(*co)) if co else zn.z3.BoolVal(True, zn.ctx))
            if w is not None:
                self.meets[i][None] = w


def refine(old: Model, new: Model, old_path: str, diags: Diagnostics) -> list[TaskRefinement]:
    """Prove, task by task, that NEW's partitions refine OLD's; failures go to diags (at
    NEW's subspaces). Only tasks that both specs have, each with a partition, are compared."""
    out = []
    for task in new.spec.tasks:
        old_task = old.task(task.name)
        if task.partition is None or old_task is None or old_task.partition is None:
            continue
        new_subs, new_preds, new_cond = _predicates(new, task.partition)
        old_subs, old_preds, old_cond = _predicates(old, old_task.partition)

        def conditions(for_new, for_old):
            return [(for_new, c) for c in new_cond] + [(for_old, c) for c in old_cond]

        verdict = TaskRefinement(task.name)
        try:
            meets = _Meets(new, old, task.partition, new_preds, (old_subs, old_preds), conditions)
        except Unprovable as e:
            diags.error(e.node.span, f"cannot decide the refinement of task '{task.name}': {e.message}")
            verdict.refines = False
            out.append(verdict)
            continue
        for i, s in enumerate(new_subs):
            where = meets.meets[i]
            olds = [j for j in where if j is not None]
            if len(olds) == 1 and None not in where:
                verdict.inside.setdefault(_label(old_subs[olds[0]]), []).append(_label(s))
                continue
            if not where:
                continue  # a NEW subspace that can never hold refines anything
            verdict.refines = False
            notes = []
            for j, w in where.items():
                text = describe(new, meets.readings, w)
                if j is None:
                    notes.append(Note(f"witness: {text} lies in {_label(s)} and in no subspace of OLD"))
                else:
                    o = old_subs[j]
                    notes.append(Note(f"witness: {text} lies in {_label(s)} and in OLD's {_label(o)} "
                                      f"({old_path}:{o.span.line}:{o.span.col})"))
            what = "meets more than one subspace" if len(olds) > 1 else "is not inside a subspace"
            diags.error(s.span, f"subspace {_label(s)} of task '{task.name}' {what} of the old "
                        "partition, so the new partition does not refine it", *notes)
        out.append(verdict)
    return out


def mapping_text(r: TaskRefinement) -> str:
    """`grasp: V01, V10, V11 refine V1; V00 refines V00`."""
    parts = []
    for old, news in r.inside.items():
        parts.append(f"{', '.join(news)} {'refines' if len(news) == 1 else 'refine'} {old}")
    return f"{r.task}: {'; '.join(parts)}" if parts else f"{r.task}: (no subspace can hold)"
