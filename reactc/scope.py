"""What each name of a spec stands for, decided in one place for the checker (checks/names,
checks/requirements) and the language server (lsp/analysis): the values, components, tasks
and reactions a spec declares (the first declaration of a name is the one it stands for; a
second is the checker's error), and the order in which a use of a name is resolved."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from . import ast as A
from .expr.builtins import FUNCTIONS, VALUES

# The declarations that name a value, and the kind each gives it.
DECL_KINDS: dict[type, str] = {A.Const: "const", A.Param: "param", A.Effector: "effector",
                               A.Receptor: "receptor", A.Memory: "memory", A.Virtual: "virtual"}
BUILT_IN_VALUE, BUILT_IN_FUNCTION = "built-in value", "built-in function"
LOCAL, TASK = "local", "task"


@dataclass(frozen=True)
class Meaning:
    """What a use of a name stands for: kind is LOCAL (a step variable), BUILT_IN_VALUE,
    BUILT_IN_FUNCTION, TASK, or a declaration's kind (const, param, ...); node is the step
    variable's Ident, the declaration or the Task (None for a built-in)."""

    kind: str
    node: A.Node | None = None


@dataclass(frozen=True)
class State:
    """What `task == N`, `reaction == N` or `subspace == N` in a requirement can hold at: the
    task's index and the reaction's id (counted over the controller) or the subspace's index
    in its partition (-2: the fault classification), and its declaration (None for fault)."""

    task: int
    id: int
    node: A.Node | None


FAULT_STATE = -2  # the subspace a fault reading classifies as


class Scope:
    """The names one spec declares, each by its first declaration."""

    def __init__(self, spec: A.Spec):
        self.spec = spec
        self.values: dict[str, A.Node] = {}  # by name, a name of a built-in left out (it stays the built-in)
        self.components: dict[tuple[str, str], A.Ident] = {}
        self.tasks: dict[str, A.Task] = {}
        self.reactions: dict[tuple[str, str], A.Reaction] = {}
        for d in spec.decls:
            if type(d) in DECL_KINDS and d.name not in VALUES and d.name not in FUNCTIONS:  # type: ignore[attr-defined]
                self.values.setdefault(d.name, d)  # type: ignore[attr-defined]
            if isinstance(d, A.Effector):
                for c in d.components:
                    self.components.setdefault((d.name, c.name), c)
        for t in spec.tasks:
            self.tasks.setdefault(t.name, t)
            for r in t.reactions:
                self.reactions.setdefault((t.name, r.name), r)

    def kind(self, decl: A.Node) -> str:
        return DECL_KINDS[type(decl)]

    def resolve(self, name: str, local: Iterable[str] | dict[str, A.Node] = ()) -> Meaning | None:
        """A name used in an expression: a step variable in scope (local), then a built-in,
        then a declared value, then a task (which is an error where a value is wanted, but
        is what the name stands for); None when nothing of the name exists."""
        if name in local:
            return Meaning(LOCAL, local[name] if isinstance(local, dict) else None)
        if name in VALUES:
            return Meaning(BUILT_IN_VALUE)
        if name in FUNCTIONS:
            return Meaning(BUILT_IN_FUNCTION)
        decl = self.values.get(name)
        if decl is not None:
            return Meaning(self.kind(decl), decl)
        task = self.tasks.get(name)
        return Meaning(TASK, task) if task is not None else None

    def component(self, effector: str, component: str) -> A.Ident | None:
        return self.components.get((effector, component))

    def reaction(self, task: str, name: str) -> A.Reaction | None:
        """A reaction named in task `task` (a subspace's target, a requirement's else)."""
        return self.reactions.get((task, name))

    def states(self, word: str, name: str) -> list[State]:
        """What `WORD == name` holds at, in source order (word: task, reaction or subspace):
        a reaction or subspace name may be one of several tasks; `subspace == fault` holds at
        the fault classification of every task."""
        tasks = self.spec.tasks
        if word == "task":
            return [State(i, i, t) for i, t in enumerate(tasks) if t.name == name]
        if word == "reaction":
            found, rid = [], 0
            for i, t in enumerate(tasks):
                for r in t.reactions:
                    if r.name == name:
                        found.append(State(i, rid, r))
                    rid += 1
            return found
        found = []
        for i, t in enumerate(tasks):
            if name == "fault":
                found.append(State(i, FAULT_STATE, None))
            for j, rule in enumerate(t.partition.subspaces if t.partition else ()):
                if rule.ident is not None and rule.ident.name == name:
                    found.append(State(i, j, rule))
        return found
