"""Exact interval reasoning for partitions of one real reading compared with constants.

A predicate built from `x < c`, `x <= c`, `x == c`, ... with `and`, `or`, `not` holds on a
finite union of intervals. Computing those unions and sweeping them decides disjointness
and completeness in O(n log n), where a solver would take a query over n disjuncts."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from .. import ast as A
from ..expr.consteval import ConstError, NotConstant, evaluate


@dataclass(frozen=True, order=True)
class Piece:
    """An interval of the real line; bounds may be infinite (then open)."""

    lo: float
    lo_open: bool
    hi: float
    hi_open: bool

    def empty(self) -> bool:
        return self.lo > self.hi or (self.lo == self.hi and (self.lo_open or self.hi_open))

    def point(self) -> float:
        """A number inside the piece, preferring its ends."""
        if not self.lo_open:
            return self.lo
        if not self.hi_open:
            return self.hi
        if math.isinf(self.lo) and math.isinf(self.hi):
            return 0.0
        if math.isinf(self.lo):
            return self.hi - 1.0
        if math.isinf(self.hi):
            return self.lo + 1.0
        return self.lo + (self.hi - self.lo) / 2


Set = list[Piece]  # sorted, disjoint, non-empty pieces
REAL_LINE: Set = [Piece(-math.inf, True, math.inf, True)]


def _start_key(p: Piece) -> tuple[float, int]:
    return (p.lo, 1 if p.lo_open else 0)


def _end_key(p: Piece) -> tuple[float, int]:
    return (p.hi, 0 if p.hi_open else 1)


def normalize(pieces: list[Piece]) -> Set:
    out: Set = []
    for p in sorted((p for p in pieces if not p.empty()), key=_start_key):
        if out:
            last = out[-1]
            touches = p.lo < last.hi or (p.lo == last.hi and not (p.lo_open and last.hi_open))
            if touches:
                if _end_key(p) > _end_key(last):
                    out[-1] = Piece(last.lo, last.lo_open, p.hi, p.hi_open)
                continue
        out.append(p)
    return out


def complement(s: Set, within: Set = REAL_LINE) -> Set:
    gaps: list[Piece] = []
    lo, lo_open = -math.inf, True
    for p in s:
        gaps.append(Piece(lo, lo_open, p.lo, not p.lo_open))
        lo, lo_open = p.hi, not p.hi_open
    gaps.append(Piece(lo, lo_open, math.inf, True))
    return intersect(normalize(gaps), within)


def intersect(a: Set, b: Set) -> Set:
    out = []
    for p in a:
        for q in b:
            lo, lo_open = max((p.lo, p.lo_open), (q.lo, q.lo_open), key=lambda t: (t[0], t[1]))
            hi, hi_open = min((p.hi, not p.hi_open), (q.hi, not q.hi_open), key=lambda t: (t[0], t[1]))
            piece = Piece(lo, lo_open, hi, not hi_open)
            if not piece.empty():
                out.append(piece)
    return normalize(out)


def union(a: Set, b: Set) -> Set:
    return normalize(a + b)


class NotIntervals(Exception):
    """The predicate is not a boolean combination of comparisons of x with constants."""


_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "!=": "!="}


def _atom(op: str, c: float) -> Set:
    inf = math.inf
    return {"<": [Piece(-inf, True, c, True)], "<=": [Piece(-inf, True, c, False)],
            ">": [Piece(c, True, inf, True)], ">=": [Piece(c, False, inf, True)],
            "==": [Piece(c, False, c, False)],
            "!=": [Piece(-inf, True, c, True), Piece(c, True, inf, True)]}[op]


def pred_set(e: A.Expr, var: str, const: Callable[[str], object]) -> Set:
    """Where pred e holds, as intervals of the real reading `var`."""
    if isinstance(e, A.BoolLit):
        return list(REAL_LINE) if e.value else []
    if isinstance(e, A.Unary) and e.op == "not":
        return complement(pred_set(e.operand, var, const))
    if isinstance(e, A.Binary) and e.op in ("and", "or"):
        a, b = pred_set(e.left, var, const), pred_set(e.right, var, const)
        return intersect(a, b) if e.op == "and" else union(a, b)
    if isinstance(e, A.Binary) and e.op in _FLIP:
        left_is_var = isinstance(e.left, A.Name) and e.left.name == var
        right_is_var = isinstance(e.right, A.Name) and e.right.name == var
        if left_is_var == right_is_var:
            raise NotIntervals()
        other = e.right if left_is_var else e.left
        try:
            c = evaluate(other, const)  # type: ignore[arg-type]
        except (NotConstant, ConstError):
            raise NotIntervals() from None
        if isinstance(c, bool) or math.isnan(float(c)):
            raise NotIntervals()
        op = e.op if left_is_var else _FLIP[e.op]
        return _atom(op, float(c))
    raise NotIntervals()


def first_overlap(sets: list[Set]) -> tuple[int, int, float] | None:
    """Two subspaces that share a point, and the point: a sweep over all pieces."""
    pieces = sorted(((p, i) for i, s in enumerate(sets) for p in s), key=lambda t: _start_key(t[0]))
    reach: tuple[Piece, int] | None = None
    for p, i in pieces:
        if reach is not None:
            q, j = reach
            if p.lo < q.hi or (p.lo == q.hi and not p.lo_open and not q.hi_open):
                both = intersect([p], [q])
                return (min(i, j), max(i, j), both[0].point())
        if reach is None or _end_key(p) > _end_key(reach[0]):
            reach = (p, i)
    return None
