"""Readings worth trying before a solver is asked, and witnesses made plainer: a reading
that the interpreter's arithmetic puts in two subspaces, in none, or in a subspace is an
answer by itself (it is a reading of the machine), and a witness is easier to read as 0,
1, 0.5 or a decimal of few digits, where that still lies where the message says."""

from __future__ import annotations

import itertools
import math
import random

from .. import ast as A
from ..expr.arith import Value
from ..expr.literals import next_real, to_real
from .evaluate import Evaluator
from .model import Model
from .readings import Reading, as_read
from .walk import children

SAMPLE_WORK = 200_000  # readings x predicates tried before z3 is asked


def constants_in(model: Model, exprs: list[A.Expr]) -> list[float]:
    """The finite numbers the expressions name (literals, consts, constant parts)."""
    out: set[float] = set()
    todo = list(exprs)
    while todo:
        e = todo.pop()
        v = model.fold(e) if not isinstance(e, A.Number) else e.value
        if v is not None and not isinstance(v, bool) and math.isfinite(v):
            out.add(float(v))
        else:
            todo.extend(children(e))
    return sorted(out)


def candidates(r: Reading, constants: list[float], real: str) -> list[Value]:
    """Values of a reading worth trying first: the plain ones, the domain's ends, and the
    predicates' constants with their neighbouring machine numbers."""
    if r.ty.kind == "bool":
        return [False, True]
    if r.ty.kind == "int":
        lo, hi = r.int_bounds(real)
        picks = [0, 1, -1, 2, lo, hi] + [int(f(c)) + d for c in constants if abs(c) < 9e18
                                            for f in (math.floor, math.ceil) for d in (-1, 0, 1)]
        return [v for v in dict.fromkeys(picks) if lo <= v <= hi and (r.represented(real) or as_read(v, real) == v)]
    lo, hi = r.real_bounds(real)
    picks = [0.0, 1.0, -1.0, 0.5, -0.5, 2.0]
    for c in constants:
        x = to_real(c, real)
        picks += [x, next_real(x, real, True), next_real(x, real, False), -x, x / 2, x * 2, x + 1, x - 1]
    picks += [lo, hi, next_real(lo, real, True), next_real(hi, real, False)]
    out = dict.fromkeys(to_real(v, real) for v in picks if not math.isnan(v))  # the plainest first
    return [v for v in out if lo <= v <= hi]


def samples(readings: dict[str, Reading], constants: list[float], real: str, n_preds: int):
    """Readings to evaluate before asking z3: every combination of the candidates, or as
    many of them as SAMPLE_WORK allows, drawn the same way every time."""
    keys = list(readings)
    pools = [candidates(r, constants, real) for r in readings.values()]
    budget = max(1, SAMPLE_WORK // max(n_preds, 1))
    if math.prod(len(p) for p in pools) <= budget:
        for combo in itertools.product(*pools):
            yield dict(zip(keys, combo))
        return
    rng = random.Random(0)
    for _ in range(budget):
        yield {k: rng.choice(p) for k, p in zip(keys, pools)}


def plainer(ev: Evaluator, w: dict, same) -> dict:
    """The witness with each number replaced by a plainer one (0, 1, a decimal of fewer
    digits) where the interpreter's arithmetic still puts it where `same` says."""
    for key, r in ev.readings.items():
        v = w[key]
        if r.ty.kind == "bool":
            continue
        for guess in _plain_numbers(v, r.ty.kind):
            if guess == v and math.copysign(1.0, guess) == math.copysign(1.0, v):
                break  # nothing plainer holds: v is as plain as it gets
            trial = dict(w, **{key: guess})
            if _in_domain(r, guess, ev.real) and same(ev.holding(trial)):
                w = trial
                break
    return w


def _plain_numbers(v, kind: str):
    """Numbers a person would rather read than v, the plainest first: 0, 1, 0.5, powers
    of ten (of v's sign first), then v itself in fewer digits."""
    if kind == "int":
        yield from (c for c in (0, 1, -1, 2, -2, 10, -10, 100) if c != v)
        return
    sign = -1.0 if math.copysign(1.0, v) < 0 else 1.0
    yield from (0.0, sign, -sign, sign * 0.5, -sign * 0.5, sign * 2.0, -sign * 2.0)
    for k in sorted(range(-30, 31), key=abs):
        yield sign * 10.0 ** k
    if math.isfinite(v):
        for digits in range(1, 17):
            yield float(f"{v:.{digits}g}")


def _in_domain(r: Reading, v: Value, real: str) -> bool:
    if r.ty.kind == "real":
        lo, hi = r.real_bounds(real)
        return to_real(v, real) == v and lo <= v <= hi  # type: ignore[arg-type]
    lo, hi = r.int_bounds(real)
    return lo <= v <= hi  # type: ignore[operator]
