"""Property tests of the partition proof against the machine: random partitions over one
to three real readings, with + - * /, abs, min, max, clamp and if, constants from 1e-300
to 1e300 (near-ties included: a constant and its neighbouring machine numbers), checked
in double and in float, then held to what the machine computes:

- where the checker reports no gap (and no otherwise takes one), no drawn reading lies in
  no subspace; where it reports no overlap, none lies in two; a subspace it says can never
  hold, no drawn reading satisfies;
- a witness lies where the message says (in both subspaces, or in none).

The draws: 10^5 readings per spec, a mixture of uniform values (of the declared range, or
log-uniform magnitudes over the whole type), every constant's neighbours (nextafter +-k,
and of sums and quotients of constants, where a boundary of e.g. x + c1 < c2 lies), the
range ends, 0, -0, the infinities, and readings equal to each other.

How the draws are classified: vectorised, with numpy's float64 and float32 arithmetic,
which is the same IEEE arithmetic, rounding to nearest with ties to even, as the C and the
interpreter (a comparison of a float with a constant is made exactly in float64, as the
C's cut at a single makes it). That evaluator is written here from the language's rules,
independently of reactc; `test_the_vectorised_evaluator_agrees_with_the_interpreter` ties
it to the interpreter's own evaluation (checks/evaluate.py, the text `reactc interp`
runs), predicate for predicate, on a sample of every spec's draws with NaN, infinities
and -0 among them. A few hundred specs in the core run, ten times as many with --many.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from reactc.checks.proof import TaskProof
from reactc.driver import front_end

MANY = 10  # how many more specs --many draws
BATCHES = 10
SPECS_PER_BATCH = 12
DRAWS = 100_000
RLIMIT = "1000000"  # a query that takes longer leaves its spec out (counted, and few)


# ---- expressions -----------------------------------------------------------------------

@dataclass(frozen=True)
class Var:
    name: str


@dataclass(frozen=True)
class Const:
    value: float


@dataclass(frozen=True)
class Op:
    op: str  # + - * / abs min max clamp if neg
    args: tuple


@dataclass(frozen=True)
class Cmp:
    op: str
    left: object
    right: object


@dataclass(frozen=True)
class Logic:
    op: str  # and or not
    args: tuple


def text(e) -> str:
    if isinstance(e, Var):
        return e.name
    if isinstance(e, Const):
        return repr(e.value) if e.value >= 0 else f"({e.value!r})"
    if isinstance(e, Cmp):
        return f"{text(e.left)} {e.op} {text(e.right)}"
    if isinstance(e, Logic):
        if e.op == "not":
            return f"not ({text(e.args[0])})"
        return f"({text(e.args[0])}) {e.op} ({text(e.args[1])})"
    if e.op in "+-*/":
        return f"({text(e.args[0])} {e.op} {text(e.args[1])})"
    if e.op == "neg":
        return f"(-{text(e.args[0])})"
    if e.op == "if":
        return f"(if {text(e.args[0])} then {text(e.args[1])} else {text(e.args[2])})"
    return f"{e.op}({', '.join(text(a) for a in e.args)})"


class Machine:
    """The language's reals as numpy evaluates them: float64, or float32 for --real float."""

    def __init__(self, real: str):
        self.real = real
        self.F = np.float64 if real == "double" else np.float32

    def value(self, e, env: dict[str, np.ndarray]) -> np.ndarray:
        F = self.F
        if isinstance(e, Var):
            return env[e.name]
        if isinstance(e, Const):
            with np.errstate(all="ignore"):
                return F(e.value)  # the C's literal: the nearest value of the type (1e300f is inf)
        a = [self.value(x, env) if not isinstance(x, (Cmp, Logic)) else self.holds(x, env) for x in e.args]
        with np.errstate(all="ignore"):
            if e.op == "+":
                return F(a[0] + a[1])
            if e.op == "-":
                return F(a[0] - a[1])
            if e.op == "*":
                return F(a[0] * a[1])
            if e.op == "/":
                return F(np.divide(a[0], a[1]))
            if e.op == "neg":
                return F(-a[0])
            if e.op == "abs":
                return np.abs(a[0])
            if e.op == "min":
                return np.where(a[1] < a[0], a[1], a[0])  # (b < a) ? b : a
            if e.op == "max":
                return np.where(a[1] > a[0], a[1], a[0])
            if e.op == "clamp":
                low = np.where(a[1] > a[0], a[1], a[0])
                return np.where(a[2] < low, a[2], low)
            if e.op == "if":
                return np.where(a[0], a[1], a[2])
        raise AssertionError(e)

    def holds(self, p, env: dict[str, np.ndarray]) -> np.ndarray:
        if isinstance(p, Logic):
            if p.op == "not":
                return ~self.holds(p.args[0], env)
            a, b = self.holds(p.args[0], env), self.holds(p.args[1], env)
            return (a & b) if p.op == "and" else (a | b)
        left, right = p.left, p.right
        if self.real == "float" and p.op in ("<", "<=", ">", ">=") and (isinstance(left, Const) != isinstance(right, Const)):
            # a float against a constant: compared exactly (the C's cut at a single)
            a = np.float64(left.value) if isinstance(left, Const) else self.value(left, env).astype(np.float64)
            b = np.float64(right.value) if isinstance(right, Const) else self.value(right, env).astype(np.float64)
        else:
            a, b = self.value(left, env), self.value(right, env)
        with np.errstate(all="ignore"):
            out = {"<": np.less, "<=": np.less_equal, ">": np.greater, ">=": np.greater_equal,
                   "==": np.equal, "!=": np.not_equal}[p.op](a, b)
        return np.broadcast_to(out, next(iter(env.values())).shape)


# ---- random specs ----------------------------------------------------------------------

@dataclass
class Spec:
    readings: dict[str, tuple[float, float] | None]  # name -> declared range, or None
    preds: list  # None for an otherwise
    constants: list[float]

    def text(self) -> str:
        decls = [f"receptor {n} : real" + (f" [{r[0]!r} .. {r[1]!r}]" if r else "") for n, r in self.readings.items()]
        rules = [f"    S{i}: {'otherwise' if p is None else text(p)} -> {'continue' if i == 0 else 'fix'}"
                 for i, p in enumerate(self.preds)]
        return "\n".join(["controller p", "period 10 ms", "effector m", *decls, "task go {", "  partition {",
                          *rules, "  }", "  main reaction r { step { m += 1 } }",
                          "  reaction fix { step { m -= 1 } }", "}", ""])


def _constant(rng: random.Random) -> float:
    kind = rng.random()
    if kind < 0.4:
        return rng.choice([0.0, 1.0, 2.0, 0.5, 3.0, 10.0, 0.1, 0.3, 1e7, 1e16, 100.0])
    if kind < 0.7:
        return round(rng.uniform(-10, 10), rng.randint(0, 3))
    return math.copysign(10.0 ** rng.uniform(-300, 300), rng.choice([-1, 1]))


def _expr(rng: random.Random, names: list[str], constants: list[float], depth: int):
    if depth == 0 or rng.random() < 0.3:
        return Var(rng.choice(names))
    op = rng.choice(["+", "-", "*", "/", "+", "-", "abs", "min", "max", "clamp", "if", "neg"])
    x = _expr(rng, names, constants, depth - 1)

    def const() -> Const:
        c = _constant(rng)
        constants.append(c)
        return Const(c)

    if op in ("*", "/"):  # a reading times or over a constant: a product of readings is left to --many
        c = const()
        return Op(op, (x, c) if op == "*" or rng.random() < 0.7 else (c, x))
    if op in ("+", "-"):
        other = _expr(rng, names, constants, depth - 1) if rng.random() < 0.5 else const()
        return Op(op, (x, other))
    if op in ("abs", "neg"):
        return Op(op, (x,))
    if op in ("min", "max"):
        return Op(op, (x, _expr(rng, names, constants, depth - 1) if rng.random() < 0.5 else const()))
    if op == "clamp":
        lo, hi = sorted([_constant(rng), _constant(rng)])
        constants += [lo, hi]
        return Op(op, (x, Const(lo), Const(hi)))
    c = const()
    return Op("if", (Cmp(rng.choice(["<", ">="]), Var(rng.choice(names)), c), x,
                     _expr(rng, names, constants, depth - 1)))


def _near(rng: random.Random, c: float) -> float:
    """c, or a neighbouring double a few steps away: a near-tie."""
    for _ in range(rng.choice([0, 0, 1, 2])):
        c = math.nextafter(c, rng.choice([-math.inf, math.inf]))
    return c


def random_spec(seed: int) -> Spec:
    rng = random.Random(seed)
    names = ["x", "y", "z"][:rng.choice([1, 1, 2, 2, 3])]
    readings: dict[str, tuple[float, float] | None] = {}
    constants: list[float] = []
    for n in names:
        if rng.random() < 0.3:
            lo, hi = sorted([_constant(rng), _constant(rng)])
            readings[n] = (lo, hi) if lo < hi else None
        else:
            readings[n] = None
    e = Var(names[0]) if rng.random() < 0.35 else _expr(rng, names, constants, rng.choice([1, 2]))
    cuts = sorted({_near(rng, _constant(rng)) for _ in range(rng.randint(1, 4))})
    constants += cuts
    preds: list = []
    for i in range(len(cuts) + 1):
        lo_op = rng.choice([">=", ">=", ">"]) if i > 0 else None
        hi_op = rng.choice(["<", "<", "<="]) if i < len(cuts) else None
        parts = ([Cmp(lo_op, e, Const(cuts[i - 1]))] if lo_op else []) + ([Cmp(hi_op, e, Const(cuts[i]))] if hi_op else [])
        p = parts[0] if len(parts) == 1 else Logic("and", tuple(parts))
        preds.append(Logic("not", (Cmp({"<": ">=", "<=": ">"}[hi_op], e, Const(cuts[i])),))
                     if len(parts) == 1 and hi_op and rng.random() < 0.2 else p)
    if len(preds) > 1 and rng.random() < 0.15:
        preds.pop(rng.randrange(len(preds)))  # a gap
    if rng.random() < 0.1:
        preds.insert(0, Cmp(rng.choice(["<", ">", "=="]), Var(rng.choice(names)), Const(_constant(rng))))
    if rng.random() < 0.25:
        preds.append(None)  # an otherwise
    return Spec(readings, preds, constants)


# ---- draws -------------------------------------------------------------------------------

def _neighbours(values: np.ndarray, F, k: int) -> np.ndarray:
    out = [values]
    up, down = values.copy(), values.copy()
    for _ in range(k):
        up, down = np.nextafter(up, F(np.inf)), np.nextafter(down, F(-np.inf))
        out += [up, down]
    return np.concatenate(out)


def draws(spec: Spec, m: Machine, n: int, seed: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    F = m.F
    with np.errstate(all="ignore"):
        cs = np.array(spec.constants or [0.0], dtype=np.float64)
        pairs = np.concatenate([cs, -cs, np.add.outer(cs, cs).ravel(), np.subtract.outer(cs, cs).ravel(),
                                np.divide.outer(cs, cs).ravel(), np.multiply.outer(cs, cs).ravel()])
        special = np.array([0.0, -0.0, 1.0, -1.0, np.inf, -np.inf, 5e-324, -5e-324, 1.7976931348623157e308,
                            -1.7976931348623157e308, 3.4028234663852886e38, 1.401298464324817e-45])
        near = _neighbours(np.concatenate([pairs, special]).astype(F), F, 3)
    near = near[np.isfinite(near) | np.isinf(near)]
    env: dict[str, np.ndarray] = {}
    for name, rng_range in spec.readings.items():
        k = n // 3
        with np.errstate(all="ignore"):
            if rng_range is None:
                wide = np.sign(rng.uniform(-1, 1, k)) * 10.0 ** rng.uniform(-320, 309, k)
            else:
                wide = rng.uniform(rng_range[0], rng_range[1], k)
            picks = np.concatenate([wide.astype(F), rng.choice(near, n - k)])
        env[name] = picks[rng.permutation(n)]
    names = list(env)
    for a, b in zip(names, names[1:]):  # some readings equal to each other
        same = rng.random(n) < 0.1
        env[b] = np.where(same, env[a], env[b])
    return env


def inside(spec: Spec, env: dict[str, np.ndarray], m: Machine) -> np.ndarray:
    """The draws the C classifies: no NaN, within a declared range (exactly)."""
    ok = np.ones(next(iter(env.values())).shape, dtype=bool)
    for name, r in spec.readings.items():
        x = env[name]
        ok &= ~np.isnan(x)
        if r is not None:
            ok &= (x.astype(np.float64) >= r[0]) & (x.astype(np.float64) <= r[1])
    return ok


# ---- the properties ----------------------------------------------------------------------

def _check(tmp_path: Path, spec: Spec, real: str, seed: int) -> str:
    path = tmp_path / f"p{seed}.react"
    path.write_text(spec.text())
    fe = front_end(str(path), real)
    assert fe.proof is not None, [d.message for d in fe.diags.items]
    tp: TaskProof = fe.proof.tasks["go"]
    if tp.refusal is not None:
        assert "resource limit" in tp.refusal, tp.refusal
        return "undecided"
    m = Machine(real)
    preds = [(i, p) for i, p in enumerate(spec.preds) if p is not None]
    otherwise = any(p is None for p in spec.preds)
    env = draws(spec, m, DRAWS, seed)
    ok = inside(spec, env, m)
    truth = np.array([m.holds(p, env) for _, p in preds]) & ok
    count = truth.sum(axis=0)
    shown = spec.text()
    if tp.gap is None and not otherwise:
        bad = np.flatnonzero(ok & (count == 0))
        assert not bad.size, f"no gap was reported, but {_at(env, bad[0])} is in no subspace\n{shown}"
    if not tp.overlaps:
        bad = np.flatnonzero(count >= 2)
        assert not bad.size, f"no overlap was reported, but {_at(env, bad[0])} is in two subspaces\n{shown}"
    for k, (i, _) in enumerate(preds):
        if i in tp.empty:
            assert not truth[k].any(), f"S{i} can never hold, but {_at(env, np.flatnonzero(truth[k])[0])} is in it"
    for (i, j), w in tp.overlaps.items():
        at = _env_of(w.values, m)
        assert m.holds(spec.preds[i], at)[0] and m.holds(spec.preds[j], at)[0], (w.text, shown)
    if tp.gap is not None:
        at = _env_of(tp.gap.values, m)
        assert not any(m.holds(p, at)[0] for _, p in preds), (tp.gap.text, shown)
    return "ok" if tp.holds else "refused"


def _at(env: dict[str, np.ndarray], i: int) -> str:
    return ", ".join(f"{k} = {float(v[i])!r}" for k, v in env.items())


def _env_of(values: dict, m: Machine) -> dict[str, np.ndarray]:
    return {k: np.array([v], dtype=m.F) for k, v in values.items()}


def _seeds(request, batch: int) -> range:
    per = SPECS_PER_BATCH * (MANY if request.config.getoption("--many") else 1)
    return range(batch * per, (batch + 1) * per)


@pytest.mark.parametrize("real", ["double", "float"])
@pytest.mark.parametrize("batch", range(BATCHES))
def test_random_partitions_hold_in_the_machine(batch: int, real: str, tmp_path: Path, request, monkeypatch) -> None:
    monkeypatch.setenv("REACTC_SOLVER_RLIMIT", RLIMIT)
    verdicts = [_check(tmp_path, random_spec(seed), real, seed) for seed in _seeds(request, batch)]
    assert verdicts.count("undecided") <= len(verdicts) // 4, verdicts


def test_the_specs_cover_both_verdicts_and_every_method(tmp_path: Path, monkeypatch) -> None:
    """The generator is worth its time: sound and broken specs, by every method."""
    monkeypatch.setenv("REACTC_SOLVER_RLIMIT", RLIMIT)
    seen = set()
    for seed in range(20):
        path = tmp_path / f"c{seed}.react"
        path.write_text(random_spec(seed).text())
        tp = front_end(str(path)).proof.tasks["go"]
        seen.add((tp.method, tp.holds))
    assert {m for m, _ in seen} >= {"intervals", "solver"}, seen
    assert {h for _, h in seen} == {True, False}, seen


@pytest.mark.parametrize("real", ["double", "float"])
def test_the_vectorised_evaluator_agrees_with_the_interpreter(real: str, tmp_path: Path, monkeypatch) -> None:
    """numpy's arithmetic here and the interpreter's (the text `reactc interp` evaluates)
    give every predicate the same truth at the same readings, NaN, infinities and -0 among
    them: what the draws show is what the interpreter does."""
    monkeypatch.setenv("REACTC_SOLVER_RLIMIT", RLIMIT)
    m = Machine(real)
    compared = 0
    for seed in range(20):
        spec = random_spec(seed)
        path = tmp_path / f"t{seed}.react"
        path.write_text(spec.text())
        fe = front_end(str(path), real)
        tp = fe.proof.tasks["go"]
        if tp.evaluator is None:
            continue
        env = draws(spec, m, 300, seed)
        for name in env:  # NaN and -0 too: the evaluators must agree on them as well
            env[name][:3] = np.array([np.nan, -0.0, np.inf], dtype=m.F)
        preds = [(i, p) for i, p in enumerate(spec.preds) if p is not None]
        truth = [m.holds(p, env) for _, p in preds]
        for k in range(300):
            values = {name: float(env[name][k]) for name in env}
            try:
                got = [bool(f(values_of(tp, values), {}, {}, {})) for f in tp.evaluator.fns]
            except Exception as e:  # noqa: BLE001 - an evaluator that raises disagrees
                raise AssertionError(f"the interpreter raised {e!r} at {values}") from None
            assert got == [bool(t[k]) for t in truth], (values, spec.text())
            compared += 1
    assert compared > 3000, compared


def values_of(tp: TaskProof, values: dict) -> dict:
    """The interpreter's R for a reading of receptors only."""
    return {k: values[k] for k in tp.readings}
