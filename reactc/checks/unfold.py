"""Proofs that see through virtual sensors: a virtual whose definition depends only on
receptors, consts, params and other such virtuals (and on rise/fall of receptors) is
replaced in a predicate by its definition, so that `virtual close = d < 0.1` beside `d`
is proven over d alone. Memory, effectors and `time` stay free, as does any virtual that
reads them. A declared range of an unfolded virtual becomes a condition on the readings:
outside it the reading is a fault, never classified."""

from __future__ import annotations

from dataclasses import replace

from .. import ast as A
from .model import BOOL, Model, Ty
from .walk import names_in


def definitions(model: Model) -> dict[str, A.Expr]:
    """The unfoldable virtuals, by name, each with its definition."""
    out: dict[str, A.Expr] = {}
    for v in model.virtual_order:  # dependencies first
        ok = True
        for n in names_in(v.expr):
            if isinstance(n, A.Field):
                ok = False  # an effector
            elif n.name == "time":
                ok = False
            elif n.name in model.symbols:
                kind = model.symbols[n.name].kind
                ok = ok and (kind in ("receptor", "const", "param") or (kind == "virtual" and n.name in out))
        if ok:
            out[v.name] = v.expr
    return out


def mentions(model: Model, preds: list[A.Expr], defs: dict[str, A.Expr]) -> list[str]:
    """The unfoldable virtuals the predicates name, in order of first mention, leaving
    out those whose unfolding cannot change the proof: bits() of distinct bool receptors
    that no predicate names itself takes every value of its range, each exactly once."""
    named = {n.name for p in preds for n in names_in(p) if isinstance(n, A.Name)}
    seen: list[str] = []
    for p in preds:
        for n in names_in(p):
            if isinstance(n, A.Name) and n.name in defs and n.name not in seen and \
                    not _bijective_bits(model, n.name, named):
                seen.append(n.name)
    return seen


def closure(model: Model, names: list[str], defs: dict[str, A.Expr]) -> list[str]:
    """The virtuals `names` and every unfoldable virtual their definitions read, in
    dependency order: what a proof through them computes from the readings."""
    need, todo = set(), list(names)
    while todo:
        n = todo.pop()
        if n in need or n not in defs:
            continue
        need.add(n)
        todo.extend(x.name for x in names_in(defs[n]) if isinstance(x, A.Name))
    return [v.name for v in model.virtual_order if v.name in need]


def _bijective_bits(model: Model, name: str, named: set[str]) -> bool:
    e = model.bits_definition(name)
    if e is None or model.symbols[name].decl.type is not None:  # type: ignore[attr-defined]
        return False
    args = [a.name for a in e.args if isinstance(a, A.Name)]
    return (len(args) == len(e.args) == len(set(args)) and not (set(args) & named)
            and all(model.symbols[a].kind == "receptor" for a in args))


class Unfolder:
    """Rebuilds predicates with unfoldable virtuals replaced by their definitions; every new
    node gets the type of the node it stands for, so the proof's encoders read it as before."""

    def __init__(self, model: Model, defs: dict[str, A.Expr]):
        self.m, self.defs = model, defs
        self.conditions: list[A.Expr] = []  # declared ranges of the virtuals unfolded
        self._done: dict[str, A.Expr] = {}

    def expr(self, e: A.Expr) -> A.Expr:
        if isinstance(e, A.Name) and e.name in self.defs:
            return self.virtual(e.name)
        kids = {}
        if isinstance(e, A.Unary):
            kids = {"operand": self.expr(e.operand)}
        elif isinstance(e, A.Binary):
            kids = {"left": self.expr(e.left), "right": self.expr(e.right)}
        elif isinstance(e, A.IfExpr):
            kids = {"cond": self.expr(e.cond), "then": self.expr(e.then), "other": self.expr(e.other)}
        elif isinstance(e, A.Call) and e.func not in ("rise", "fall"):
            kids = {"args": tuple(self.expr(a) for a in e.args)}
        if not kids:
            return e
        return self._typed(replace(e, **kids), self.m.types[e])

    def virtual(self, name: str) -> A.Expr:
        if name not in self._done:
            body = self.expr(self.defs[name])
            ty = self.m.symbols[name].ty
            assert ty is not None
            if ty.lo is not None and self.m.bits_definition(name) is None:
                self.conditions.append(self._within(body, ty))
            self._done[name] = body
        return self._done[name]

    def _within(self, body: A.Expr, ty: Ty) -> A.Expr:
        num = {"int": int, "real": float}[ty.kind]
        lo = self._typed(A.Number(body.span, num(ty.lo), str(ty.lo)), Ty(ty.kind))  # type: ignore[arg-type]
        hi = self._typed(A.Number(body.span, num(ty.hi), str(ty.hi)), Ty(ty.kind))  # type: ignore[arg-type]
        low = self._typed(A.Binary(body.span, "<=", lo, body), BOOL)
        high = self._typed(A.Binary(body.span, "<=", body, hi), BOOL)
        return self._typed(A.Binary(body.span, "and", low, high), BOOL)

    def _typed(self, e: A.Expr, ty: Ty) -> A.Expr:
        self.m.types[e] = ty
        return e
