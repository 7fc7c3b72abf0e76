"""Witness readings in the spec's own terms: a bits() virtual spelled out bit by bit, a
previous reading named as such, numbers as a person would type them; and the subspaces
nearest to a reading that lies in none."""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from typing import Iterable

from .. import ast as A
from ..expr.literals import shortest
from .model import Model, Ty
from .walk import subexprs


@dataclass
class Reading:
    """One variable of a proof: a receptor, virtual or param, or a receptor's previous value."""

    key: str  # the spec name, or "prev G1"
    name: str  # the declared name
    ty: Ty
    previous: bool = False

    @property
    def finite(self) -> bool:
        return self.ty.kind == "bool" or (self.ty.kind == "int" and self.ty.lo is not None)

    @property
    def size(self) -> int:
        if self.ty.kind == "bool":
            return 2
        return int(self.ty.hi) - int(self.ty.lo) + 1  # type: ignore[arg-type]

    def values(self) -> Iterable[int | bool]:
        if self.ty.kind == "bool":
            return (False, True)
        return range(int(self.ty.lo), int(self.ty.hi) + 1)  # type: ignore[arg-type]


def bits_parts(model: Model, name: str) -> list[str] | None:
    """The bools of `virtual name = bits(a, b, ...)`, when they are names, to spell a
    witness bit by bit."""
    e = model.bits_definition(name)
    if e is not None and all(isinstance(a, A.Name) for a in e.args):
        return [a.name for a in e.args]  # type: ignore[attr-defined]
    return None


def number(v: object) -> str:
    if isinstance(v, Fraction):
        f = float(v)
        return shortest(f) if Fraction(f) == v else f"{shortest(f)} (exactly {v})"
    if isinstance(v, (bool, int, float)):
        return shortest(v)
    return str(v)


def describe(model: Model, readings: dict[str, Reading], values: dict[str, object]) -> str:
    parts = []
    for key, r in readings.items():
        v = values[key]
        if r.previous:
            parts.append(f"previous {r.name} = {number(v)}")
            continue
        bits = bits_parts(model, r.name)
        if bits is not None and isinstance(v, int) and not isinstance(v, bool):
            pattern = format(v, f"0{len(bits)}b")
            inner = ", ".join(f"{b} = {c}" for b, c in zip(bits, pattern))
            parts.append(f"{r.name} = 0b{pattern} ({inner})")
        else:
            parts.append(f"{r.name} = {number(v)}")
    return ", ".join(parts) if parts else "(any reading)"


def _distance(pred: A.Expr, value_of) -> float:
    """How far a reading is from satisfying pred: the sum of its failing comparisons' gaps."""
    total = 0.0
    for x in subexprs(pred):
        if isinstance(x, A.Binary) and x.op in ("<", "<=", ">", ">=", "==", "!="):
            a, b = value_of(x.left), value_of(x.right)
            if a is None or b is None:
                continue
            holds = {"<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b, "==": a == b, "!=": a != b}[x.op]
            if not holds:
                total += abs(a - b) if a != b else 1e-12
    return total


def nearest(model: Model, subs: list[A.Subspace], readings: dict[str, Reading],
            witness: dict[str, object]) -> list[A.Subspace]:
    """The two subspaces whose predicates the witness misses by the least."""
    env = {k: float(v) for k, v in witness.items() if not readings[k].previous}  # type: ignore[arg-type]

    def value_of(e: A.Expr) -> float | None:
        if isinstance(e, A.Number):
            return float(e.value)
        if isinstance(e, A.Name):
            if e.name in env:
                return env[e.name]
            if e.name in model.const_values:
                return float(model.const_values[e.name])
        if isinstance(e, A.Unary) and e.op == "-":
            v = value_of(e.operand)
            return -v if v is not None else None
        return None

    scored = sorted((_distance(s.pred, value_of), i) for i, s in enumerate(subs))  # type: ignore[arg-type]
    return [subs[i] for _, i in scored[:2]]
