"""Generic walks over expressions."""

from __future__ import annotations

from typing import Iterator

from .. import ast as A


def subexprs(e: A.Expr) -> Iterator[A.Expr]:
    """e and every expression inside it, parents first."""
    stack = [e]
    while stack:
        x = stack.pop()
        yield x
        if isinstance(x, A.Call):
            stack.extend(reversed(x.args))
        elif isinstance(x, A.Unary):
            stack.append(x.operand)
        elif isinstance(x, A.Binary):
            stack.extend((x.right, x.left))
        elif isinstance(x, A.IfExpr):
            stack.extend((x.other, x.then, x.cond))


def names_in(e: A.Expr) -> Iterator[A.Name | A.Field]:
    for x in subexprs(e):
        if isinstance(x, (A.Name, A.Field)):
            yield x
