"""What the checks learn about a spec: symbols, types, constant values, orders, and the
partitions' proof (checks/proof.py, which lowering reuses to classify)."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

from .. import ast as A
from ..expr.arith import Value
from ..expr.builtins import FUNCTIONS, VALUES
from ..expr.consteval import ConstError, NotConstant, evaluate
from ..scope import Scope
from .walk import names_in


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
TYPE_NAMES = ("bool", "int", "real")  # the words a declared type may be

BUILTIN_VALUES = {name: Ty(kind) for name, kind in VALUES.items()}
BUILTIN_FUNCS = set(FUNCTIONS)  # the names, from the one table (expr/builtins.py)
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
    real: str = "double"  # the arithmetic of the proofs: the C's real type (double or float)
    symbols: dict[str, Symbol] = field(default_factory=dict)
    types: dict[A.Expr, Ty] = field(default_factory=dict)  # every checked expression
    const_values: dict[str, Value] = field(default_factory=dict)
    param_defaults: dict[str, Value] = field(default_factory=dict)
    virtual_order: list[A.Virtual] = field(default_factory=list)  # dependency order
    period_seconds: float = 0.0
    proof: object = None  # the partitions' Proof (checks/proof.py), once that pass has run
    requirements: list = field(default_factory=list)  # checks.requirements.Requirement, in source order

    @cached_property
    def scope(self) -> Scope:
        """What each name of the spec stands for (scope.py, which the language server shares)."""
        return Scope(self.spec)

    def task(self, name: str) -> A.Task | None:
        return self.scope.tasks.get(name)

    def kind(self, e: A.Expr) -> str:
        """The type kind (bool, int, real) the type pass gave e."""
        return self.types[e].kind

    def bits_definition(self, name: str) -> A.Call | None:
        """The `bits(...)` call that defines virtual `name`, if that is its definition."""
        sym = self.symbols.get(name)
        if sym is None or sym.kind != "virtual":
            return None
        e = sym.decl.expr  # type: ignore[attr-defined]
        return e if isinstance(e, A.Call) and e.func == "bits" else None

    def fold(self, e: A.Expr) -> Value | None:
        """e's value when it names only consts (the C prints such an expression's value,
        or compares with it exactly), else None."""
        for n in names_in(e):
            sym = self.symbols.get(n.name) if isinstance(n, A.Name) else None
            if sym is None or sym.kind != "const":
                return None
        try:
            return evaluate(e, self.constant)
        except (NotConstant, ConstError):
            return None

    def constant(self, name: str) -> Value:
        """The value of a name known at compile time once the spec is checked: a const,
        or `dt`. Raises NotConstant for anything else."""
        if name in self.const_values:
            return self.const_values[name]
        if name == "dt" and self.period_seconds > 0:
            return self.period_seconds
        raise NotConstant()
