"""What `reactc refine` reports beside the proof (checks/refine.py): how the spec's
structure changed (tasks and reactions added, removed or rewritten), and whether the
controller changed only the way the paper says refinement changes one: "new reaction
procedures are supplied and new case statements are added to the switch" (compared on
the two IRs, which are what the templates print)."""

from __future__ import annotations

import dataclasses
import re

from . import ast as A
from . import ir
from .checks.model import Model


def _text(source: str, node: A.Node) -> str:
    """A node's source text with comments dropped and blanks collapsed, for comparing."""
    lines = source.split("\n")[node.span.line - 1: node.span.end_line]
    if lines:
        lines[-1] = lines[-1][: node.span.end_col - 1] if node.span.line != node.span.end_line else \
            lines[-1][node.span.col - 1: node.span.end_col - 1]
        if node.span.line != node.span.end_line:
            lines[0] = lines[0][node.span.col - 1:]
    text = re.sub(r"//[^\n]*|/\*.*?\*/", " ", "\n".join(lines), flags=re.S)
    return " ".join(text.split())


def structure_changes(old: Model, new: Model, old_text: str, new_text: str) -> list[str]:
    """One line per change: tasks added or removed; per common task, reactions added,
    removed or whose body changed."""
    out = []
    old_tasks = {t.name: t for t in old.spec.tasks}
    new_tasks = {t.name: t for t in new.spec.tasks}
    for name in new_tasks.keys() - old_tasks.keys():
        out.append(f"task {name}: added")
    for name in old_tasks.keys() - new_tasks.keys():
        out.append(f"task {name}: removed")
    for name, t in new_tasks.items():
        if name not in old_tasks:
            continue
        before = {r.name: r for r in old_tasks[name].reactions}
        after = {r.name: r for r in t.reactions}
        added = [r for r in after if r not in before]
        removed = [r for r in before if r not in after]
        changed = [r for r in after if r in before
                   and _text(new_text, after[r]) != _text(old_text, before[r])]
        for label, names in (("added", added), ("removed", removed), ("changed", changed)):
            if names:
                out.append(f"task {name}: reaction{'s' if len(names) > 1 else ''} {', '.join(names)} {label}")
    return sorted(out)


# ---- the IR: what the controller computes, beside what the proof already covers ----------
#
# The paper's sentence is about the controller's code: "new reaction procedures are
# supplied and new case statements are added to the switch". Lowering decides every part
# of that code (ir.Controller is what the templates print, without thinking), so the two
# IRs are compared, not the C text: what may differ is the partitions' subspaces and
# classifiers (the new case statements; the proof says they refine) and the reactions
# that OLD lacks (the new procedures). Everything else must be the same, compared by the
# spec's names (ids, C names and lines move when reactions are added) and the texts
# lowering printed from the typed AST (the Python text: the C text names those ids).

_MOVES = frozenset({"line", "id", "func", "enum", "name_c", "field", "c", "act_c", "ended_c", "cond_c",
                    "read_c", "channel_c", "channel_comment", "macro", "code", "task", "main",
                    "reaction", "reactions"})


def _shape(x: object) -> object:
    """A value of the IR with what moves between two compilations of related specs left
    out: a comparable tuple."""
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return (type(x).__name__,) + tuple(
            (f.name, _shape(getattr(x, f.name))) for f in dataclasses.fields(x) if f.name not in _MOVES)
    if isinstance(x, (tuple, list)):
        return tuple(_shape(v) for v in x)
    if isinstance(x, frozenset):
        return tuple(sorted(x))
    return x


def _outcome(c: ir.Controller, o: ir.Outcome | None) -> object:
    """What follows, with the task it names by name."""
    if o is None:
        return None
    return (o.kind, c.tasks[o.task].name if o.kind == "task" else None, o.message)


def _step_text(st: ir.Step) -> str:
    body = "; ".join(a.src for a in st.body)
    return f"{st.label} {{ {body} }}" if st.kind != "step" else f"step {{ {body} }}"


def _values(old: list, new: list, what: str) -> list[str]:
    a, b = {v.name: v for v in old}, {v.name: v for v in new}
    out = [f"{what} {n}: added" for n in b if n not in a]
    out += [f"{what} {n}: removed" for n in a if n not in b]
    for n in (n for n in b if n in a and _shape(a[n]) != _shape(b[n])):
        before, after = getattr(a[n], "expr", None), getattr(b[n], "expr", None)
        if before is not None and after is not None and before.src != after.src:
            out.append(f"{what} {n}: {before.src} became {after.src}")
        else:
            out.append(f"{what} {n}: its declaration changed")
    return out


def _reaction(old: ir.Controller, new: ir.Controller, a: ir.Reaction, b: ir.Reaction, where: str) -> list[str]:
    out = []
    for k in range(max(len(a.steps), len(b.steps))):
        sa = a.steps[k] if k < len(a.steps) else None
        sb = b.steps[k] if k < len(b.steps) else None
        if sa is None or sb is None or _shape(sa) != _shape(sb):
            before = _step_text(sa) if sa is not None else "nothing"
            after = _step_text(sb) if sb is not None else "nothing"
            out.append(f"{where}, item {k + 1}: {before} became {after}")
    if _outcome(old, a.then) != _outcome(new, b.then) or a.is_main != b.is_main:
        out.append(f"{where}: what follows its last step")
    return out


def ir_changes(old: ir.Controller, new: ir.Controller) -> list[str]:
    """What else than new subspaces (their case statements) and new reactions (their
    functions) the new controller's IR gained, lost or changed; empty when the paper's
    sentence holds."""
    out = []
    if old.real != new.real:
        out.append(f"the real type: {old.real} became {new.real}")
    if old.period != new.period:
        out.append(f"the period: {old.period_c} s became {new.period_c} s")
    for what in ("const", "param", "receptor", "effector", "memory", "virtual"):
        field = "memories" if what == "memory" else what + "s"
        out += _values(getattr(old, field), getattr(new, field), what)
    if [_shape(h) for h in old.handlers] != [_shape(h) for h in new.handlers]:
        out.append("the event handlers")
    a_tasks, b_tasks = {t.name: t for t in old.tasks}, {t.name: t for t in new.tasks}
    for name, bt in b_tasks.items():
        at = a_tasks.get(name)
        if at is None:
            out.append(f"task {name}: added")
            continue
        if _shape(at.until) != _shape(bt.until):
            out.append(f"task {name}: its until")
        if _outcome(old, at.next) != _outcome(new, bt.next):
            out.append(f"task {name}: what follows it")
        if old.reactions[at.main].name != new.reactions[bt.main].name:
            out.append(f"task {name}: its main reaction")
        if (at.partition is None) != (bt.partition is None):
            out.append(f"task {name}: its partition {'added' if at.partition is None else 'removed'}")
        elif at.partition is not None and bt.partition is not None:
            fa, fb = at.partition.fault, bt.partition.fault
            if (fa.target, fa.src, _outcome(old, fa.halt)) != (fb.target, fb.src, _outcome(new, fb.halt)):
                out.append(f"task {name}: its fault rule")
            if _shape(at.partition.checks) != _shape(bt.partition.checks):
                out.append(f"task {name}: the virtuals its partition checks for faults")
        before = {old.reactions[i].name: old.reactions[i] for i in at.reactions}
        after = {new.reactions[i].name: new.reactions[i] for i in bt.reactions}
        out += [f"task {name}: reaction {r} removed" for r in before if r not in after]
        for r in (r for r in after if r in before):
            out += _reaction(old, new, before[r], after[r], f"reaction {r} of task {name}")
    out += [f"task {n}: removed" for n in a_tasks if n not in b_tasks]
    return out
