"""Exact interval reasoning for partitions of one real reading compared with constants.

A predicate built from `x < c`, `x <= c`, `x == c`, ... with `and`, `or`, `not` holds on a
finite union of intervals of the extended real line [-inf, +inf] (an infinity is a
reading too, where no range is declared). Computing those unions and sweeping them
decides disjointness and completeness in O(n log n), where a solver would take a query
over n disjuncts.

The constant c is the value the C compares with, and the comparison of a machine number
with it is exact, so the sets are exactly the readings that satisfy the predicates. But a
reading is a machine number (a double, or a single under --real float): a gap or an
overlap counts only where it holds one, and a witness is one (`machine_point`)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from .. import ast as A
from ..expr.literals import greatest_below, least_above, next_real, to_real

INF = math.inf


@dataclass(frozen=True, order=True)
class Piece:
    """An interval of the extended real line; an infinite end is closed when the infinity
    itself belongs to it."""

    lo: float
    lo_open: bool
    hi: float
    hi_open: bool

    def empty(self) -> bool:
        return self.lo > self.hi or (self.lo == self.hi and (self.lo_open or self.hi_open))

    def machine_ends(self, real: str) -> tuple[float, float]:
        """The least and greatest machine numbers inside (lo > hi when there is none)."""
        return least_above(self.lo, real, self.lo_open), greatest_below(self.hi, real, self.hi_open)

    def holds_machine_number(self, real: str) -> bool:
        lo, hi = self.machine_ends(real)
        return lo <= hi

    def machine_point(self, real: str) -> float | None:
        """A machine number inside, as short to write as one is: a closed end, else a
        decimal of few digits near the middle (one beyond a finite end where the piece
        reaches an infinity); a finite one where there is one. None when it holds none."""
        lo, hi = self.machine_ends(real)
        if lo > hi:
            return None
        flo = lo if math.isfinite(lo) else next_real(lo, real, True)
        fhi = hi if math.isfinite(hi) else next_real(hi, real, False)
        if flo > fhi:
            return lo  # only an infinity
        if not self.lo_open and math.isfinite(lo):
            return lo
        if not self.hi_open and math.isfinite(hi):
            return hi
        if math.isfinite(self.lo) and math.isfinite(self.hi):
            target = flo / 2 + fhi / 2
        elif math.isfinite(self.lo):
            target = flo + max(1.0, abs(flo))
        elif math.isfinite(self.hi):
            target = fhi - max(1.0, abs(fhi))
        else:
            target = 0.0
        if not math.isfinite(target):
            target = flo / 2 + fhi / 2
        for guess in [0.0] + [float(f"{target:.{d}g}") for d in range(1, 18)]:
            x = to_real(guess, real)
            if flo <= x <= fhi:
                return x
        return flo


Set = list[Piece]  # sorted, disjoint, non-empty pieces
REAL_LINE: Set = [Piece(-INF, False, INF, False)]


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
    lo, lo_open = -INF, False
    for p in s:
        gaps.append(Piece(lo, lo_open, p.lo, not p.lo_open))
        lo, lo_open = p.hi, not p.hi_open
    gaps.append(Piece(lo, lo_open, INF, False))
    return intersect(normalize(gaps), within)


def intersect(a: Set, b: Set) -> Set:
    """The pieces of both, by a merge of the two sorted lists."""
    out = []
    i = j = 0
    while i < len(a) and j < len(b):
        p, q = a[i], b[j]
        lo, lo_open = max((p.lo, p.lo_open), (q.lo, q.lo_open))
        hi, hi_closed = min((p.hi, not p.hi_open), (q.hi, not q.hi_open))
        piece = Piece(lo, lo_open, hi, not hi_closed)
        if not piece.empty():
            out.append(piece)
        if _end_key(p) < _end_key(q):
            i += 1
        else:
            j += 1
    return normalize(out)


def union(a: Set, b: Set) -> Set:
    return normalize(a + b)


def machine_pieces(s: Set, real: str) -> Set:
    """The pieces that hold a machine number."""
    return [p for p in s if p.holds_machine_number(real)]


class NotIntervals(Exception):
    """The predicate is not a boolean combination of comparisons of x with constants."""


_FLIP = {"<": ">", "<=": ">=", ">": "<", ">=": "<=", "==": "==", "!=": "!="}


def _atom(op: str, c: float) -> Set:
    return {"<": [Piece(-INF, False, c, True)], "<=": [Piece(-INF, False, c, False)],
            ">": [Piece(c, True, INF, False)], ">=": [Piece(c, False, INF, False)],
            "==": [Piece(c, False, c, False)],
            "!=": [Piece(-INF, False, c, True), Piece(c, True, INF, False)]}[op]


def pred_set(e: A.Expr, var: str, compared: Callable[[str, A.Expr], float]) -> Set:
    """Where pred e holds, as intervals of the real reading `var`. `compared(op, side)` is
    the value the C compares the reading with (`x op side`), or raises NotIntervals."""
    if isinstance(e, A.BoolLit):
        return list(REAL_LINE) if e.value else []
    if isinstance(e, A.Unary) and e.op == "not":
        return complement(pred_set(e.operand, var, compared))
    if isinstance(e, A.Binary) and e.op in ("and", "or"):
        a, b = pred_set(e.left, var, compared), pred_set(e.right, var, compared)
        return intersect(a, b) if e.op == "and" else union(a, b)
    if isinstance(e, A.Binary) and e.op in _FLIP:
        left_is_var = isinstance(e.left, A.Name) and e.left.name == var
        right_is_var = isinstance(e.right, A.Name) and e.right.name == var
        if left_is_var == right_is_var:
            raise NotIntervals()
        op = e.op if left_is_var else _FLIP[e.op]
        c = compared(op, e.right if left_is_var else e.left)
        if math.isnan(c):
            raise NotIntervals()
        return _atom(op, c)
    raise NotIntervals()


def first_overlap(sets: list[Set], real: str) -> tuple[int, int, float] | None:
    """Two subspaces that share a machine number, and that number: one sweep over all
    pieces. Each piece is compared with the piece reaching furthest before it: whatever it
    shares with any earlier piece it shares with that one."""
    pieces = sorted(((p, i) for i, s in enumerate(sets) for p in s), key=lambda t: _start_key(t[0]))
    reach: tuple[Piece, int] | None = None
    for p, i in pieces:
        if reach is not None:
            q, j = reach
            both = intersect([p], [q])
            if both:
                x = both[0].machine_point(real)
                if x is not None:
                    return (min(i, j), max(i, j), x)
        if reach is None or _end_key(p) > _end_key(reach[0]):
            reach = (p, i)
    return None


def overlaps(sets: list[Set], real: str) -> Set:
    """Every piece where two subspaces share a machine number (for a picture)."""
    out: Set = []
    for i in range(len(sets)):
        for j in range(i + 1, len(sets)):
            out += machine_pieces(intersect(sets[i], sets[j]), real)
    return normalize(out)
