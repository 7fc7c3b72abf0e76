"""The readings of a proof: the receptors, params and virtuals that a partition's
predicates name (and a receptor's previous reading, for rise/fall), each with its machine
domain, the values that the generated C classifies rather than calls a fault.

What the C does, and so what a domain is (docs/language.md, "Machine arithmetic"):
- a real is any value of the C's real type (double, or single under --real float) but
  NaN; an infinity is a value too where no range is declared (rc_read_real tests
  `lo <= x && x <= hi` with lo, hi = -HUGE_VAL, HUGE_VAL), and a declared range is tested
  exactly (under float at the single that keeps the test exact);
- a receptor's int is a whole value of the real type it is read as, within its range or
  within +-9e18; a param's or a free virtual's int is any int64 within its range;
- a param under --real float holds (float)value for a value --set within the declared
  range, so its bounds are the range's ends as singles;
- a bool is false or true."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable

from .. import ast as A
from ..expr.arith import INT_MAX, INT_MIN
from ..expr.literals import FLT_MAX, greatest_below, int_to_float32, least_above, to_float32
from .model import Model, Ty
from .walk import subexprs

READ_INT_LIMIT = 9.0e18  # an int receptor without a range reads whole numbers within +-9e18


@dataclass(frozen=True)
class Reading:
    """One variable of a proof: a receptor, param or virtual, or a receptor's previous value."""

    key: str  # the spec name, or "prev G1"
    name: str  # the declared name
    ty: Ty
    previous: bool = False
    kind: str = "receptor"  # receptor, param or virtual

    @property
    def finite(self) -> bool:
        return self.ty.kind == "bool" or (self.ty.kind == "int" and self.ty.lo is not None)

    @property
    def size(self) -> int:
        if self.ty.kind == "bool":
            return 2
        return int(self.ty.hi) - int(self.ty.lo) + 1  # type: ignore[arg-type]

    def values(self, real: str = "double") -> Iterable[int | bool]:
        """Every value of a finite domain (a receptor's int only where the real type holds it)."""
        if self.ty.kind == "bool":
            return (False, True)
        lo, hi = int(self.ty.lo), int(self.ty.hi)  # type: ignore[arg-type]
        if self.kind == "receptor" and max(abs(lo), abs(hi)) > exact_int_limit(real):
            return (v for v in range(lo, hi + 1) if as_read(v, real) == v)
        return range(lo, hi + 1)

    def int_bounds(self, real: str = "double") -> tuple[int, int]:
        """The least and greatest int the C classifies."""
        if self.ty.lo is not None:
            return int(self.ty.lo), int(self.ty.hi)  # type: ignore[arg-type]
        if self.kind == "receptor":
            limit = int(to_float32(READ_INT_LIMIT)) if real == "float" else int(READ_INT_LIMIT)
            return -limit, limit
        return INT_MIN, INT_MAX

    def represented(self, real: str = "double") -> bool:
        """Whether every int of its bounds is one: a receptor's ints are read as reals, so
        beyond 2^53 (2^24 under float) only some are."""
        lo, hi = self.int_bounds(real)
        return self.kind != "receptor" or max(abs(lo), abs(hi)) <= exact_int_limit(real)

    def real_bounds(self, real: str = "double") -> tuple[float, float]:
        """The least and greatest machine value the C classifies (infinities where no range
        is declared): every machine number between them, but NaN, is in the domain."""
        if self.ty.lo is None:
            return -math.inf, math.inf
        lo, hi = float(self.ty.lo), float(self.ty.hi)  # type: ignore[arg-type]
        if self.kind == "param" and real == "float":  # (float)value of a --set value in range
            return _set_single(lo), _set_single(hi)
        return least_above(lo, real, False), greatest_below(hi, real, False)


def exact_int_limit(real: str) -> int:
    """Every int up to this magnitude is a value of the real type."""
    return 2 ** 24 if real == "float" else 2 ** 53


def as_read(v: int, real: str) -> float:
    """An int as the real type holds it, in one rounding (as C converts an int64_t)."""
    return int_to_float32(v) if real == "float" else float(v)


def _set_single(v: float) -> float:
    """A double bound as set_param stores it under float: the nearest single, a finite
    value beyond the single's range refused (so the nearest it takes is +-FLT_MAX)."""
    if math.isinf(v):
        return v
    return math.copysign(FLT_MAX, v) if abs(v) > FLT_MAX else to_float32(v)


def readings_of(model: Model, preds: list[A.Expr], refuse=None) -> dict[str, Reading]:
    """The readings the predicates name, in order of first mention. `refuse(call)` is asked
    of every call of a function of readings, and may raise."""
    out: dict[str, Reading] = {}
    for p in preds:
        for x in subexprs(p):
            if isinstance(x, A.Call) and x.func in ("rise", "fall"):
                n = x.args[0].name  # type: ignore[attr-defined]
                ty = model.symbols[n].ty
                out.setdefault(n, Reading(n, n, ty))  # type: ignore[arg-type]
                out.setdefault("prev " + n, Reading("prev " + n, n, ty, previous=True))  # type: ignore[arg-type]
            elif isinstance(x, A.Call) and refuse is not None:
                if any(isinstance(y, A.Name) and model.symbols.get(y.name) is not None
                       and model.symbols[y.name].kind != "const" for y in subexprs(x)):
                    refuse(x)
            elif isinstance(x, A.Name):
                sym = model.symbols.get(x.name)
                if sym is not None and sym.kind in ("receptor", "virtual", "param"):
                    out.setdefault(x.name, Reading(x.name, x.name, sym.ty, kind=sym.kind))  # type: ignore[arg-type]
    return out
