"""The syntax tree of a spec: frozen dataclasses, each carrying the span it came from."""

from __future__ import annotations

from dataclasses import dataclass, field

from .source import Span

# Nodes compare by identity (eq=False) so that checks can key tables on them.


@dataclass(frozen=True, eq=False)
class Node:
    span: Span


# ---- expressions -------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Expr(Node):
    pass


@dataclass(frozen=True, eq=False)
class Number(Expr):
    value: int | float
    text: str


@dataclass(frozen=True, eq=False)
class BoolLit(Expr):
    value: bool


@dataclass(frozen=True, eq=False)
class Name(Expr):
    name: str


@dataclass(frozen=True, eq=False)
class Field(Expr):
    """`robot.x`: a component of an effector."""

    base: str
    component: str


@dataclass(frozen=True, eq=False)
class Call(Expr):
    func: str
    args: tuple[Expr, ...]


@dataclass(frozen=True, eq=False)
class Unary(Expr):
    op: str  # "-" or "not"
    operand: Expr


@dataclass(frozen=True, eq=False)
class Binary(Expr):
    op: str  # + - * / % == != < <= > >= and or
    left: Expr
    right: Expr


@dataclass(frozen=True, eq=False)
class IfExpr(Expr):
    cond: Expr
    then: Expr
    other: Expr


# ---- requirements: formulas of signal temporal logic ----------------------------------
# A formula is parsed with the expression grammar, widened by the temporal operators; the
# requirements check (checks/requirements.py) reads the tree as a formula over atoms.


@dataclass(frozen=True, eq=False)
class Bound(Node):
    """One end of an interval: `value unit` (`2 s`, `10 periods`), a bare `value` (only 0
    means anything without a unit), or inf (value None)."""

    value: Expr | None
    unit: "Ident | None" = None


@dataclass(frozen=True, eq=False)
class Interval(Node):
    """`[lo, hi]`, or `[lo, inf)` (closed False)."""

    lo: Bound
    hi: Bound
    closed: bool


@dataclass(frozen=True, eq=False)
class Temporal(Expr):
    """`once`, `historically`, `always` or `eventually`, over an interval or unbounded."""

    op: str
    interval: Interval | None
    operand: Expr


@dataclass(frozen=True, eq=False)
class Since(Expr):
    """`left since[a, b] right`: right held at some period in the window, and left at every
    period after it up to now."""

    left: Expr
    right: Expr
    interval: Interval | None


@dataclass(frozen=True, eq=False)
class Prev(Expr):
    """`prev x`: where a formula stands, the formula at the period before; inside an
    expression, the expression's value at the period before."""

    operand: Expr


@dataclass(frozen=True, eq=False)
class StateWord(Expr):
    """`task`, `subspace` or `reaction` in a formula, compared with a name: `task == grasp`."""

    word: str


# ---- declarations ------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Ident(Node):
    name: str


@dataclass(frozen=True, eq=False)
class TypeRef(Node):
    name: str  # bool | int | real (checked by the type pass)
    lo: Expr | None = None
    hi: Expr | None = None


@dataclass(frozen=True, eq=False)
class Decl(Node):
    ident: Ident

    @property
    def name(self) -> str:
        return self.ident.name


@dataclass(frozen=True, eq=False)
class Const(Decl):
    expr: Expr


@dataclass(frozen=True, eq=False)
class Param(Decl):
    type: TypeRef | None
    expr: Expr


@dataclass(frozen=True, eq=False)
class Effector(Decl):
    components: tuple[Ident, ...]  # empty: a scalar effector
    channel: str | None


@dataclass(frozen=True, eq=False)
class Receptor(Decl):
    type: TypeRef
    channel: str | None


@dataclass(frozen=True, eq=False)
class Memory(Decl):
    type: TypeRef
    init: Expr


@dataclass(frozen=True, eq=False)
class Virtual(Decl):
    type: TypeRef | None
    expr: Expr


@dataclass(frozen=True, eq=False)
class Assign(Node):
    """`target op expr` with op one of = += -=; component set for `robot.x`."""

    target: Ident
    component: Ident | None
    op: str
    expr: Expr


@dataclass(frozen=True, eq=False)
class On(Node):
    event: Expr
    body: tuple[Assign, ...]


@dataclass(frozen=True, eq=False)
class Halt(Node):
    kind: str  # ok | error | fault
    message: str | None = None


@dataclass(frozen=True, eq=False)
class Then(Node):
    """What follows a task or reaction: another task, or a halt."""

    task: Ident | None = None
    halt: Halt | None = None


@dataclass(frozen=True, eq=False)
class Target(Node):
    """The right side of a subspace rule: continue, a reaction, or a halt."""

    reaction: Ident | None = None
    halt: Halt | None = None

    @property
    def is_continue(self) -> bool:
        return self.reaction is None and self.halt is None


@dataclass(frozen=True, eq=False)
class Subspace(Node):
    ident: Ident | None  # None for the fault rule
    pred: Expr | None  # None for `otherwise` and for the fault rule
    target: Target
    is_otherwise: bool = False
    is_fault: bool = False


@dataclass(frozen=True, eq=False)
class Partition(Node):
    rules: tuple[Subspace, ...]

    @property
    def subspaces(self) -> tuple[Subspace, ...]:
        return tuple(r for r in self.rules if not r.is_fault)

    @property
    def fault(self) -> Subspace | None:
        return next((r for r in self.rules if r.is_fault), None)


@dataclass(frozen=True, eq=False)
class StepItem(Node):
    """One item of a reaction: `step`, `steps N as i`, or `repeat`, maybe atomic."""

    kind: str  # step | steps | repeat
    atomic: bool
    body: tuple[Assign, ...]
    count: Expr | None = None
    var: Ident | None = None


@dataclass(frozen=True, eq=False)
class Reaction(Node):
    ident: Ident
    is_main: bool
    items: tuple[StepItem, ...]
    then: Then | None

    @property
    def name(self) -> str:
        return self.ident.name


@dataclass(frozen=True, eq=False)
class Require(Node):
    """`require NAME: FORMULA [else halt error "TEXT" | else REACTION]`."""

    ident: Ident
    formula: Expr
    halt: Halt | None = None  # else halt error
    reaction: Ident | None = None  # else REACTION

    @property
    def name(self) -> str:
        return self.ident.name


@dataclass(frozen=True, eq=False)
class Task(Node):
    ident: Ident
    until: Expr | None
    partitions: tuple[Partition, ...]
    reactions: tuple[Reaction, ...]
    then: Then | None
    requirements: tuple[Require, ...] = ()  # apply while the task is current

    @property
    def name(self) -> str:
        return self.ident.name

    @property
    def partition(self) -> Partition | None:
        return self.partitions[0] if self.partitions else None

    @property
    def main(self) -> Reaction | None:
        return next((r for r in self.reactions if r.is_main), None)


@dataclass(frozen=True, eq=False)
class Period(Node):
    value: Expr
    unit: Ident


@dataclass(frozen=True, eq=False)
class Spec(Node):
    ident: Ident
    periods: tuple[Period, ...]
    consts: tuple[Const, ...]
    params: tuple[Param, ...]
    effectors: tuple[Effector, ...]
    receptors: tuple[Receptor, ...]
    memories: tuple[Memory, ...]
    virtuals: tuple[Virtual, ...]
    handlers: tuple[On, ...]
    tasks: tuple[Task, ...]
    decls: tuple[Node, ...] = field(default=())  # every declaration, in source order
    requirements: tuple[Require, ...] = ()  # the top-level ones; a task holds its own

    @property
    def name(self) -> str:
        return self.ident.name
