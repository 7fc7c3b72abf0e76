"""Parse spec text into the AST: the grammar's Lark LALR parser (grammar.py) and a
transformer from Lark's tree to the dataclasses of ast.py."""

from __future__ import annotations

import lark
from lark import Token, Transformer, v_args

from . import ast as A
from . import syntax_errors
from .diagnostics import Diagnostics
from .grammar import expression_rules, lark_parser
from .source import Source, Span

def _tok_span(t: Token) -> Span:
    return Span(t.line, t.column, t.end_line, t.end_column)


def _meta_span(meta) -> Span:
    if getattr(meta, "empty", True):
        return Span(1, 1, 1, 1)
    return Span(meta.line, meta.column, meta.end_line, meta.end_column)


def _ident(t: Token) -> A.Ident:
    return A.Ident(_tok_span(t), str(t))


# The words that may follow 'halt' (the grammar takes any NAME there).
HALT_KINDS = ("ok", "error")

# An int literal with more digits than this is outside int64 whatever they are; its value
# is not computed (Python refuses int() of more than 4300 digits, and it would be slow).
_TOO_LONG = {2: 64, 16: 16, 10: 19}
_OUT_OF_RANGE = 2**64


def _number(t: Token) -> A.Number:
    text = str(t)
    low = text.lower()
    if any(c in low for c in ".e") and not low.startswith("0x"):
        return A.Number(_tok_span(t), float(text), text)
    base, digits = {"0b": (2, text[2:]), "0x": (16, text[2:])}.get(low[:2], (10, text))
    significant = digits.lstrip("0")
    value = _OUT_OF_RANGE if len(significant) > _TOO_LONG[base] else int(digits, base)
    return A.Number(_tok_span(t), value, text)


def _unquote(t: Token) -> str:
    body = str(t)[1:-1]
    out, i = [], 0
    while i < len(body):
        if body[i] == "\\" and i + 1 < len(body):
            nxt = body[i + 1]
            out.append({"n": "\n", "t": "\t"}.get(nxt, nxt))
            i += 2
        else:
            out.append(body[i])
            i += 1
    return "".join(out)


class _BadSyntax(Exception):
    def __init__(self, span: Span, message: str):
        self.span, self.message = span, message


@v_args(meta=True)
class _ToAst(Transformer):
    """Tree to AST. Grammar rule names are the method names."""

    # --- expressions
    def number(self, meta, c):
        return _number(c[0])

    def true(self, meta, c):
        return A.BoolLit(_meta_span(meta), True)

    def false(self, meta, c):
        return A.BoolLit(_meta_span(meta), False)

    def name(self, meta, c):
        return A.Name(_tok_span(c[0]), str(c[0]))

    def field(self, meta, c):
        return A.Field(_meta_span(meta), str(c[0]), str(c[1]))

    def call(self, meta, c):
        args = tuple(a for a in c[1:] if a is not None)
        return A.Call(_meta_span(meta), str(c[0]), args)

    def neg(self, meta, c):
        return A.Unary(_meta_span(meta), "-", c[0])

    def not_op(self, meta, c):
        return A.Unary(_meta_span(meta), "not", c[0])

    def _bin(op):  # noqa: N805 - a method factory
        def make(self, meta, c):
            return A.Binary(_meta_span(meta), op, c[0], c[1])
        return make

    add, sub, mul, div, mod = _bin("+"), _bin("-"), _bin("*"), _bin("/"), _bin("%")
    and_op, or_op = _bin("and"), _bin("or")

    def compare(self, meta, c):
        return A.Binary(_meta_span(meta), str(c[1]), c[0], c[2])

    def if_expr(self, meta, c):
        return A.IfExpr(_meta_span(meta), c[0], c[1], c[2])

    # --- formulas (requirements)
    def implies_op(self, meta, c):
        return A.Binary(_meta_span(meta), "->", c[0], c[2])

    def since_op(self, meta, c):
        return A.Since(_meta_span(meta), c[0], c[3], c[2])

    def temporal_op(self, meta, c):
        return A.Temporal(_meta_span(meta), str(c[0]), c[1], c[2])

    def prev_op(self, meta, c):
        return A.Prev(_meta_span(meta), c[1])

    def state_word(self, meta, c):
        return A.StateWord(_tok_span(c[0]), str(c[0]))

    def bound(self, meta, c):
        return A.Bound(_meta_span(meta), c[0], _ident(c[1]) if c[1] is not None else None)

    def bound_inf(self, meta, c):
        return A.Bound(_meta_span(meta), None)

    def closed_end(self, meta, c):
        return True

    def open_end(self, meta, c):
        return False

    def interval(self, meta, c):
        return A.Interval(_meta_span(meta), c[0], c[1], c[2])

    def else_reaction(self, meta, c):
        return _ident(c[0])

    def require(self, meta, c):
        other = c[2]
        halt = other if isinstance(other, A.Halt) else None
        reaction = other if isinstance(other, A.Ident) else None
        return A.Require(_meta_span(meta), _ident(c[0]), c[1], halt, reaction)

    # --- declarations
    def header(self, meta, c):
        return _ident(c[0])

    def _eq(self, tok: Token) -> None:
        if str(tok) != "=":
            raise _BadSyntax(_tok_span(tok), f"expected '=' here, not '{tok}'")

    def period(self, meta, c):
        return A.Period(_meta_span(meta), c[0], _ident(c[1]))

    def const(self, meta, c):
        self._eq(c[1])
        return A.Const(_meta_span(meta), _ident(c[0]), c[2])

    def param(self, meta, c):
        self._eq(c[2])
        return A.Param(_meta_span(meta), _ident(c[0]), c[1], c[3])

    def components(self, meta, c):
        return tuple(_ident(t) for t in c if t is not None)

    def effector(self, meta, c):
        channel = _unquote(c[2]) if c[2] is not None else None
        return A.Effector(_meta_span(meta), _ident(c[0]), c[1] or (), channel)

    def receptor(self, meta, c):
        channel = _unquote(c[2]) if c[2] is not None else None
        return A.Receptor(_meta_span(meta), _ident(c[0]), c[1], channel)

    def memory(self, meta, c):
        self._eq(c[2])
        return A.Memory(_meta_span(meta), _ident(c[0]), c[1], c[3])

    def virtual(self, meta, c):
        self._eq(c[2])
        return A.Virtual(_meta_span(meta), _ident(c[0]), c[1], c[3])

    def on(self, meta, c):
        return A.On(_meta_span(meta), c[0], c[1])

    def type(self, meta, c):
        lo, hi = c[1] if c[1] is not None else (None, None)
        return A.TypeRef(_meta_span(meta), str(c[0]), lo, hi)

    def range(self, meta, c):
        return (c[0], c[1])

    # --- statements
    def block(self, meta, c):
        return tuple(s for s in c if s is not None)

    def lvalue(self, meta, c):
        return (_ident(c[0]), _ident(c[1]) if c[1] is not None else None)

    def stmt(self, meta, c):
        (target, component), op, expr = c
        return A.Assign(_meta_span(meta), target, component, str(op), expr)

    # --- tasks
    def halt(self, meta, c):
        word = str(c[0])
        if word not in HALT_KINDS:
            raise _BadSyntax(_tok_span(c[0]), f"expected 'ok' or 'error' after 'halt', not '{word}'")
        message = _unquote(c[1]) if c[1] is not None else None
        if word == "ok" and message is not None:
            raise _BadSyntax(_tok_span(c[1]), "'halt ok' takes no message; use 'halt error \"...\"'")
        return A.Halt(_meta_span(meta), word, message)

    def then_task(self, meta, c):
        return A.Then(_meta_span(meta), task=_ident(c[0]))

    def then_halt(self, meta, c):
        return A.Then(_meta_span(meta), halt=c[0])

    def continue_target(self, meta, c):
        return A.Target(_meta_span(meta))

    def reaction_target(self, meta, c):
        return A.Target(_meta_span(meta), reaction=_ident(c[0]))

    def halt_target(self, meta, c):
        return A.Target(_meta_span(meta), halt=c[0])

    def subspace(self, meta, c):
        return A.Subspace(_meta_span(meta), _ident(c[0]), c[1], c[2])

    def otherwise(self, meta, c):
        return A.Subspace(_meta_span(meta), _ident(c[0]), None, c[1], is_otherwise=True)

    def fault_rule(self, meta, c):
        return A.Subspace(_meta_span(meta), None, None, c[0], is_fault=True)

    def partition(self, meta, c):
        return A.Partition(_meta_span(meta), tuple(r for r in c if r is not None))

    def step(self, meta, c):
        return A.StepItem(_meta_span(meta), "step", c[0] is not None, c[1])

    def steps(self, meta, c):
        var = _ident(c[2]) if c[2] is not None else None
        return A.StepItem(_meta_span(meta), "steps", c[0] is not None, c[3], count=c[1], var=var)

    def repeat(self, meta, c):
        return A.StepItem(_meta_span(meta), "repeat", c[0] is not None, c[1])

    def reaction(self, meta, c):
        is_main = c[0] is not None
        items = tuple(i for i in c[2:-1] if i is not None)
        return A.Reaction(_meta_span(meta), _ident(c[1]), is_main, items, c[-1])

    def task(self, meta, c):
        body = [i for i in c[2:-1] if i is not None]
        parts = tuple(i for i in body if isinstance(i, A.Partition))
        reactions = tuple(i for i in body if isinstance(i, A.Reaction))
        requirements = tuple(i for i in body if isinstance(i, A.Require))
        return A.Task(_meta_span(meta), _ident(c[0]), c[1], parts, reactions, c[-1], requirements)

    def start(self, meta, c):
        decls = tuple(d for d in c[1:] if d is not None)
        by = lambda cls: tuple(d for d in decls if isinstance(d, cls))  # noqa: E731
        return A.Spec(_meta_span(meta), c[0], by(A.Period), by(A.Const), by(A.Param),
                      by(A.Effector), by(A.Receptor), by(A.Memory), by(A.Virtual),
                      by(A.On), by(A.Task), decls, by(A.Require))


# Deeper expressions are refused with a located error: later passes recurse once per level.
MAX_EXPR_DEPTH = 100


def _too_deep(tree: lark.Tree) -> lark.Tree | None:
    """The first outermost expression nested deeper than MAX_EXPR_DEPTH (no recursion)."""
    depth: dict[int, int] = {}
    stack: list[tuple[lark.Tree, bool]] = [(tree, False)]
    while stack:
        node, done = stack.pop()
        kids = [c for c in node.children if isinstance(c, lark.Tree)]
        if done:
            depth[id(node)] = 1 + max((depth[id(c)] for c in kids), default=0)
        else:
            stack.append((node, True))
            stack.extend((c, False) for c in kids)
    found: list[lark.Tree] = []
    expressions = expression_rules()
    todo = [tree]
    while todo:
        node = todo.pop()
        if node.data in expressions and depth[id(node)] > MAX_EXPR_DEPTH:
            found.append(node)
            continue
        todo.extend(c for c in node.children if isinstance(c, lark.Tree))
    return min(found, key=lambda t: (t.meta.line, t.meta.column), default=None)


def parse_once(text: str, diags: Diagnostics) -> A.Spec | None:
    """One parse of text into the AST; a syntax error is added to diags (in words a user
    knows, by syntax_errors.py) and gives None."""
    try:
        tree = lark_parser().parse(text)
        deep = _too_deep(tree)
        if deep is not None:
            diags.error(_meta_span(deep.meta), f"this expression is nested too deeply (more than "
                        f"{MAX_EXPR_DEPTH} levels of operators); split it with consts or virtuals")
            return None
        return _ToAst().transform(tree)
    except lark.exceptions.UnexpectedInput as e:
        syntax_errors.report(text, e, diags)
    except lark.exceptions.VisitError as e:
        inner = e.orig_exc
        if isinstance(inner, _BadSyntax):
            diags.error(inner.span, inner.message)
        elif isinstance(inner, RecursionError):
            diags.error(Span(1, 1, 1, 1), "the spec is nested too deeply to compile")
        else:
            raise
    except RecursionError:
        diags.error(Span(1, 1, 1, 1), "the spec is nested too deeply to compile")
    return None


def parse(source: Source, diags: Diagnostics) -> A.Spec | None:
    """Parse a spec; on syntax errors, add them to diags and return None. After an error
    the parse goes on past the broken declaration (syntax_errors.recover), so that each
    broken declaration is reported once."""
    return parse_with_rest(source, diags)[0]


def parse_with_rest(source: Source, diags: Diagnostics) -> tuple[A.Spec | None, A.Spec | None]:
    """Like parse, and also the rest: on syntax errors, the spec that parsed once the broken
    declarations were blanked out (what an editor can still name and point into), else
    the spec itself. The rest is None when nothing parsed at all."""
    parsed: list[A.Spec] = []

    def once(text: str, d: Diagnostics) -> A.Spec | None:
        spec = parse_once(text, d)
        if spec is not None:
            parsed.append(spec)
        return spec

    spec = syntax_errors.recover(source.text, diags, once)
    return spec, spec if spec is not None else (parsed[-1] if parsed else None)
