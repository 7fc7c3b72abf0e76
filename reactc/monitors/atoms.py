"""A requirement's atoms as C and Python: the expression printers of cexpr and
expr.pyexpr, with `prev x` read from the monitors' state, and the state atoms (`task ==`,
`subspace ==`, `reaction ==`) over the period's trace fields."""

from __future__ import annotations

from dataclasses import dataclass

from .. import ast as A
from ..cexpr import CExpr
from ..checks.requirements import Formula
from ..expr.pyexpr import PyExpr

# The C helpers that flag an int fault (an overflow, a division by zero).
CHECKED_INT = ("rc_iadd", "rc_isub", "rc_imul", "rc_ineg", "rc_iabs", "rc_idiv", "rc_imod")


@dataclass
class PrevSlot:
    """Where a `prev x` keeps x's value of the period before: s->q.pv<index>, PV[index]."""

    index: int
    c_place: str


class AtomC(CExpr):
    """An atom's C: as any expression's, but `prev x` reads x's value kept from the last period."""

    def __init__(self, *args, prevs: dict[A.Prev, PrevSlot], **kw):
        super().__init__(*args, **kw)
        self.prevs = prevs

    def expr(self, e: A.Expr) -> str:
        if isinstance(e, A.Prev):
            return self.prevs[e].c_place
        return super().expr(e)


class AtomPy(PyExpr):
    """An atom's Python, the same way."""

    def __init__(self, *args, prevs: dict[A.Prev, PrevSlot], **kw):
        super().__init__(*args, **kw)
        self.prevs = prevs

    def expr(self, e: A.Expr) -> str:
        if isinstance(e, A.Prev):
            return f"PV[{self.prevs[e].index}]"
        return super().expr(e)


def faults(c: str) -> bool:
    """Whether C text calls a helper that flags an int fault."""
    return any(f"{h}(" in c for h in CHECKED_INT)


def prevs_in(e: A.Expr) -> list[A.Prev]:
    """The `prev x` nodes of an expression, innermost first."""
    out: list[A.Prev] = []
    stack: list[tuple[A.Expr, bool]] = [(e, False)]
    while stack:
        x, done = stack.pop()
        if done:
            if isinstance(x, A.Prev):
                out.append(x)
            continue
        stack.append((x, True))
        if isinstance(x, A.Prev):
            stack.append((x.operand, False))
        elif isinstance(x, A.Call):
            stack.extend((a, False) for a in x.args)
        elif isinstance(x, A.Unary):
            stack.append((x.operand, False))
        elif isinstance(x, A.Binary):
            stack += [(x.left, False), (x.right, False)]
        elif isinstance(x, A.IfExpr):
            stack += [(x.cond, False), (x.then, False), (x.other, False)]
    return out


def state_texts(lw, f: Formula) -> tuple[str, str]:
    """`task == T` and its kin as C (over the trace fields of the state) and as Python (over
    the interpreter's TT TS TR), on a lowerer whose tasks and reactions are lowered."""
    parts_c, parts_py = [], []
    for task, idx in f.states:
        if f.word == "task":
            parts_c.append(f"s->trace_task == {lw.task_enum(task)}")
            parts_py.append(f"TT == {task}")
        elif f.word == "reaction":
            parts_c.append(f"s->trace_reaction == {lw.out.reactions[idx].enum}")
            parts_py.append(f"TR == {idx}")
        else:
            sub = "RC_FAULT" if idx == -2 else lw.out.tasks[task].partition.subspaces[idx].enum
            parts_c.append(f"(s->trace_task == {lw.task_enum(task)} && s->trace_subspace == {sub})")
            parts_py.append(f"(TT == {task} and TS == {idx})")
    c, py = "(" + " || ".join(parts_c) + ")", "(" + " or ".join(parts_py) + ")"
    return (f"!{c}", f"(not {py})") if f.negate else (c, py)
