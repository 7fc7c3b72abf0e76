"""The grammar (grammar/react.lark) as the parser, the formatter and the editors' helpers
use it: the Lark LALR parser with its post-lexer for statement ends, its tables kept
between runs, and the facts other modules need about the grammar's rules and words,
read from the grammar itself rather than written out again."""

from __future__ import annotations

import hashlib
import os
from functools import cache
from typing import Iterator

import lark
from lark import Token

from .resources import cache_root, grammar_path

# Tokens after which a newline may end a statement; after any other, it continues the line.
STATEMENT_ENDS = {"NAME", "NUMBER", "STRING", "RPAR", "RBRACE", "RSQB", "TRUE", "FALSE", "CONTINUE", "STATE", "INF"}
# Tokens that, starting a line, continue the previous one.
_CONTINUES = {"RBRACE", "LBRACE", "AND", "OR", "THEN", "ELSE", "PLUS", "MINUS", "STAR",
              "SLASH", "PERCENT", "CMP", "DOT", "_DOTDOT", "_ARROW"}
_OPEN = {"LPAR", "LSQB"}
_CLOSE = {"RPAR", "RSQB"}

# Inside a requirement's formula (from the ':' after `require NAME` to the end of the
# statement, or its `else`), these words and '->' are the formula's own terminals
# (grammar/react.lark); everywhere else they are what they always were.
FORMULA_WORDS = {"once": "TEMPORAL", "historically": "TEMPORAL", "always": "TEMPORAL",
                 "eventually": "TEMPORAL", "since": "SINCE", "prev": "PREV", "subspace": "STATE"}
_FORMULA_TOKENS = {"_ARROW": "IMPLIES", "TASK": "STATE", "REACTION": "STATE"}
FORMULA_TERMINALS = frozenset({"TEMPORAL", "SINCE", "PREV", "STATE", "INF", "IMPLIES"})


class _Formula:
    """Where the post-lexer is in a requirement: waiting for its ':' (after `require` and
    its name), or inside its formula, with the `if`s that still want their `else`."""

    def __init__(self) -> None:
        self.state = "off"  # off | name | colon | formula
        self.ifs = 0
        self.intervals: list[int] = []  # depths at which an interval's '[' was opened
        self.prev: Token | None = None

    def see(self, tok: Token, depth: int) -> Token:
        """tok as the formula's terminal, if it is one; moves the state on."""
        if self.state == "off":
            if tok.type == "REQUIRE":
                self.state = "name"
            return tok
        if self.state == "name":
            self.state = "colon" if tok.type == "NAME" else "off"
            return tok
        if self.state == "colon":
            self.state = "formula" if tok.type == "COLON" else "off"
            self.ifs, self.intervals, self.prev = 0, [], None
            return tok
        out = tok
        if tok.type == "IF":
            self.ifs += 1
        elif tok.type == "ELSE":
            if self.ifs == 0 and depth == 0:
                self.state = "off"
                return tok
            self.ifs = max(self.ifs - 1, 0)
        elif tok.type == "RBRACE" and depth == 0:
            self.state = "off"
            return tok
        elif tok.type == "NAME" and str(tok) in FORMULA_WORDS:
            out = Token.new_borrow_pos(FORMULA_WORDS[str(tok)], str(tok), tok)
        elif tok.type == "NAME" and str(tok) == "inf" and self.intervals and self.intervals[-1] == depth \
                and self.prev is not None and self.prev.type == "COMMA":
            out = Token.new_borrow_pos("INF", "inf", tok)
        elif tok.type in _FORMULA_TOKENS:
            out = Token.new_borrow_pos(_FORMULA_TOKENS[tok.type], str(tok), tok)
        elif tok.type == "FAULT":  # `subspace == fault`: the fault classification, by name
            out = Token.new_borrow_pos("NAME", str(tok), tok)
        if tok.type == "LSQB" and self.prev is not None and self.prev.type in ("TEMPORAL", "SINCE"):
            self.intervals.append(depth + 1)
        elif tok.type in _CLOSE and self.intervals and self.intervals[-1] == depth:
            self.intervals.pop()
        self.prev = out
        return out

    def ends_at_separator(self, depth: int) -> None:
        """A statement ends here: so does a formula that was open."""
        if depth == 0:
            self.state = "off"

    def continues(self, tok: Token) -> bool:
        """A formula may go on on the next line with a binary word of its own."""
        return self.state == "formula" and tok.type == "NAME" and str(tok) == "since"


class Separators:
    """Post-lexer: one _SEP between statements, none where a line obviously goes on; inside
    a requirement's formula, its words as the formula's terminals."""

    always_accept = ()

    def process(self, stream: Iterator[Token]) -> Iterator[Token]:
        prev: Token | None = None
        pending: Token | None = None
        depth = 0
        formula = _Formula()
        for tok in stream:
            if tok.type == "_SEP":
                if depth == 0 and prev is not None and prev.type in STATEMENT_ENDS and pending is None:
                    pending = tok
                elif tok.value == ";" and depth == 0 and pending is None and prev is not None:
                    pending = tok  # an explicit ';' is kept where it is; the parser judges it
                continue
            if pending is not None:
                if tok.type not in _CONTINUES and not formula.continues(tok):
                    formula.ends_at_separator(depth)
                    yield pending
                pending = None
            if tok.type in _CLOSE and depth > 0:
                tok = formula.see(tok, depth - 1)
            else:
                tok = formula.see(tok, depth)
            if tok.type in _OPEN:
                depth += 1
            elif tok.type in _CLOSE and depth > 0:
                depth -= 1
            yield tok
            prev = tok


def cached_lark(grammar: str, **options) -> lark.Lark:
    """Lark with its analysed grammar kept between runs in the reactc cache, which saves
    rebuilding the LALR tables (a third of a second) in every process. The file is named by
    the grammar's and Lark's versions, so Lark never rewrites one in place, and it is
    written under a private name first, then renamed: parallel runs see it whole or not."""
    digest = hashlib.sha256(f"{lark.__version__}\0{sorted(options)}\0{grammar}".encode()).hexdigest()[:16]
    final = cache_root() / f"grammar-{digest}.lark-cache"
    if final.is_file():
        return lark.Lark(grammar, cache=str(final), **options)
    try:
        final.parent.mkdir(parents=True, exist_ok=True)
        private = final.with_name(f".{final.name}.{os.getpid()}")
        parser = lark.Lark(grammar, cache=str(private), **options)
        os.replace(private, final)
        return parser
    except OSError:  # no writable cache: build the tables every time
        return lark.Lark(grammar, **options)


_OPTIONS = dict(parser="lalr", lexer="basic", propagate_positions=True, maybe_placeholders=True)


@cache
def lark_parser() -> lark.Lark:
    """The parser of specs (what parser.py transforms into the AST)."""
    return cached_lark(grammar_path().read_text(), postlex=Separators(), **_OPTIONS)


@cache
def lark_parser_all_tokens() -> lark.Lark:
    """The same parser keeping in the tree every token it would filter out (the formatter's)."""
    return cached_lark(grammar_path().read_text(), postlex=Separators(), keep_all_tokens=True, **_OPTIONS)


# ---- facts about the rules ------------------------------------------------------------

def _node(rule) -> str:
    """The name a rule's tree nodes carry: its alias (`-> name`), else its own name."""
    return rule.alias or rule.origin.name


@cache
def rule_names() -> frozenset[str]:
    """Every name a node of the parse tree can carry."""
    return frozenset(_node(r) for r in lark_parser().rules if not _node(r).startswith("_"))


def _reachable(start: str) -> set[str]:
    """The rules that rule `start` is made of, itself included."""
    rules = lark_parser().rules
    seen, todo = {start}, [start]
    while todo:
        name = todo.pop()
        for r in rules:
            if r.origin.name == name:
                for s in r.expansion:
                    if not s.is_term and s.name not in seen:
                        seen.add(s.name)
                        todo.append(s.name)
    return seen


@cache
def expression_rules() -> frozenset[str]:
    """The nodes an expression's tree is made of (operators, calls, fields, literals, names):
    every node of a rule that `expr` is made of."""
    inside = _reachable("expr")
    return frozenset(_node(r) for r in lark_parser().rules
                     if r.origin.name in inside and not _node(r).startswith("_"))


@cache
def braced_rules() -> frozenset[str]:
    """The nodes that hold a braced list of items: `{` ... `}` in their own rule."""
    return frozenset(_node(r) for r in lark_parser().rules
                     if any(s.is_term and s.name == "LBRACE" for s in r.expansion))


@cache
def declaration_keywords() -> frozenset[str]:
    """The words that start a top-level declaration: the first word of each kind of `decl`."""
    rules = lark_parser().rules
    literal = {t.name: t.pattern.value for t in lark_parser().terminals if isinstance(t.pattern, lark.lexer.PatternStr)}
    kinds = {s.name for r in rules if r.origin.name == "decl" for s in r.expansion}
    return frozenset(literal[r.expansion[0].name] for r in rules
                     if r.origin.name in kinds and r.expansion and r.expansion[0].name in literal)
