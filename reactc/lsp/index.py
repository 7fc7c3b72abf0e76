"""The names of one document, for hover, go to definition and completion: every
declaration (an Entity) and every occurrence of a name in the text with what it stands
for, resolved by the scope the checker resolves by (scope.py)."""

from __future__ import annotations

from dataclasses import dataclass

from .. import ast as A
from ..checks.model import BUILTIN_FUNCS, BUILTIN_VALUES
from ..checks.walk import subexprs
from ..scope import BUILT_IN_FUNCTION, BUILT_IN_VALUE, DECL_KINDS, LOCAL, Scope
from ..source import Span


@dataclass(frozen=True, eq=False)
class Entity:
    """Something a name can stand for: a declaration, or a built-in (no span, no node).
    kind: controller const param receptor memory virtual effector component task reaction
    subspace, "step variable", "built-in value" or "built-in function". owner: the
    effector of a component, the task of a reaction or subspace, the reaction of a step
    variable."""

    kind: str
    name: str
    span: Span | None
    node: A.Node | None = None
    owner: str | None = None


@dataclass(frozen=True)
class Occurrence:
    """One name in the text: where it is and what it stands for (None: nothing declared)."""

    span: Span
    name: str
    entity: Entity | None
    is_declaration: bool = False


def index(spec: A.Spec) -> tuple[list[Entity], list[Occurrence]]:
    """Every entity the spec declares, and every occurrence of a name in it."""
    ix = _Indexer()
    ix.run(spec)
    return ix.entities, ix.occurrences


class _Indexer:
    """Every declaration first (a name may be used before it is declared), then every use,
    resolved by the scope the checker resolves by (scope.py): a step variable, then a
    built-in, then a declared value, then a task; a partition's target among its task's
    reactions; `then` among the tasks. A name declared twice stands for its first
    declaration."""

    def __init__(self) -> None:
        self.entities: list[Entity] = []
        self.occurrences: list[Occurrence] = []
        self.of_node: dict[int, Entity] = {}  # by id() of the declaration (a component's Ident)
        self.builtins = {n: Entity(BUILT_IN_VALUE, n, None) for n in sorted(BUILTIN_VALUES)}
        self.builtins.update({n: Entity(BUILT_IN_FUNCTION, n, None) for n in sorted(BUILTIN_FUNCS)})

    def declare(self, kind: str, ident: A.Ident, node: A.Node, owner: str | None = None,
                key: A.Node | None = None) -> Entity:
        e = Entity(kind, ident.name, ident.span, node, owner)
        self.entities.append(e)
        self.occurrences.append(Occurrence(ident.span, ident.name, e, True))
        self.of_node[id(key if key is not None else node)] = e
        return e

    def entity(self, node: A.Node | None) -> Entity | None:
        return self.of_node.get(id(node)) if node is not None else None

    def meaning(self, name: str, local: dict[str, Entity]) -> Entity | None:
        m = self.scope.resolve(name, local)
        if m is None:
            return None
        if m.kind == LOCAL:
            return local[name]
        if m.kind in (BUILT_IN_VALUE, BUILT_IN_FUNCTION):
            return self.builtins[name]
        return self.entity(m.node)

    def use(self, span: Span, name: str, entity: Entity | None) -> None:
        self.occurrences.append(Occurrence(span, name, entity))

    def run(self, spec: A.Spec) -> None:
        self.scope = Scope(spec)
        self.declare("controller", spec.ident, spec)
        for d in spec.decls:
            kind = DECL_KINDS.get(type(d))
            if kind is None:
                continue
            self.declare(kind, d.ident, d)  # type: ignore[attr-defined]
            if isinstance(d, A.Effector):
                for c in d.components:
                    self.declare("component", c, d, d.name, key=c)
        for t in spec.tasks:
            self.declare("task", t.ident, t)
            for part in t.partitions:
                for rule in part.rules:
                    if rule.ident is not None:
                        self.declare("subspace", rule.ident, rule, t.name)
            for r in t.reactions:
                self.declare("reaction", r.ident, r, t.name)
        for q in spec.requirements:
            self.declare("requirement", q.ident, q)
        for t in spec.tasks:
            for q in t.requirements:
                self.declare("requirement", q.ident, q, t.name)
        self.uses(spec)
    def uses(self, spec: A.Spec) -> None:
        for d in spec.decls:
            if isinstance(d, A.Period):
                self.expr(d.value)
            ty = getattr(d, "type", None)
            if isinstance(ty, A.TypeRef):
                for bound in (ty.lo, ty.hi):
                    if bound is not None:
                        self.expr(bound)
            for e in (getattr(d, "expr", None), getattr(d, "init", None)):
                if isinstance(e, A.Expr):
                    self.expr(e)
            if isinstance(d, A.On):
                self.expr(d.event)
                self.body(d.body, {})
        for t in spec.tasks:
            if t.until is not None:
                self.expr(t.until)
            for part in t.partitions:
                for rule in part.rules:
                    if rule.pred is not None:
                        self.expr(rule.pred)
                    if rule.target.reaction is not None:
                        target = rule.target.reaction
                        self.use(target.span, target.name, self.entity(self.scope.reaction(t.name, target.name)))
            for r in t.reactions:
                for item in r.items:
                    if item.count is not None:
                        self.expr(item.count)
                    local = {}
                    if item.var is not None:
                        local[item.var.name] = self.declare("step variable", item.var, item, r.name)
                    self.body(item.body, local)
                self.then(r.then)
            self.then(t.then)
        for q in spec.requirements:
            self.requirement(q, None)
        for t in spec.tasks:
            for q in t.requirements:
                self.requirement(q, t.name)

    def requirement(self, q: A.Require, task: str | None) -> None:
        """The names a requirement reads; `task == T`, `reaction == R` and `subspace == S`
        name a task, a reaction (of any task) and a subspace; its else names a reaction."""
        self.expr(q.formula)
        for x in subexprs(q.formula):
            if isinstance(x, (A.Temporal, A.Since)) and x.interval is not None:
                for b in (x.interval.lo, x.interval.hi):
                    if b.value is not None:
                        self.expr(b.value)
            if isinstance(x, A.Binary) and isinstance(x.left, A.StateWord) and isinstance(x.right, A.Name):
                self.state_use(x.left.word, x.right)
            elif isinstance(x, A.Binary) and isinstance(x.right, A.StateWord) and isinstance(x.left, A.Name):
                self.state_use(x.right.word, x.left)
        if q.reaction is not None and task is not None:
            self.use(q.reaction.span, q.reaction.name, self.entity(self.scope.reaction(task, q.reaction.name)))

    def state_use(self, word: str, name: A.Name) -> None:
        states = self.scope.states(word, name.name)  # the first, where a name is in several tasks
        found = self.entity(states[0].node) if states else None
        # the name was recorded as a use of a value by expr(); this occurrence says what it is
        self.occurrences = [o for o in self.occurrences if o.span != name.span]
        self.use(name.span, name.name, found)

    def then(self, then: A.Then | None) -> None:
        if then is not None and then.task is not None:
            self.use(then.task.span, then.task.name, self.entity(self.scope.tasks.get(then.task.name)))

    def body(self, body: tuple[A.Assign, ...], local: dict[str, Entity]) -> None:
        for st in body:
            name = st.target.name
            self.use(st.target.span, name, self.meaning(name, local))
            if st.component is not None:
                self.use(st.component.span, st.component.name,
                         self.entity(self.scope.component(name, st.component.name)))
            self.expr(st.expr, local)

    def expr(self, e: A.Expr, local: dict[str, Entity] | None = None) -> None:
        local = local or {}
        for x in subexprs(e):
            if isinstance(x, A.Name):
                self.use(x.span, x.name, self.meaning(x.name, local))
            elif isinstance(x, A.Field):
                sp = x.span
                self.use(Span(sp.line, sp.col, sp.line, sp.col + len(x.base)), x.base,
                         self.entity(self.scope.values.get(x.base)))
                self.use(Span(sp.end_line, sp.end_col - len(x.component), sp.end_line, sp.end_col), x.component,
                         self.entity(self.scope.component(x.base, x.component)))
            elif isinstance(x, A.Call):
                sp = x.span
                self.use(Span(sp.line, sp.col, sp.line, sp.col + len(x.func)), x.func, self.builtins.get(x.func))
