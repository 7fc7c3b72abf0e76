"""Syntax errors in words a user knows, and recovery: after an error the top-level
declaration that holds it is blanked out (lines kept, so positions stay right) and the
rest is parsed again, so that every broken declaration is reported once and nothing
cascades from a broken one. Declarations are found with the grammar's own terminals."""

from __future__ import annotations

import re
from functools import cache
from typing import Callable

import lark
from lark import Token

from . import ast as A
from .diagnostics import Diagnostics, Note
from .grammar import declaration_keywords, lark_parser
from .source import Span

MAX_SYNTAX_ERRORS = 20


def _tok_span(t: Token) -> Span:
    return Span(t.line, t.column, t.end_line, t.end_column)


# ---- syntax errors in words a user knows ------------------------------------------

_WORDS = {"NAME": "a name", "NUMBER": "a number", "STRING": "a string", "_SEP": "end of statement",
          "$END": "end of file", "ASSIGN": "'=', '+=' or '-='", "CMP": "a comparison",
          "MAIN": "'main'", "ATOMIC": "'atomic'", "_FROM": "'from'", "_UNTIL": "'until'",
          "_AS": "'as'", "_DOTDOT": "'..'", "_ARROW": "'->'"}


def _describe(term: str) -> str:
    if term in _WORDS:
        return _WORDS[term]
    for t in lark_parser().terminals:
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


# Terminals only a requirement's formula has (the post-lexer makes them there): outside one
# they cannot come, so a list of what was expected leaves them out, unless nothing else fits.
_FORMULA_ONLY = {"TEMPORAL", "SINCE", "PREV", "STATE", "INF", "IMPLIES"}
_WORDS.update({"TEMPORAL": "a temporal operator", "SINCE": "'since'", "PREV": "'prev'",
               "STATE": "task, subspace or reaction", "INF": "'inf'", "IMPLIES": "'->'"})


def _expected_list(expected: set[str]) -> str:
    if not expected <= _FORMULA_ONLY:
        expected = expected - _FORMULA_ONLY
    words = sorted({_describe(t) for t in expected if not t.startswith("__IGNORE")})
    if len(words) > 8:  # mostly operators; say first that the statement could end here
        ends = [w for w in ("end of statement", "end of file") if w in words]
        rest = [w for w in words if w not in ends]
        listed = "one of " + ", ".join(rest[:8 - len(ends)]) + ", ..."
        return " or ".join(ends) + ", or " + listed if ends else listed
    if len(words) == 1:
        return words[0]
    return ", ".join(words[:-1]) + " or " + words[-1]



# Words that start something a block cannot hold where the parser met them: met while a
# '{' is open, they mean that brace was not closed.
_OPENS_ELSEWHERE = {"main", "reaction", "task", "partition", "const", "param", "effector", "receptor",
                    "memory", "virtual", "on", "period", "require"}


def _open_braces(text: str, end: int) -> list[int]:
    """Offsets of the '{' still open at offset end (comments and strings skipped). One
    regex scan finds the comments, strings and braces, so a 10 MB spec takes no Python
    loop per character."""
    stack: list[int] = []
    for m in _SKIPPED_OR_BRACE.finditer(text, 0, end):
        if m.group("brace") == "{":
            stack.append(m.start())
        elif m.group("brace") == "}" and stack:
            stack.pop()
    return stack


def _unclosed_note(text: str, tok: Token) -> list[Note]:
    """A note at the innermost '{' left open, when tok (a declaration's or block's first
    word, or the end of the file) shows that it should have been closed."""
    if tok.type != "$END" and str(tok) not in _OPENS_ELSEWHERE:
        return []
    end = len(text) if tok.type == "$END" else tok.start_pos
    stack = _open_braces(text, end)
    if not stack:
        return []
    span = _span_at(text, stack[-1], 1)
    return [Note(f"this '{{' (line {span.line}) is not closed: is a '}}' missing before here?", span)]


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
        line = text.split("\n")[span.line - 1] if span.line - 1 < len(text.split("\n")) else ""
        if "NAME" in e.expected and re.match(r"\s*period\b", line) and tok.type in ("_SEP", "$END"):
            diags.error(span, "the period needs a unit after the number: ms, s or us (e.g. 'period 20 ms')")
            return
        diags.error(span, f"unexpected {_found(tok)}; expected {_expected_list(e.expected)}",
                    *_unclosed_note(text, tok))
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



_SKIPPED = re.compile(r'//[^\n]*|"(?:\\.|[^"\\\n])*"|/\*.*?\*/|(/\*)', re.S)
# A comment or string (skipped whole), else a brace: no comment or string starts with a
# brace, so the scan finds the same ones as _SKIPPED.
_SKIPPED_OR_BRACE = re.compile(_SKIPPED.pattern + r"|(?P<brace>[{}])", re.S)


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




def report(text: str, e: lark.exceptions.UnexpectedInput, diags: Diagnostics) -> None:
    """Add the diagnostic for Lark's error e in text (an unclosed comment says so)."""
    unclosed = _unclosed_comment(text)
    if unclosed is not None and unclosed <= e.pos_in_stream:
        diags.error(_span_at(text, unclosed), "unterminated comment: this '/*' has no closing '*/'")
    else:
        _syntax_error(text, e, diags)


# ---- recovery -----------------------------------------------------------------------

@cache
def _scanner() -> re.Pattern[str]:
    """One regex over the grammar's own terminals that matter for finding declarations:
    comments and strings (skipped whole), names, brackets, line ends. A character no
    terminal takes is stepped over, so a file with a lexical error is scanned too."""
    term = {t.name: t.pattern.to_regexp() for t in lark_parser().terminals}
    parts = [f"(?P<comment>{term['BLOCK_COMMENT']}|{term['COMMENT']})", term["STRING"], f"(?P<name>{term['NAME']})",
             r"(?P<bracket>[{}()])", r"(?P<eol>\n)"]
    return re.compile("|".join(f"(?:{p})" for p in parts))


def declaration_starts(text: str) -> list[int]:
    """Lines where a top-level declaration starts: its keyword is the first token of its
    line, outside every brace and parenthesis."""
    starts, depth, line, first_on_line = [], 0, 1, True
    for m in _scanner().finditer(text):
        kind = m.lastgroup
        if kind == "eol":
            line, first_on_line = line + 1, True
            continue
        if kind == "name" and first_on_line and depth == 0 and m.group() in declaration_keywords():
            starts.append(line)
        elif kind == "bracket":
            depth += 1 if m.group() in "{(" else -1 if depth > 0 else 0
        line += m.group().count("\n")  # a block comment may span lines
        first_on_line = first_on_line and kind == "comment"
    return starts


def _indent(text: str, line: int) -> int:
    row = text.split("\n", line)[line - 1]
    return len(row) - len(row.lstrip())


def _header_line(text: str) -> int | None:
    """The line of `controller NAME`, if the spec starts with it."""
    for n, row in enumerate(text.split("\n"), start=1):
        stripped = row.strip()
        if not stripped or stripped.startswith("//"):
            continue
        return n if stripped.startswith("controller") else None
    return None


def _blank_declaration(text: str, line: int, starts: list[int]) -> str | None:
    """text with the top-level declaration holding `line` made blank, or None if the
    error is in or before the header (nothing sensible follows a broken header)."""
    header = _header_line(text)
    if header is None or line <= header:
        return None
    first = max((s for s in starts if s <= line), default=None)
    if first is None:
        return None
    after = min((s for s in starts if s > line), default=None)
    lines = text.split("\n")
    last = (after - 1) if after is not None else len(lines)
    for k in range(first - 1, last):
        lines[k] = ""
    return "\n".join(lines)


def recover(text: str, diags: Diagnostics, parse_once: Callable[[str, Diagnostics], A.Spec | None]) -> A.Spec | None:
    """Parse text with parse_once; after each syntax error, blank the broken declaration
    and parse the rest again (at most MAX_SYNTAX_ERRORS times). None when any failed."""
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
        spec = parse_once(text, diags)
        if len(diags.items) == before:
            return spec if not failed_lines else None
        span = diags.items[-1].span
        line = span.line
        starts = declaration_starts(text)
        if line in starts and span.col == _indent(text, line) + 1:
            line -= 1  # the token that starts a declaration ends a broken one before it
        blanked = _blank_declaration(text, line, starts)
        if blanked is None or line in failed_lines:
            break
        failed_lines.add(line)
        text = blanked
    return None
