"""A partition's predicates evaluated as the interpreter evaluates them: the same Python
text (expr.pyexpr, through the one table of built-ins), the same arithmetic (expr.arith,
every real result rounded to a single under --real float), the same names (R['x'],
V['v'], P['p'], PREV['x']), and the virtuals that a proof unfolds computed from their
definitions in dependency order, as step 2 of a period computes them.

The enumerating prover classifies every reading of a finite domain with it; every
witness, whichever prover found it, is evaluated with it before it is printed."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

from .. import ast as A
from ..expr.arith import Fault, Value, runtime
from ..expr.literals import int_to_float32, to_float32, to_real
from ..expr.pyexpr import PyExpr
from .model import Model
from .readings import Reading
from .walk import names_in

SPACES = {"receptor": "R", "memory": "M", "param": "P", "virtual": "V", "effector": "E"}


def interp_name(model: Model, x: A.Expr, local: dict[str, str] | None = None) -> str:
    """The interpreter's Python name of a Name or Field: R['x'], E['robot.x'], DT ..."""
    if isinstance(x, A.Field):
        return f"E[{x.base + '.' + x.component!r}]"
    assert isinstance(x, A.Name)
    if local and x.name in local:
        return "L"
    if x.name == "time":
        return "T"
    if x.name == "dt":
        return "DT"
    sym = model.symbols[x.name]
    if sym.kind == "const":
        return repr(model.const_values[x.name])
    return f"{SPACES[sym.kind]}[{x.name!r}]"


def python_text(model: Model, e: A.Expr, real: str, local: dict[str, str] | None = None,
                printer: type[PyExpr] = PyExpr) -> str:
    """e as the interpreter's Python: the text lowering gives the IR (`printer`: PyExpr, or
    one of its kind that prints some nodes its own way, as a requirement's atoms do)."""
    return printer(model.kind, lambda x: interp_name(model, x, local), lambda n: f"PREV[{n!r}]",
                  single=real == "float", constant=model.fold).expr(e)


def as_real_text(py: str, real: str) -> str:
    """An int's Python value as a real: a float, and under --real float the nearest single."""
    return f"f32i({py})" if real == "float" else f"float({py})"


def virtual_text(model: Model, v: A.Virtual, real: str) -> str:
    """A virtual's definition as it is stored: an int expression of a real virtual converted."""
    text = python_text(model, v.expr, real)
    ty = model.symbols[v.name].ty
    if ty is not None and ty.kind == "real" and model.kind(v.expr) == "int":
        return as_real_text(text, real)
    return text


@dataclass(frozen=True)
class FaultRule:
    """What the C tests of a virtual that a partition names: a real's NaN, and a declared
    range (never of a bits() without a declared type, which cannot leave its own)."""

    name: str
    nan: bool
    lo: Value | None = None
    hi: Value | None = None

    def faults(self, v: Value) -> bool:
        if self.nan and math.isnan(v):  # type: ignore[arg-type]
            return True
        return self.lo is not None and (v < self.lo or v > self.hi)  # type: ignore[operator]


def fault_rule(model: Model, name: str) -> FaultRule | None:
    sym = model.symbols[name]
    ty = sym.ty
    assert ty is not None
    natural_bits = model.bits_definition(name) is not None and sym.decl.type is None  # type: ignore[attr-defined]
    ranged = ty.lo is not None and not natural_bits
    if ty.kind != "real" and not ranged:
        return None
    return FaultRule(name, ty.kind == "real", ty.lo if ranged else None, ty.hi if ranged else None)


def named_virtuals(model: Model, preds: list[A.Expr]) -> list[str]:
    """The virtuals the predicates name, in order of first mention."""
    out: list[str] = []
    for p in preds:
        for n in names_in(p):
            sym = model.symbols.get(n.name) if isinstance(n, A.Name) else None
            if sym is not None and sym.kind == "virtual" and n.name not in out:
                out.append(n.name)
    return out


def namespace(model: Model, real: str) -> dict[str, object]:
    """What the interpreter's texts call, with the period as the real type holds it."""
    ns = runtime()
    ns.update(f32=to_float32, f32i=int_to_float32, DT=to_real(model.period_seconds, real))
    return ns


class Evaluator:
    """A proof's predicates over its readings. `unfolded` are the virtuals computed from
    their definitions (in dependency order) rather than read as free readings; `checked`
    those whose NaN or range the C tests because the partition names them."""

    def __init__(self, model: Model, preds: list[A.Expr], readings: dict[str, Reading],
                 unfolded: list[str] = (), real: str | None = None):  # type: ignore[assignment]
        self.m, self.preds, self.readings = model, preds, readings
        self.real = real or model.real
        self.ns = namespace(model, self.real)
        order = {v.name: v for v in model.virtual_order}
        self.unfolded = [v for v in model.virtual_order if v.name in set(unfolded)]
        self.virtuals = [(v.name, self._compile(virtual_text(model, order[v.name], self.real)),
                          model.symbols[v.name].ty.kind == "real") for v in self.unfolded]  # type: ignore[union-attr]
        self.rules = [r for r in (fault_rule(model, n) for n in named_virtuals(model, preds)
                                  if n in set(unfolded)) if r is not None]
        self.fns = [self._compile(python_text(model, p, self.real)) for p in preds]

    def _compile(self, text: str) -> Callable[..., Value]:
        return eval(f"lambda R, P, V, PREV: {text}", dict(self.ns))  # noqa: S307 - printed from the checked AST

    def spaces(self, values: dict[str, Value]) -> tuple[dict, dict, dict, dict]:
        """The interpreter's R, P, V and PREV for a reading, the unfolded virtuals computed
        (Fault: computing one faults, as the C's period would)."""
        R: dict[str, Value] = {}
        P: dict[str, Value] = {}
        V: dict[str, Value] = {}
        PREV: dict[str, Value] = {}
        for key, r in self.readings.items():
            v = values[key]
            if r.previous:
                PREV[r.name] = v
            else:
                {"receptor": R, "param": P, "virtual": V}[r.kind][r.name] = v
        for name, fn, real in self.virtuals:
            value = fn(R, P, V, PREV)
            V[name] = to_real(float(value), self.real) if real else value
        return R, P, V, PREV

    def holding(self, values: dict[str, Value]) -> list[int] | None:
        """The indices of the predicates that hold at a reading, or None for a fault
        reading: computing a virtual or a predicate faults, or a virtual the partition
        names is NaN or outside its range."""
        try:
            R, P, V, PREV = self.spaces(values)
            if any(rule.faults(V[rule.name]) for rule in self.rules):
                return None
            return [i for i, f in enumerate(self.fns) if _all_evaluated(f, R, P, V, PREV)]
        except Fault:
            return None

    def value_of(self, name: str, values: dict[str, Value]) -> Value | str:
        """An unfolded virtual's value at a reading (or why it has none: the fault)."""
        try:
            return self.spaces(values)[2][name]
        except Fault as e:
            return e.reason


def _all_evaluated(f, R, P, V, PREV) -> bool:
    return bool(f(R, P, V, PREV))
