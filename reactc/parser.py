"""Parse spec text into the AST: Lark LALR over grammar/react.lark, errors as diagnostics."""

from __future__ import annotations

import re
from functools import cache
from typing import Iterator

import lark
from lark import Token, Transformer, v_args

from . import ast as A
from .diagnostics import Diagnostics
from .resources import grammar_path
from .source import Source, Span

# Tokens after which a newline may end a statement; after any other, it continues the line.
_ENDS = {"NAME", "NUMBER", "STRING", "RPAR", "RBRACE", "RSQB", "TRUE", "FALSE", "CONTINUE"}
# Tokens that, starting a line, continue the previous one.
_CONTINUES = {"RBRACE", "LBRACE", "AND", "OR", "THEN", "ELSE", "PLUS", "MINUS", "STAR",
              "SLASH", "PERCENT", "CMP", "DOT", "_DOTDOT", "_ARROW"}
_OPEN = {"LPAR", "LSQB"}
_CLOSE = {"RPAR", "RSQB"}


class _Separators:
    """Post-lexer: one _SEP between statements, none where a line obviously goes on."""

    always_accept = ()

    def process(self, stream: Iterator[Token]) -> Iterator[Token]:
        prev: Token | None = None
        pending: Token | None = None
        depth = 0
        for tok in stream:
            if tok.type == "_SEP":
                if depth == 0 and prev is not None and prev.type in _ENDS and pending is None:
                    pending = tok
                elif tok.value == ";" and depth == 0 and pending is None and prev is not None:
                    pending = tok  # an explicit ';' is kept where it is; the parser judges it
                continue
            if pending is not None:
                if tok.type not in _CONTINUES:
                    yield pending
                pending = None
            if tok.type in _OPEN:
                depth += 1
            elif tok.type in _CLOSE and depth > 0:
                depth -= 1
            yield tok
            prev = tok


@cache
def _lark() -> lark.Lark:
    return lark.Lark(grammar_path().read_text(), parser="lalr", lexer="basic",
                     propagate_positions=True, postlex=_Separators(), maybe_placeholders=True)


def _tok_span(t: Token) -> Span:
    return Span(t.line, t.column, t.end_line, t.end_column)


def _meta_span(meta) -> Span:
    if getattr(meta, "empty", True):
        return Span(1, 1, 1, 1)
    return Span(meta.line, meta.column, meta.end_line, meta.end_column)


def _ident(t: Token) -> A.Ident:
    return A.Ident(_tok_span(t), str(t))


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
        if word not in ("ok", "error"):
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
        return A.Task(_meta_span(meta), _ident(c[0]), c[1], parts, reactions, c[-1])

    def start(self, meta, c):
        decls = tuple(d for d in c[1:] if d is not None)
        by = lambda cls: tuple(d for d in decls if isinstance(d, cls))  # noqa: E731
        return A.Spec(_meta_span(meta), c[0], by(A.Period), by(A.Const), by(A.Param),
                      by(A.Effector), by(A.Receptor), by(A.Memory), by(A.Virtual),
                      by(A.On), by(A.Task), decls)


# ---- syntax errors in words a user knows ------------------------------------------

_WORDS = {"NAME": "a name", "NUMBER": "a number", "STRING": "a string", "_SEP": "end of statement",
          "$END": "end of file", "ASSIGN": "'=', '+=' or '-='", "CMP": "a comparison",
          "MAIN": "'main'", "ATOMIC": "'atomic'", "_FROM": "'from'", "_UNTIL": "'until'",
          "_AS": "'as'", "_DOTDOT": "'..'", "_ARROW": "'->'"}


def _describe(term: str) -> str:
    if term in _WORDS:
        return _WORDS[term]
    for t in _lark().terminals:
        if t.name == term and isinstance(t.pattern, lark.lexer.PatternStr):
            return f"'{t.pattern.value}'"
    return term.lower()


def _found(tok: Token) -> str:
    if tok.type == "$END":
        return "end of file"
    if tok.type == "_SEP":
        return "end of line" if tok.value != ";" else "';'"
    text = str(tok)
    return f"'{text[:20]}'"


def _expected_list(expected: set[str]) -> str:
    words = sorted({_describe(t) for t in expected if not t.startswith("__IGNORE")})
    if len(words) > 8:  # mostly operators; say first that the statement could end here
        ends = [w for w in ("end of statement", "end of file") if w in words]
        rest = [w for w in words if w not in ends]
        listed = "one of " + ", ".join(rest[:8 - len(ends)]) + ", ..."
        return " or ".join(ends) + ", or " + listed if ends else listed
    if len(words) == 1:
        return words[0]
    return ", ".join(words[:-1]) + " or " + words[-1]


# Deeper expressions are refused with a located error: later passes recurse once per level
# (and Python's own parser, used for partition predicates, stops at 200 parentheses).
MAX_EXPR_DEPTH = 100
_EXPR_RULES = {"add", "sub", "mul", "div", "mod", "neg", "not_op", "and_op", "or_op",
               "compare", "if_expr", "call", "field"}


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
    todo = [tree]
    while todo:
        node = todo.pop()
        if node.data in _EXPR_RULES and depth[id(node)] > MAX_EXPR_DEPTH:
            found.append(node)
            continue
        todo.extend(c for c in node.children if isinstance(c, lark.Tree))
    return min(found, key=lambda t: (t.meta.line, t.meta.column), default=None)


# a line comment, a string, a closed block comment, or the '/*' of an unclosed one
_SKIPPED = re.compile(r'//[^\n]*|"(?:\\.|[^"\\\n])*"|/\*.*?\*/|(/\*)', re.S)


def _unclosed_comment(text: str) -> int | None:
    """Offset of a '/*' that no '*/' closes, if there is one."""
    for m in _SKIPPED.finditer(text):
        if m.group(1) is not None:
            return m.start()
    return None


def _span_at(text: str, offset: int, width: int = 2) -> Span:
    line = text.count("\n", 0, offset) + 1
    col = offset - (text.rfind("\n", 0, offset) + 1) + 1
    return Span(line, col, line, col + width)


MAX_SYNTAX_ERRORS = 20
_TOP_LEVEL = {"period", "const", "param", "effector", "receptor", "memory", "virtual", "on", "task"}


def parse(source: Source, diags: Diagnostics) -> A.Spec | None:
    """Parse a spec; on syntax errors, add them to diags and return None.

    After a syntax error the top-level declaration that holds it is blanked out (lines
    kept, so positions stay right) and the rest is parsed again, so that every broken
    declaration is reported once and nothing cascades from a broken one."""
    text = source.text
    if "\x00" in text:
        line = text[: text.index("\x00")].count("\n") + 1
        diags.error(Span(line, 1, line, 2), "this file contains NUL bytes; is it a .react spec?")
        return None
    if not text.strip():
        diags.error(Span(1, 1, 1, 1), "empty spec: expected 'controller NAME' on the first line")
        return None
    failed_lines: set[int] = set()
    for _ in range(MAX_SYNTAX_ERRORS):
        before = len(diags.items)
        spec = _parse_text(text, diags)
        if len(diags.items) == before:
            return spec if not failed_lines else None
        span = diags.items[-1].span
        line = span.line
        if line in _declaration_starts(text) and span.col == _indent(text, line) + 1:
            line -= 1  # the token that starts a declaration ends a broken one before it
        blanked = _blank_declaration(text, line)
        if blanked is None or line in failed_lines:
            break
        failed_lines.add(line)
        text = blanked
    return None


def _declaration_starts(text: str) -> list[int]:
    """Lines where a top-level declaration starts: a top-level word first on a line at
    brace and parenthesis depth 0, outside comments and strings."""
    starts, depth, i, line, at_line_start = [], 0, 0, 1, True
    n = len(text)
    while i < n:
        ch = text[i]
        if ch == "\n":
            line, at_line_start = line + 1, True
            i += 1
            continue
        if text.startswith("//", i):
            j = text.find("\n", i)
            i = n if j < 0 else j
            continue
        if text.startswith("/*", i):
            j = text.find("*/", i + 2)
            end = n if j < 0 else j + 2
            line += text.count("\n", i, end)
            i = end
            continue
        if ch == '"':
            j = i + 1
            while j < n and text[j] not in '"\n':
                j += 2 if text[j] == "\\" else 1
            i = j + 1
            at_line_start = False
            continue
        if ch in " \t\r\f":
            i += 1
            continue
        if at_line_start and depth == 0 and (ch.isalpha() or ch == "_"):
            j = i
            while j < n and (text[j].isalnum() or text[j] == "_"):
                j += 1
            if text[i:j] in _TOP_LEVEL:
                starts.append(line)
        depth += ch in "{("
        depth -= ch in "})" and depth > 0
        at_line_start = False
        i += 1
    return starts


def _indent(text: str, line: int) -> int:
    row = text.split("\n")[line - 1]
    return len(row) - len(row.lstrip())


def _header_line(text: str) -> int | None:
    """The line of `controller NAME`, if the spec starts with it."""
    for n, row in enumerate(text.split("\n"), start=1):
        stripped = row.strip()
        if not stripped or stripped.startswith("//"):
            continue
        return n if stripped.startswith("controller") else None
    return None


def _blank_declaration(text: str, line: int) -> str | None:
    """text with the top-level declaration holding `line` made blank, or None if the
    error is in or before the header (nothing sensible follows a broken header)."""
    header = _header_line(text)
    if header is None or line <= header:
        return None
    starts = _declaration_starts(text)
    first = max((s for s in starts if s <= line), default=None)
    if first is None:
        return None
    after = min((s for s in starts if s > line), default=None)
    lines = text.split("\n")
    last = (after - 1) if after is not None else len(lines)
    for k in range(first - 1, last):
        lines[k] = ""
    return "\n".join(lines)


def _parse_text(text: str, diags: Diagnostics) -> A.Spec | None:
    """One parse of text; a syntax error is added to diags."""
    try:
        tree = _lark().parse(text)
        deep = _too_deep(tree)
        if deep is not None:
            diags.error(_meta_span(deep.meta), f"this expression is nested too deeply (more than "
                        f"{MAX_EXPR_DEPTH} levels of operators); split it with consts or virtuals")
            return None
        return _ToAst().transform(tree)
    except lark.exceptions.UnexpectedInput as e:
        unclosed = _unclosed_comment(text)
        if unclosed is not None and unclosed <= e.pos_in_stream:
            diags.error(_span_at(text, unclosed), "unterminated comment: this '/*' has no closing '*/'")
        else:
            _syntax_error(text, e, diags)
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


def _syntax_error(text: str, e: lark.exceptions.UnexpectedInput, diags: Diagnostics) -> None:
    """A syntax error in words a user knows, at the offending token or character."""
    if isinstance(e, lark.exceptions.UnexpectedToken):
        tok = e.token
        if tok.type == "$END":
            last = text.rstrip().count("\n") + 1
            col = len(text.rstrip().split("\n")[-1]) + 1
            span = Span(last, col, last, col + 1)
        else:
            span = _tok_span(tok)
        word = str(tok)
        if set(e.expected) == {"NAME"} and re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", word) and tok.type != "NAME":
            diags.error(span, f"'{word}' is a reserved word and cannot be used as a name")
            return
        diags.error(span, f"unexpected {_found(tok)}; expected {_expected_list(e.expected)}")
    elif isinstance(e, lark.exceptions.UnexpectedCharacters):
        ch = text[e.pos_in_stream] if e.pos_in_stream < len(text) else "?"
        shown = repr(ch)[1:-1]
        span = Span(e.line, e.column, e.line, e.column + 1)
        if ch == '"':
            diags.error(span, "unterminated string")
        elif ch == "\ufffd":  # Source.read's stand-in for an undecodable byte
            diags.error(span, "this file is not valid UTF-8: an undecodable byte here")
        else:
            diags.error(span, f"unexpected character '{shown}'")
    else:
        diags.error(Span(1, 1, 1, 1), f"unexpected end of file; expected {_expected_list(set(e.expected))}")

