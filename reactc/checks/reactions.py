"""Reactions and tasks: one main per task, corrective reactions finite and named by
subspaces (or by a requirement's else), `then` targets that exist, unbounded main
reactions only under `until`."""

from __future__ import annotations

from .. import ast as A
from ..diagnostics import Diagnostics, Note
from .model import Model


def _check_items(r: A.Reaction, task: A.Task, diags: Diagnostics) -> None:
    if not r.items:
        diags.error(r.ident.span, f"reaction '{r.name}' has no steps")
        return
    for i, item in enumerate(r.items):
        if item.kind != "repeat":
            continue
        if not r.is_main:
            diags.error(item.span, f"corrective reaction '{r.name}' must have finitely many steps; "
                        "'repeat' is allowed only in a main reaction")
        elif task.until is None:
            diags.error(item.span, f"'repeat' never ends, so task '{task.name}' needs an 'until' condition",
                        Note("e.g. 'task " + task.name + " until CONDITION { ... }'"))
        if i + 1 < len(r.items):
            diags.error(r.items[i + 1].span, "this step is never reached: the 'repeat' before it never ends")


def _check_then(model: Model, then: A.Then | None, diags: Diagnostics) -> None:
    if then is not None and then.task is not None and model.task(then.task.name) is None:
        names = ", ".join(t.name for t in model.spec.tasks)
        diags.error(then.task.span, f"no task named '{then.task.name}'", Note(f"the tasks are: {names}"))


def _check_task(model: Model, task: A.Task, diags: Diagnostics) -> None:
    reactions: dict[str, A.Reaction] = {}
    for r in task.reactions:
        if r.name in reactions:
            diags.error(r.ident.span, f"reaction '{r.name}' is already declared in task '{task.name}'",
                        Note("first declared here", reactions[r.name].ident.span))
            continue
        if model.symbols.get(r.name) is not None:
            diags.error(r.ident.span, f"reaction '{r.name}' has the name of a declared "
                        f"{model.symbols[r.name].kind}")
        reactions[r.name] = r
    mains = [r for r in task.reactions if r.is_main]
    if not mains:
        diags.error(task.ident.span, f"task '{task.name}' has no main reaction",
                    Note("mark the goal pursuing reaction: 'main reaction NAME { ... }'"))
    for extra in mains[1:]:
        diags.error(extra.ident.span, f"task '{task.name}' has more than one main reaction",
                    Note("the main reaction is here", mains[0].ident.span))
    for r in task.reactions:
        _check_items(r, task, diags)
        _check_then(model, r.then, diags)
        if r.then is not None and r.then.task is not None and not r.is_main:
            diags.error(r.then.span, "a corrective reaction may end only with 'then halt ...'")
    _check_then(model, task.then, diags)
    if mains and mains[0].then is not None and task.then is not None:
        diags.error(task.then.span, f"task '{task.name}' says what comes next twice",
                    Note("the main reaction already says it here", mains[0].then.span))
    if len(task.partitions) > 1:
        diags.error(task.partitions[1].span, f"task '{task.name}' has more than one partition",
                    Note("the first is here", task.partitions[0].span))
    named: set[str] = set()
    for part in task.partitions:
        for rule in part.rules:
            tgt = rule.target.reaction
            if tgt is None:
                continue
            named.add(tgt.name)
            r = reactions.get(tgt.name)
            if r is None:
                diags.error(tgt.span, f"no reaction named '{tgt.name}' in task '{task.name}'")
            elif r.is_main:
                diags.error(tgt.span, f"a subspace names the main reaction '{r.name}'; "
                            "the main reaction runs in the neutral subspace ('-> continue')")
    # a requirement's `else REACTION` triggers it too (checks/requirements.py checks the name)
    by_requirement = {q.reaction.name for q in task.requirements if q.reaction is not None}
    for r in task.reactions:
        if not r.is_main and r.name not in named | by_requirement:
            diags.warning(r.ident.span, f"reaction '{r.name}' is never triggered: no subspace names it")
    if task.partition is None:
        for r in task.reactions:
            if not r.is_main:
                diags.error(r.ident.span, f"task '{task.name}' has no partition to trigger "
                            f"reaction '{r.name}'")
    for part in task.partitions[:1]:
        _check_partition_shape(part, diags)


def _check_partition_shape(part: A.Partition, diags: Diagnostics) -> None:
    """Exactly one neutral subspace, at most one otherwise and one fault rule, unique names."""
    neutral = [r for r in part.subspaces if r.target.is_continue]
    if not neutral:
        diags.error(part.span, "the partition has no neutral subspace",
                    Note("exactly one subspace continues the current reaction: 'V0: ... -> continue'"))
    for extra in neutral[1:]:
        diags.error(extra.span, "a second neutral subspace; exactly one subspace may '-> continue'",
                    Note("the neutral subspace is here", neutral[0].span))
    others = [r for r in part.subspaces if r.is_otherwise]
    for extra in others[1:]:
        diags.error(extra.span, "a second 'otherwise'", Note("the first is here", others[0].span))
    faults = [r for r in part.rules if r.is_fault]
    for extra in faults[1:]:
        diags.error(extra.span, "a second 'fault' rule", Note("the first is here", faults[0].span))
    for f in faults[:1]:
        if f.target.is_continue:
            diags.error(f.target.span, "a fault reading cannot '-> continue'; name a reaction or halt")
    seen: dict[str, A.Subspace] = {}
    for r in part.subspaces:
        assert r.ident is not None
        if r.ident.name in seen:
            diags.error(r.ident.span, f"subspace '{r.ident.name}' is already declared",
                        Note("first declared here", seen[r.ident.name].ident.span))  # type: ignore[union-attr]
        seen[r.ident.name] = r


def _successors(model: Model, index: int) -> list[int]:
    """The tasks that may follow task `index`: its `then`, or the next in order."""
    tasks = model.spec.tasks
    task = tasks[index]
    main = task.main
    then = (main.then if main is not None and main.then is not None else None) or task.then
    if then is None:
        return [index + 1] if index + 1 < len(tasks) else []
    if then.task is not None:
        return [i for i, t in enumerate(tasks) if t.name == then.task.name]
    return []


def _check_reachable(model: Model, diags: Diagnostics) -> None:
    """A task that no path from the first task leads to is dead code: warn."""
    seen, todo = {0}, [0]
    while todo:
        for nxt in _successors(model, todo.pop()):
            if nxt not in seen:
                seen.add(nxt)
                todo.append(nxt)
    for i, task in enumerate(model.spec.tasks):
        if i not in seen:
            diags.warning(task.ident.span, f"task '{task.name}' is never reached: no task leads to it")


def check_reactions(model: Model, diags: Diagnostics) -> None:
    for task in model.spec.tasks:
        _check_task(model, task, diags)
    if model.spec.tasks and not diags.has_errors:
        _check_reachable(model, diags)
