"""Requirements: each `require` read as a formula of signal temporal logic over atoms, its
names and types checked, its bounds made whole numbers of periods, and refused where it
cannot be monitored in bounded memory. The result is a `Requirement` per `require`, in
model.requirements, which lowering turns into monitors (docs/requirements.md)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Iterator

from .. import ast as A
from ..diagnostics import Diagnostics, Note
from ..expr.consteval import ConstError, NotConstant, evaluate
from .model import BUILTINS, Model
from .names import check_use, suggest
from .walk import names_in
from .types import type_expressions

# A bound's units: seconds per unit, or None for a count of periods.
BOUND_UNITS: dict[str, float | None] = {"s": 1.0, "ms": 1e-3, "us": 1e-6, "period": None, "periods": None}
# The longest window a bound may ask for, in periods: a monitor keeps up to this many
# readings of a subformula in the controller's state (8 to 16 bytes each).
MAX_BOUND = 1 << 16
# How close to a whole number of periods a bound in seconds must be (the period is a
# double: 0.1 s / 2 ms is 50.000000000000007).
_WHOLE = 1e-9

COMPARISONS = ("<", "<=", ">", ">=", "==", "!=")
STATE_WORDS = ("task", "subspace", "reaction")
PAST = ("once", "historically")
FUTURE = ("always", "eventually")


@dataclass(frozen=True)
class Formula:
    """One node of a checked formula. `op` is one of
    - atoms: `cmp` (a comparison of numbers: `left cmp right`), `bool` (a bool expression
      `atom`), `const` (true or false), `state` (`task`/`subspace`/`reaction` ==/!= a name:
      `states` are the (task index, id) pairs it holds at, `negate` for !=);
    - `not`, `and`, `or`, `implies`, `prev`;
    - `once`, `historically`, `always`, `eventually` over [lo, hi] periods (hi None: inf),
      and `since` (args: left, right) over the same.
    `node` is the syntax it was read from."""

    op: str
    node: A.Expr
    args: tuple["Formula", ...] = ()
    lo: int = 0
    hi: int | None = None
    atom: A.Expr | None = None
    cmp: str | None = None
    left: A.Expr | None = None
    right: A.Expr | None = None
    value: bool | None = None
    word: str | None = None
    states: tuple[tuple[int, int], ...] = ()
    negate: bool = False

    def walk(self) -> Iterator["Formula"]:
        """This node and every node under it, parents first."""
        stack = [self]
        while stack:
            f = stack.pop()
            yield f
            stack.extend(reversed(f.args))


@dataclass(frozen=True)
class Requirement:
    """A checked `require`. `judged` says when it is judged: `each` period (the formula at
    every period; a top-level unbounded `always` is dropped, as it says the same), or
    `run` (a top-level unbounded `eventually`: the formula's best over the whole run,
    judged at the end). `task` is the task it applies in (None: everywhere); `halt` and
    `reaction` what its `else` does."""

    decl: A.Require
    name: str
    task: str | None
    formula: Formula
    judged: str
    halt: A.Halt | None
    reaction: str | None


def declared(spec: A.Spec) -> Iterator[tuple[A.Require, A.Task | None]]:
    """Every `require` of a spec with the task it is in (None: top level), in source order."""
    found = [(r, None) for r in spec.requirements] + [(r, t) for t in spec.tasks for r in t.requirements]
    yield from sorted(found, key=lambda rt: (rt[0].span.line, rt[0].span.col))


def atoms(e: A.Expr) -> Iterator[A.Expr]:
    """The atoms of a formula, read syntactically: what stands where a formula stands and is
    no formula operator (nor a `task == T` comparison, nor true/false)."""
    stack = [e]
    while stack:
        x = stack.pop()
        if isinstance(x, A.Binary) and x.op in ("and", "or", "->"):
            stack += [x.right, x.left]
        elif isinstance(x, A.Unary) and x.op == "not":
            stack.append(x.operand)
        elif isinstance(x, (A.Temporal, A.Prev)):
            stack.append(x.operand)
        elif isinstance(x, A.Since):
            stack += [x.right, x.left]
        elif isinstance(x, A.BoolLit) or _state_compare(x) is not None:
            continue
        else:
            yield x


def _state_compare(x: A.Expr) -> tuple[A.StateWord, A.Expr] | None:
    """`task == T` (either way round): the word and the other side."""
    if isinstance(x, A.Binary) and x.op in COMPARISONS:
        if isinstance(x.left, A.StateWord):
            return x.left, x.right
        if isinstance(x.right, A.StateWord):
            return x.right, x.left
    return None


def _formula_inside(e: A.Expr) -> A.Expr | None:
    """The first formula operator inside an atom (they have no meaning there), if any."""
    stack = [e]
    while stack:
        x = stack.pop()
        if isinstance(x, (A.Temporal, A.Since, A.StateWord)) or (isinstance(x, A.Binary) and x.op == "->"):
            return x
        if isinstance(x, A.Prev):
            stack.append(x.operand)
        elif isinstance(x, A.Call):
            stack.extend(x.args)
        elif isinstance(x, A.Unary):
            stack.append(x.operand)
        elif isinstance(x, A.Binary):
            stack += [x.left, x.right]
        elif isinstance(x, A.IfExpr):
            stack += [x.cond, x.then, x.other]
    return None


def requirement_atoms(spec: A.Spec) -> list[A.Expr]:
    """The atoms of every requirement of a spec that can be typed (no formula inside)."""
    return [a for r, _ in declared(spec) for a in atoms(r.formula) if _formula_inside(a) is None]


# ---- names --------------------------------------------------------------------------


def check_requirement_names(model: Model, diags: Diagnostics, given: Iterable[tuple[A.Require, None]] = (),
                            world: bool = False) -> None:
    """Every requirement's name once; every name its atoms read resolved, as a requirement
    may read it (and `world.SIGNAL` only where `world`: a requirement given to a run)."""
    seen: dict[str, A.Require] = {}
    listed = list(declared(model.spec)) + list(given)
    for r, _ in listed:
        if r.name in seen:
            diags.error(r.ident.span, f"requirement '{r.name}' is already declared",
                        Note("first declared here", seen[r.name].ident.span))
        seen[r.name] = r
    context = "require_world" if world else "require"
    for r, _ in (listed if not given else given):
        for a in atoms(r.formula):
            inner = _formula_inside(a)
            if inner is not None:
                diags.error(inner.span, _inside_message(inner))
                continue
            unknown = [n for n in names_in(a) if isinstance(n, A.Name) and n.name not in model.symbols
                       and n.name not in BUILTINS and model.task(n.name) is None]
            for n in unknown:
                diags.error(n.span, f"requirement '{r.name}' reads '{n.name}', which is no signal of "
                            f"{model.spec.name}", *suggest(n.name, readable(model)),
                            Note("a requirement reads: " + _readable_list(model, world)))
            if not unknown:
                check_use(model, a, context, diags)


_READABLE = ("receptor", "virtual", "effector", "memory", "param", "const")


def _readable_by_kind(model: Model) -> dict[str, list[str]]:
    """The names a requirement's atoms may read, by kind in _READABLE's order."""
    out: dict[str, list[str]] = {kind: [] for kind in _READABLE}
    for sym in model.symbols.values():
        if sym.kind in out:
            comps = getattr(sym.decl, "components", ())
            out[sym.kind] += [f"{sym.name}.{c.name}" for c in comps] if comps else [sym.name]
    return out


def readable(model: Model) -> list[str]:
    """The names a requirement's atoms may read, and time."""
    return [n for names in _readable_by_kind(model).values() for n in names] + ["time"]


def _readable_list(model: Model, world: bool) -> str:
    parts = []
    for kind, names in _readable_by_kind(model).items():
        if names:
            shown = " ".join(names[:12]) + (" ..." if len(names) > 12 else "")
            parts.append(f"{kind}s {shown}" if kind != "memory" else f"memory {shown}")
    parts.append("time; task, subspace and reaction ==")
    if world:
        parts.append("and world.SIGNAL (the backend's signals: its --settings lists them)")
    return "; ".join(parts)


def _inside_message(x: A.Expr) -> str:
    if isinstance(x, A.StateWord):
        return f"'{x.word}' may only be compared with a name, as in '{x.word} == NAME', where a formula stands"
    what = f"'{x.op}'" if isinstance(x, (A.Temporal, A.Binary)) else "'since'"
    return (f"{what} applies to formulas, and this one stands inside an expression; "
            "put it outside the comparison or arithmetic, in parentheses of its own")


# ---- the formulas -----------------------------------------------------------------------


class _Reader:
    """Reads one requirement's formula tree into Formula nodes, reporting what is wrong."""

    def __init__(self, model: Model, diags: Diagnostics, task: A.Task | None):
        self.m, self.d, self.task = model, diags, task
        self.ok = True

    def error(self, span, message: str, *notes: Note) -> None:
        self.d.error(span, message, *notes)
        self.ok = False

    def formula(self, e: A.Expr, top: bool = False) -> Formula:
        if isinstance(e, A.Binary) and e.op in ("and", "or", "->"):
            op = {"and": "and", "or": "or", "->": "implies"}[e.op]
            return Formula(op, e, (self.formula(e.left), self.formula(e.right)))
        if isinstance(e, A.Unary) and e.op == "not":
            return Formula("not", e, (self.formula(e.operand),))
        if isinstance(e, A.Prev):
            return Formula("prev", e, (self.formula(e.operand),))
        if isinstance(e, A.Temporal):
            lo, hi = self.interval(e.interval, e)
            if hi is None and e.op in FUTURE and not top:
                self.error(e.span, f"an unbounded '{e.op}' looks at the whole rest of the run, which no "
                           "monitor can keep: give it a bound (e.g. "
                           f"'{e.op}[0 s, 2 s]'), or make it the whole requirement",
                           Note(f"'require NAME: {e.op} F' is judged over the whole run"))
            return Formula(e.op, e, (self.formula(e.operand),), lo, hi)
        if isinstance(e, A.Since):
            lo, hi = self.interval(e.interval, e)
            return Formula("since", e, (self.formula(e.left), self.formula(e.right)), lo, hi)
        if isinstance(e, A.BoolLit):
            return Formula("const", e, value=e.value)
        state = _state_compare(e)
        if state is not None:
            return self.state(e, *state)  # type: ignore[arg-type]
        return self.atom(e)

    def atom(self, e: A.Expr) -> Formula:
        ty = self.m.types.get(e)
        if ty is None:  # a name that did not resolve, or a type error: said already
            self.ok = False
            return Formula("const", e, value=True)
        assert ty.kind == "bool", "type_requirements refuses an atom that is no bool"
        if isinstance(e, A.Binary) and e.op in COMPARISONS and self.m.types[e.left].numeric \
                and self.m.types[e.right].numeric:
            return Formula("cmp", e, atom=e, cmp=e.op, left=e.left, right=e.right)
        return Formula("bool", e, atom=e)

    def state(self, e: A.Binary, word: A.StateWord, other: A.Expr) -> Formula:
        if e.op not in ("==", "!="):
            self.error(e.span, f"'{word.word}' is compared with '==' or '!=', not '{e.op}'")
            return Formula("const", e, value=True)
        if not isinstance(other, A.Name):
            self.error(other.span, f"'{word.word}' is compared with the name of a {word.word}")
            return Formula("const", e, value=True)
        tasks = self.m.spec.tasks
        found = [(s.task, s.id) for s in self.m.scope.states(word.word, other.name)]
        if word.word == "task":
            names = [t.name for t in tasks]
        elif word.word == "reaction":
            names = [r.name for t in tasks for r in t.reactions]
        else:
            names = ["fault"] + [rule.ident.name for t in tasks  # type: ignore[union-attr]
                                 for rule in (t.partition.subspaces if t.partition else ())]
        if not found:
            listed = ", ".join(dict.fromkeys(names)) or "none"
            self.error(other.span, f"no {word.word} is named '{other.name}'",
                       *suggest(other.name, names), Note(f"the {word.word}s: {listed}"))
            return Formula("const", e, value=True)
        return Formula("state", e, word=word.word, states=tuple(found), negate=e.op == "!=")

    def interval(self, iv: A.Interval | None, owner: A.Expr) -> tuple[int, int | None]:
        """The interval in periods: [lo, hi], hi None for inf (no interval: [0, inf))."""
        if iv is None:
            return 0, None
        lo = self.bound(iv.lo, "lower")
        if iv.lo.value is None:
            self.error(iv.lo.span, "an interval starts at a finite bound")
            lo = None
        hi = self.bound(iv.hi, "upper") if iv.hi.value is not None else None
        if iv.hi.value is None and iv.closed:
            self.error(iv.span, "an interval up to inf is open at that end: write '[a, inf)'")
        if iv.hi.value is not None and not iv.closed:
            self.error(iv.span, "a finite interval is closed: write '[a, b]' (the bounds are periods, "
                       "so '[a, b)' is '[a, b - 1 period]')")
        if lo is None:
            return 0, hi
        if hi is not None and hi < lo:
            self.error(iv.span, f"an empty interval: it ends ({hi} periods) before it starts ({lo} periods)")
            return lo, lo
        return lo, hi

    def bound(self, b: A.Bound, which: str) -> int | None:
        """One bound in whole periods, or None when it is wrong (said) or inf."""
        if b.value is None:
            return None
        try:
            value = evaluate(b.value, self.m.constant)
        except (NotConstant, ConstError):
            self.error(b.value.span, "a bound must be a constant: a number, or consts")
            return None
        except (OverflowError, ValueError):
            self.error(b.value.span, "this bound overflows")
            return None
        if isinstance(value, bool) or not math.isfinite(float(value)) or value < 0:
            self.error(b.value.span, "a bound is a number of seconds or periods, at least 0")
            return None
        period = self.m.period_seconds
        if b.unit is None:
            if value != 0:
                self.error(b.span, f"this bound needs a unit: s, ms, us or periods (e.g. '{_num(value)} periods')")
                return None
            return 0
        unit = b.unit.name
        if unit not in BOUND_UNITS:
            self.error(b.unit.span, f"unknown unit '{unit}'; a bound is in s, ms, us or periods",
                       *suggest(unit, BOUND_UNITS))
            return None
        scale = BOUND_UNITS[unit]
        if scale is None:
            if value != math.floor(value):
                self.error(b.span, f"a number of periods is a whole number, not {_num(value)}")
                return None
            n = int(value)
        else:
            exact = float(value) * scale / period
            n = round(exact)
            if abs(exact - n) > _WHOLE * max(1.0, abs(exact)):
                low, high = math.floor(exact), math.ceil(exact)
                self.error(b.span, f"{_num(value)} {unit} is not a whole number of periods (the period is "
                           f"{_seconds(period)})",
                           Note(f"the nearest bounds that are: {_num(low * period / scale)} {unit} "
                                f"({low} periods) and {_num(high * period / scale)} {unit} ({high} periods)"))
                return None
        if n > MAX_BOUND:
            self.error(b.span, f"this bound is {n} periods; a monitor keeps at most {MAX_BOUND} periods "
                       f"of a formula ({_seconds(MAX_BOUND * period)} at this period)")
            return None
        return n


def _num(v) -> str:
    return f"{float(v):.12g}"


def _seconds(s: float) -> str:
    for unit, scale in (("s", 1.0), ("ms", 1e-3), ("us", 1e-6)):
        if s >= scale or unit == "us":
            return f"{s / scale:.12g} {unit}"
    return f"{s} s"  # unreachable


def read_requirement(model: Model, diags: Diagnostics, decl: A.Require, task: A.Task | None) -> Requirement | None:
    """One checked requirement, or None when it has errors (added to diags)."""
    reader = _Reader(model, diags, task)
    top = decl.formula
    judged = "each"
    if isinstance(top, A.Temporal) and top.interval is None and top.op in FUTURE:
        judged = "each" if top.op == "always" else "run"
        formula = reader.formula(top.operand)
    else:
        formula = reader.formula(top, top=False)
    if decl.halt is not None and decl.halt.kind != "error":
        reader.error(decl.halt.span, "a violated requirement halts with an error: 'else halt error \"...\"'")
    reaction = None
    if decl.reaction is not None:
        reaction = decl.reaction.name
        if task is None:
            reader.error(decl.reaction.span, "'else REACTION' names a reaction of a task: put the requirement "
                         "in the task whose reaction it starts",
                         *[Note(f"task '{t.name}' has it", r.ident.span) for t in model.spec.tasks
                           for r in t.reactions if r.name == reaction])
        else:
            own = next((r for r in task.reactions if r.name == reaction), None)
            if own is None:
                reader.error(decl.reaction.span, f"task '{task.name}' has no reaction '{reaction}'",
                             *suggest(reaction, [r.name for r in task.reactions]))
            elif own.is_main:
                reader.error(decl.reaction.span, f"'{reaction}' is the main reaction; a violated requirement "
                             "starts a corrective one, as a subspace does")

    if judged == "run" and (decl.halt is not None or decl.reaction is not None):
        diags.warning(decl.span, f"requirement '{decl.name}' is judged at the end of the run (an unbounded "
                      "'eventually'), when its else can no longer act; it is only recorded")
    if not reader.ok:
        return None
    return Requirement(decl, decl.name, task.name if task else None, formula, judged, decl.halt, reaction)


def check_requirements(model: Model, diags: Diagnostics) -> None:
    """Read every requirement of the spec into model.requirements."""
    for decl, task in declared(model.spec):
        req = read_requirement(model, diags, decl, task)
        if req is not None:
            model.requirements.append(req)


def type_requirements(model: Model, diags: Diagnostics) -> None:
    """Type the atoms of every requirement (after the spec's own expressions): each must be
    a bool (a comparison, or a bool expression)."""
    found = requirement_atoms(model.spec)
    type_expressions(model, diags, found)
    for e in found:
        ty = model.types.get(e)
        if ty is not None and ty.kind != "bool":
            diags.error(e.span, f"a requirement's atom must be a comparison or a bool, not {ty.kind}",
                        Note("e.g. 'x < 0.3', or a bool receptor or virtual"))
