"""Witness readings in the spec's own terms: a bits() virtual spelled out bit by bit, a
previous reading named as such, each number the shortest decimal that reads back as the
same machine number (a double, or a single under --real float); and the subspaces
nearest to a reading that lies in none."""

from __future__ import annotations

import math

from .. import ast as A
from ..expr.literals import shortest
from .model import Model
from .readings import Reading
from .walk import subexprs


def bits_parts(model: Model, name: str) -> list[str] | None:
    """The bools of `virtual name = bits(a, b, ...)`, when they are names, to spell a
    witness bit by bit."""
    e = model.bits_definition(name)
    if e is not None and all(isinstance(a, A.Name) for a in e.args):
        return [a.name for a in e.args]  # type: ignore[attr-defined]
    return None


def number(v: object, real: str = "double") -> str:
    """A value as a person types it (for a real under float: the shortest decimal that a
    reading of it, converted to a single, gives back)."""
    if isinstance(v, (bool, int, float)):
        return shortest(v, real)
    return str(v)


def describe(model: Model, readings: dict[str, Reading], values: dict[str, object], real: str = "double") -> str:
    parts = []
    for key, r in readings.items():
        v = values[key]
        if r.previous:
            parts.append(f"previous {r.name} = {number(v, real)}")
            continue
        bits = bits_parts(model, r.name)
        if bits is not None and isinstance(v, int) and not isinstance(v, bool):
            pattern = format(v, f"0{len(bits)}b")
            inner = ", ".join(f"{b} = {c}" for b, c in zip(bits, pattern))
            parts.append(f"{r.name} = 0b{pattern} ({inner})")
        else:
            parts.append(f"{r.name} = {number(v, real)}")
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
                gap = abs(a - b) if a != b else 1e-12
                total += gap if math.isfinite(gap) else 1e308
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
