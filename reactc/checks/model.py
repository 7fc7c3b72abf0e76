"""What the checks learn about a spec: symbols, types, constant values, orders."""

from __future__ import annotations

from dataclasses import dataclass, field

from .. import ast as A


@dataclass(frozen=True)
class Ty:
    """A value type: bool, int or real, with an optional declared range [lo, hi]."""

    kind: str
    lo: int | float | None = None
    hi: int | float | None = None

    @property
    def numeric(self) -> bool:
        return self.kind in ("int", "real")

    def __str__(self) -> str:
        if self.lo is not None and self.hi is not None:
            return f"{self.kind} [{self.lo} .. {self.hi}]"
        return self.kind


BOOL, INT, REAL = Ty("bool"), Ty("int"), Ty("real")

BUILTIN_VALUES = {"time": REAL, "dt": REAL}
BUILTIN_FUNCS = {"bits", "rise", "fall", "abs", "min", "max", "sqrt", "sin", "cos", "tan",
                 "atan2", "floor", "ceil", "clamp"}
BUILTINS = set(BUILTIN_VALUES) | BUILTIN_FUNCS


@dataclass
class Symbol:
    """A declared name. kind: const param effector receptor memory virtual."""

    kind: str
    name: str
    decl: A.Node
    ty: Ty | None = None  # filled by the type pass (effectors are real)


@dataclass
class Model:
    """The checked spec: the AST plus everything the passes derived from it."""

    spec: A.Spec
    symbols: dict[str, Symbol] = field(default_factory=dict)
    types: dict[A.Expr, Ty] = field(default_factory=dict)  # every checked expression
    const_values: dict[str, int | float | bool] = field(default_factory=dict)
    param_defaults: dict[str, int | float | bool] = field(default_factory=dict)
    virtual_order: list[A.Virtual] = field(default_factory=list)  # dependency order
    period_seconds: float = 0.0
    # (task name, subspace ident) of subspaces proven empty, for lowering to skip nothing
    empty_subspaces: set[tuple[str, str]] = field(default_factory=set)

    def lookup(self, name: str) -> Symbol | None:
        return self.symbols.get(name)

    def effector(self, name: str) -> A.Effector | None:
        sym = self.symbols.get(name)
        return sym.decl if sym is not None and sym.kind == "effector" else None  # type: ignore[return-value]

    def task(self, name: str) -> A.Task | None:
        return next((t for t in self.spec.tasks if t.name == name), None)
