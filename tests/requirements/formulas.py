"""Random requirements for the differential tests: formulas of depth <= 4 over every
operator, with bounds of 0 to 50 periods, written as .react and as rtamt's STL (whose
discrete-time offline robustness is the reference the monitors are held to)."""

from __future__ import annotations

import random
from dataclasses import dataclass

REALS = ("x", "y")  # real receptors
BOOLS = ("g", "h")  # bool receptors
CONSTANTS = (-1, 0, 0.5, 1, 2, 3.25)
UNARY = ("not", "prev", "once", "historically", "always", "eventually")
BINARY = ("and", "or", "->", "since")


@dataclass(frozen=True)
class F:
    """A formula: op, operands, bounds in periods (hi None: inf), or an atom's text."""

    op: str
    args: tuple["F", ...] = ()
    lo: int = 0
    hi: int | None = None
    atom: str = ""

    def react(self) -> str:
        if self.op == "atom":
            return self.atom
        if self.op == "not":
            return f"not ({self.args[0].react()})"
        if self.op == "prev":
            return f"prev ({self.args[0].react()})"
        if self.op in ("and", "or", "->"):
            return f"({self.args[0].react()}) {self.op} ({self.args[1].react()})"
        if self.op == "since":
            return f"({self.args[0].react()}) since{self.interval()} ({self.args[1].react()})"
        return f"{self.op}{self.interval()} ({self.args[0].react()})"

    def interval(self) -> str:
        hi = "inf)" if self.hi is None else f"{self.hi} periods]"
        return f"[{self.lo} periods, {hi}"

    def rtamt(self) -> str:
        """The same formula in rtamt's syntax. rtamt's bounds are closed and finite: an
        open one is written with operators that mean the same, value for value."""
        if self.op == "atom":  # rtamt's != is !==
            text = self.atom.replace("!=", "!==")
            return f"not({text[4:]})" if text.startswith("not ") else text
        a = [x.rtamt() for x in self.args]
        if self.op == "not":
            return f"not({a[0]})"
        if self.op == "prev":
            return f"prev({a[0]})"
        if self.op in ("and", "or", "->"):
            return f"({a[0]}) {self.op} ({a[1]})"
        lo, hi = self.lo, self.hi
        if self.op == "since":
            if hi is not None:
                return f"({a[0]}) since[{lo},{hi}] ({a[1]})"
            if lo == 0:
                return f"({a[0]}) since ({a[1]})"
            # phi since[a, inf) psi: phi held in the last a periods, and phi since psi a ago
            return f"(historically[0,{lo - 1}]({a[0]})) and (once[{lo},{lo}](({a[0]}) since ({a[1]})))"
        if hi is not None:
            return f"{self.op}[{lo},{hi}]({a[0]})"
        assert self.op in ("once", "historically")
        inner = f"{self.op}({a[0]})"
        return inner if lo == 0 else f"{self.op}[{lo},{lo}]({inner})"

    def horizon(self) -> int:
        below = max((x.horizon() for x in self.args), default=0)
        return below + (self.hi or 0) if self.op in ("always", "eventually") else below


def atom(rng: random.Random, nan: bool = False) -> F:
    if nan and rng.random() < 0.3:  # NaN where x < 0
        return F("atom", atom=f"sqrt({rng.choice(REALS)}) {rng.choice(('<', '>=', '=='))} {rng.choice(CONSTANTS)}")
    if rng.random() < 0.3:
        b = rng.choice(BOOLS)
        return F("atom", atom=b if rng.random() < 0.7 else f"not {b}")
    x = rng.choice(REALS)
    op = rng.choice(("<", "<=", ">", ">=", "<", ">", "==", "!="))
    c = rng.choice(CONSTANTS)
    if rng.random() < 0.15:  # both sides read
        return F("atom", atom=f"{x} {op} {rng.choice(REALS)} + {c}")
    return F("atom", atom=f"{x} {op} {c}")


def bounds(rng: random.Random, unbounded: bool) -> tuple[int, int | None]:
    lo = rng.choice((0, 0, 1, 2, rng.randint(0, 50)))
    if unbounded and rng.random() < 0.25:
        return lo, None
    hi = lo + rng.choice((0, 1, 3, rng.randint(0, 50 - lo)))
    return lo, min(hi, 50)


def formula(rng: random.Random, depth: int, nan: bool = False) -> F:
    """A random formula; `nan`: some atoms are NaN at some periods (sqrt of a negative)."""
    if depth == 0 or rng.random() < 0.2:
        return atom(rng, nan)
    if rng.random() < 0.55:
        op = rng.choice(UNARY)
        child = formula(rng, depth - 1, nan)
        if op in ("not", "prev"):
            return F(op, (child,))
        lo, hi = bounds(rng, op in ("once", "historically"))
        return F(op, (child,), lo, hi)
    op = rng.choice(BINARY)
    a, b = formula(rng, depth - 1, nan), formula(rng, depth - 1, nan)
    if op == "since":
        lo, hi = bounds(rng, True)
        return F(op, (a, b), lo, hi)
    return F(op, (a, b))


def spec(name: str, formulas: list[F]) -> str:
    lines = [f"controller {name}", "period 1 s"]
    lines += [f"receptor {x} : real" for x in REALS] + [f"receptor {b} : bool" for b in BOOLS]
    lines += ["effector e"]
    lines += [f"require r{i}: {f.react()}" for i, f in enumerate(formulas)]
    lines += ["task go until time > 1e9 {", "  main reaction m { repeat { e += 1 } }", "}"]
    return "\n".join(lines) + "\n"


def trace(rng: random.Random, n: int, nan: bool = False) -> list[dict[str, float]]:
    """n periods of readings: reals drawn from the constants (ties) and around them (with
    `nan`, the formulas' sqrt makes the negative ones NaN)."""
    rows = []
    for _ in range(n):
        row: dict[str, float] = {}
        for x in REALS:
            row[x] = rng.choice(CONSTANTS) if rng.random() < 0.5 else round(rng.uniform(-2, 4), rng.choice((1, 3, 17)))
        for b in BOOLS:
            row[b] = float(rng.random() < 0.5)
        rows.append(row)
    return rows
