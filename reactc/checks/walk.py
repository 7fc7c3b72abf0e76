"""Generic walks over expressions."""

from __future__ import annotations

from typing import Iterator

from .. import ast as A


def children(e: A.Expr) -> tuple[A.Expr, ...]:
    """The operands of e, left to right."""
    if isinstance(e, A.Call):
        return e.args
    if isinstance(e, A.Unary):
        return (e.operand,)
    if isinstance(e, A.Binary):
        return (e.left, e.right)
    if isinstance(e, A.IfExpr):
        return (e.cond, e.then, e.other)
    if isinstance(e, (A.Prev, A.Temporal)):  # a requirement's formula
        return (e.operand,)
    if isinstance(e, A.Since):
        return (e.left, e.right)
    return ()


def subexprs(e: A.Expr) -> Iterator[A.Expr]:
    """e and every expression inside it, parents first."""
    stack = [e]
    while stack:
        x = stack.pop()
        yield x
        stack.extend(reversed(children(x)))


def names_in(e: A.Expr) -> Iterator[A.Name | A.Field]:
    for x in subexprs(e):
        if isinstance(x, (A.Name, A.Field)):
            yield x
