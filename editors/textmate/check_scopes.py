"""Check the TextMate grammar of .react (react.tmLanguage.json) against the language's lexer.

It tokenises spec files with the grammar as a TextMate engine does (vscode-textmate's
algorithm, with Python's `re` in place of Oniguruma: the grammar keeps to the regex features
the two share, which `lint_regex` enforces), lexes the same files with grammar/react.lark,
and reports each token whose scopes do not fit its kind: a keyword that is not keyword
scoped, a comment, string or number not wholly scoped as one, a name given a scope its
place does not justify, an operator or punctuation left unscoped.

    python editors/textmate/check_scopes.py [--grammar G] [FILE...]   # default: every spec

It prints `file:line:col: error: message` for each disagreement and exits 1 if there is any.
It needs reactc importable (the project's virtual environment).
"""

from __future__ import annotations

import json
import re
import sys
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

HERE = Path(__file__).resolve().parent
GRAMMAR = HERE / "react.tmLanguage.json"
ROOT = HERE.parent.parent


class GrammarError(Exception):
    """The grammar uses something this engine (or Oniguruma and Python alike) cannot run."""


# ---- regexes: only what Oniguruma and Python's re both read the same way -------------------

_UNPORTABLE = [
    (re.compile(r"\\[hHGAzZKRXpPkg]"), "an escape only one of Oniguruma and Python knows, "
                                          "or that they read differently"),
    (re.compile(r"\\x\{|\\o\{|\\u"), "a code point escape only one of the engines knows"),
    (re.compile(r"\(\?<(?![=!])"), "a named group (the engines spell them differently)"),
    (re.compile(r"\(\?P"), "a Python-only group"),
    (re.compile(r"\(\?~"), "an absent group (Oniguruma only)"),
    (re.compile(r"\}\+"), "'{n,m}+', possessive to Python, a repeat of a repeat to Oniguruma"),
    (re.compile(r"\(\?[imsxaLu-]+[:)]"), "inline flags (their meanings differ)"),
    (re.compile(r"\[:[a-z]+:\]"), "a POSIX bracket (Python reads it as a plain class)"),
    (re.compile(r"\\[1-9]"), "a back-reference"),
    (re.compile(r"&&"), "a class intersection (Oniguruma only)"),
]


def lint_regex(source: str) -> str | None:
    """Why `source` would not mean the same to Oniguruma and to Python's re, or None."""
    bare = re.sub(r"\\\\", "", source)  # an escaped backslash cannot start anything
    for pattern, why in _UNPORTABLE:
        if pattern.search(bare):
            return why
    if re.search(r"\[[^\]]*\[", re.sub(r"\\.", "", bare)):
        return "a '[' inside a class (a nested class in Oniguruma)"
    return None


# ---- the grammar ------------------------------------------------------------------------------

@dataclass(eq=False)
class Capture:
    name: str | None
    rule: Rule | None  # a rule of patterns the captured text is tokenised with, or None


@dataclass(eq=False)
class Rule:
    """One grammar rule: `match`, `begin`/`end`, or a list of `patterns` (the root, a group,
    a capture's patterns)."""

    where: str
    name: str | None = None
    content_name: str | None = None
    match: re.Pattern | None = None
    begin: re.Pattern | None = None
    end: re.Pattern | None = None
    captures: dict[int, Capture] = field(default_factory=dict)
    begin_captures: dict[int, Capture] = field(default_factory=dict)
    end_captures: dict[int, Capture] = field(default_factory=dict)
    end_last: bool = False
    raw_patterns: list = field(default_factory=list)
    leaves: list[Rule] | None = None  # the match and begin rules of raw_patterns, includes expanded
    scan: tuple | None = None  # the union regex and the (regex, rule) it tries, in order (rule None: the end)


_KNOWN_KEYS = {"name", "contentName", "match", "begin", "end", "captures", "beginCaptures",
               "endCaptures", "patterns", "include", "comment", "applyEndPatternLast",
               "disabled", "repository"}


class TextMateGrammar:
    """A TextMate grammar, read from its JSON form, that tokenises lines as vscode-textmate does."""

    def __init__(self, path: Path = GRAMMAR):
        self.path = Path(path)
        self.raw = json.loads(self.path.read_text(encoding="utf-8"))
        self.scope_name = self.raw["scopeName"]
        self.repository = self.raw.get("repository", {})
        self._rules: dict[int, Rule] = {}
        self.root = Rule("patterns", raw_patterns=self.raw.get("patterns", []))
        self.warnings: list[str] = []

    # -- building rules
    def _regex(self, source: str, where: str) -> re.Pattern:
        why = lint_regex(source)
        if why:
            raise GrammarError(f"{where}: {source!r} uses {why}")
        try:
            return re.compile(source)
        except re.error as e:
            raise GrammarError(f"{where}: {source!r} does not compile: {e}") from None

    def _capture_rules(self, raw: dict | None, where: str) -> dict[int, Capture]:
        out = {}
        for key, value in (raw or {}).items():
            sub = None
            if "patterns" in value:
                sub = Rule(f"{where}.{key}", raw_patterns=value["patterns"])
            out[int(key)] = Capture(value.get("name"), sub)
        return out

    def _rule(self, raw: dict, where: str) -> Rule:
        rule = self._rules.get(id(raw))
        if rule is not None:
            return rule
        unknown = set(raw) - _KNOWN_KEYS
        if unknown:
            raise GrammarError(f"{where}: unsupported keys {sorted(unknown)}")
        if "repository" in raw:
            raise GrammarError(f"{where}: a repository inside a rule is not supported")
        rule = Rule(where, name=raw.get("name"), content_name=raw.get("contentName"),
                    raw_patterns=raw.get("patterns", []), end_last=bool(raw.get("applyEndPatternLast")))
        self._rules[id(raw)] = rule
        if "match" in raw:
            rule.match = self._regex(raw["match"], where)
            rule.captures = self._capture_rules(raw.get("captures"), where)
        elif "begin" in raw:
            if "end" not in raw:
                raise GrammarError(f"{where}: 'begin' without 'end' ('while' is not supported)")
            rule.begin = self._regex(raw["begin"], where + ".begin")
            rule.end = self._regex(raw["end"], where + ".end")
            both = raw.get("captures")
            rule.begin_captures = self._capture_rules(raw.get("beginCaptures", both), where + ".begin")
            rule.end_captures = self._capture_rules(raw.get("endCaptures", both), where + ".end")
        return rule

    def leaves(self, rule: Rule) -> list[Rule]:
        """The match and begin rules that may apply inside `rule`, in order, includes expanded."""
        if rule.leaves is None:
            out: list[Rule] = []
            self._expand(rule.raw_patterns, rule.where, out, set())
            rule.leaves = out
        return rule.leaves

    def _expand(self, patterns: list, where: str, out: list[Rule], seen: set[str]) -> None:
        for i, raw in enumerate(patterns):
            here = f"{where}[{i}]"
            if raw.get("disabled"):
                continue
            if "include" in raw:
                ref = raw["include"]
                if ref in ("$self", "$base"):
                    if ref not in seen:
                        self._expand(self.raw.get("patterns", []), ref, out, seen | {ref})
                elif ref.startswith("#"):
                    target = self.repository.get(ref[1:])
                    if target is None:
                        raise GrammarError(f"{here}: include of unknown rule {ref}")
                    if ref in seen:
                        continue
                    if "match" in target or "begin" in target:
                        out.append(self._rule(target, ref))
                    else:
                        self._expand(target.get("patterns", []), ref, out, seen | {ref})
                else:
                    raise GrammarError(f"{here}: include of another grammar ({ref}) is not supported")
            elif "match" in raw or "begin" in raw:
                out.append(self._rule(raw, here))
            else:
                self._expand(raw.get("patterns", []), here, out, seen)

    def check(self) -> None:
        """Build every rule, so that a bad regex or include is reported without any text."""
        self.leaves(self.root)
        for name, raw in self.repository.items():
            if "match" in raw or "begin" in raw:
                self._rule(raw, "#" + name)
            self._expand(raw.get("patterns", []), "#" + name, [], set())
        for rule in list(self._rules.values()):
            for caps in (rule.captures, rule.begin_captures, rule.end_captures):
                for cap in caps.values():
                    if cap.rule is not None:
                        self.leaves(cap.rule)
            if rule.begin is not None:
                self.leaves(rule)

    # -- tokenising
    def tokenize_lines(self, lines: list[str]) -> list[list[tuple[int, int, tuple[str, ...]]]]:
        """Each line (without its newline) as tokens (start, end, scopes), as an editor sees
        them line after line."""
        stack = _Frame(self.root, -1, (self.scope_name,), (self.scope_name,), None)
        out = []
        for line in lines:
            tokens, stack = self.tokenize_line(line, stack)
            out.append(tokens)
        return out

    def tokenize_line(self, line: str, stack: _Frame):
        frame: _Frame | None = stack
        while frame is not None:  # what was entered on an earlier line was entered nowhere here
            frame.enter = -1
            frame = frame.parent
        text = line + "\n"
        tokens = _LineTokens()
        stack = self._tokenize(text, len(text), 0, stack, tokens)
        merged: list[tuple[int, int, tuple[str, ...]]] = []
        for start, end, scopes in tokens.items:
            end = min(end, len(line))
            if start >= end:
                continue
            if merged and merged[-1][1] == start and merged[-1][2] == scopes:
                merged[-1] = (merged[-1][0], end, scopes)
            else:
                merged.append((start, end, scopes))
        return merged, stack

    def _scan(self, frame: _Frame, text: str, length: int, pos: int):
        """The rule whose regex matches first from pos, with its match, or None. On a tie the
        rule listed first wins, and the end pattern of the open block is listed first (last with
        applyEndPatternLast). One regex, the alternation of them all, finds the winner: its
        leftmost match is the earliest, and at that place the first alternative that matches."""
        rule = frame.rule
        if rule.scan is None:
            candidates = [(r.match if r.match is not None else r.begin, r) for r in self.leaves(rule)]
            if rule.end is not None:
                end = (rule.end, None)
                candidates = candidates + [end] if rule.end_last else [end] + candidates
            union = re.compile("|".join(f"(?P<_{i}>{regex.pattern})" for i, (regex, _) in
                                        enumerate(candidates))) if candidates else None
            rule.scan = (union, candidates)
        union, candidates = rule.scan
        found = union.search(text, pos, length) if union is not None else None
        if found is None:
            return None
        regex, winner = candidates[int(found.lastgroup[1:])]
        return regex.match(text, found.start(), length), winner

    def _tokenize(self, text: str, length: int, pos: int, stack: _Frame, out: _LineTokens) -> _Frame:
        while pos < length:
            found = self._scan(stack, text, length, pos)
            if found is None:
                out.produce(stack.content, length)
                break
            m, rule = found
            advanced = m.end() > pos
            if rule is None:  # the end of the open block
                popped_rule = stack.rule
                out.produce(stack.content, m.start())
                stack.content = stack.names
                self._captures(text, stack, out, popped_rule.end_captures, m)
                out.produce(stack.content, m.end())
                popped, stack = stack, stack.parent
                if not advanced and popped.enter == pos:
                    self.warnings.append(f"{popped_rule.where}: entered and left at column {pos + 1} "
                                         "without advancing")
                    stack = popped
                    out.produce(stack.content, length)
                    break
            else:
                out.produce(stack.content, m.start())
                before = stack
                names = stack.content + ((rule.name,) if rule.name else ())
                stack = _Frame(rule, pos, names, names, stack)
                if rule.begin is not None:
                    self._captures(text, stack, out, rule.begin_captures, m)
                    out.produce(stack.content, m.end())
                    if rule.content_name:
                        stack.content = names + (rule.content_name,)
                    if not advanced and before.same_rule(stack):
                        self.warnings.append(f"{rule.where}: begins twice at column {pos + 1} "
                                             "without advancing")
                        stack = stack.parent
                        out.produce(stack.content, length)
                        break
                else:
                    self._captures(text, stack, out, rule.captures, m)
                    out.produce(stack.content, m.end())
                    stack = stack.parent
                    if not advanced:
                        self.warnings.append(f"{rule.where}: matches nothing at column {pos + 1}, "
                                             "which stops the line")
                        if stack.parent is not None:
                            stack = stack.parent
                        out.produce(stack.content, length)
                        break
            if m.end() > pos:
                pos = m.end()
        return stack

    def _captures(self, text: str, stack: _Frame, out: _LineTokens, captures: dict[int, Capture],
                  m: re.Match) -> None:
        if not captures:
            return
        local: list[tuple[tuple[str, ...], int]] = []
        for i in range(min(max(captures) + 1, m.re.groups + 1)):
            cap = captures.get(i)
            if cap is None:
                continue
            start, end = m.span(i)
            if start < 0 or start == end:
                continue
            if start > m.end():
                break
            while local and local[-1][1] <= start:
                out.produce(*local.pop())
            out.produce(local[-1][0] if local else stack.content, start)
            if cap.rule is not None:
                names = stack.content + ((cap.name,) if cap.name else ())
                self._tokenize(text[:end], end, start, _Frame(cap.rule, start, names, names, stack), out)
                continue
            if cap.name:
                base = local[-1][0] if local else stack.content
                local.append((base + (cap.name,), end))
        while local:
            out.produce(*local.pop())


@dataclass(eq=False)
class _Frame:
    """One entry of the rule stack: the rule, where it was entered on this line (-1: on an
    earlier one), the scopes of its begin and end, and those of its content."""

    rule: Rule
    enter: int
    names: tuple[str, ...]
    content: tuple[str, ...]
    parent: _Frame | None

    def same_rule(self, other: _Frame) -> bool:
        frame: _Frame | None = self
        while frame is not None and frame.enter == other.enter:
            if frame.rule is other.rule:
                return True
            frame = frame.parent
        return False


class _LineTokens:
    def __init__(self):
        self.items: list[tuple[int, int, tuple[str, ...]]] = []
        self.last = 0

    def produce(self, scopes: tuple[str, ...], end: int) -> None:
        if self.last >= end:
            return
        self.items.append((self.last, end, scopes))
        self.last = end


def char_scopes(grammar: TextMateGrammar, text: str) -> list[tuple[str, ...]]:
    """The scopes of each character of `text` (a newline's are the root's)."""
    out: list[tuple[str, ...]] = []
    raw_lines = text.split("\n")
    lines = [ln[:-1] if ln.endswith("\r") else ln for ln in raw_lines]
    root = (grammar.scope_name,)
    for raw, tokens in zip(raw_lines, grammar.tokenize_lines(lines)):
        scopes = [root] * len(raw)
        for start, end, sc in tokens:
            scopes[start:end] = [sc] * (end - start)
        out.extend(scopes)
        out.append(root)
    return out[:len(text)]


# ---- the language, from its own sources ------------------------------------------------------

_WORD = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


_COMMENTS: list = []  # the comments the lexer has passed over (it ignores them)


@cache
def lark_lexer():
    """grammar/react.lark's lexer (no parser, no post-lexer: every _SEP is kept), which
    collects the comments it skips in _COMMENTS."""
    import lark

    from reactc.resources import grammar_path

    return lark.Lark(grammar_path().read_text(encoding="utf-8"), parser=None, lexer="basic",
                     lexer_callbacks={"COMMENT": _COMMENTS.append, "BLOCK_COMMENT": _COMMENTS.append})


@cache
def language_words() -> dict[str, frozenset[str]]:
    """The words of the language by class, read from the grammar and the checker."""
    from lark.lexer import PatternStr

    from reactc.checks.model import BUILTIN_FUNCS, BUILTIN_VALUES, TYPE_NAMES
    from reactc.checks.types import UNITS
    from reactc.grammar import FORMULA_WORDS
    from reactc.parser import HALT_KINDS

    keywords = frozenset(t.pattern.value for t in lark_lexer().terminals
                         if isinstance(t.pattern, PatternStr) and _WORD.match(t.pattern.value))
    return {"keyword": keywords, "function": frozenset(BUILTIN_FUNCS),
            "value": frozenset(BUILTIN_VALUES), "type": frozenset(TYPE_NAMES),
            "unit": frozenset(UNITS), "halt": frozenset(HALT_KINDS),
            # the formula's words ('subspace' apart: a keyword before == or != alone)
            "formula": frozenset(FORMULA_WORDS) - {"subspace"} | {"inf"}}


def formula_positions(text: str) -> frozenset[int]:
    """Where a requirement's formula has a word of its own (once, since, inf, ...): the
    offsets of the names that reactc's post-lexer makes formula terminals, as it parses."""
    import lark

    from reactc.grammar import FORMULA_TERMINALS, lark_parser

    found = set()
    try:
        for tok in lark_parser().lex(text):
            if tok.type in FORMULA_TERMINALS and tok.type != "IMPLIES" and tok.value not in ("task", "reaction"):
                found.add(tok.start_pos)
    except lark.exceptions.LarkError:  # a character it refuses: what came before counts
        pass
    return frozenset(found)


@cache
def keyword_terminals() -> frozenset[str]:
    from lark.lexer import PatternStr

    return frozenset(t.name for t in lark_lexer().terminals
                     if isinstance(t.pattern, PatternStr) and _WORD.match(t.pattern.value))


# ---- scope classes ----------------------------------------------------------------------------

@cache
def has(scopes: tuple[str, ...], prefix: str) -> bool:
    """Whether one of `scopes` is `prefix` or under it (has(sc, "comment"): any comment)."""
    return any(s == prefix or s.startswith(prefix + ".") for s in scopes)


def is_keyword_scope(scope: str) -> bool:
    if scope.startswith("keyword.other.unit"):
        return False
    return scope.startswith(("keyword.", "storage.", "constant.language.boolean"))


@cache
def keywordish(scopes: tuple[str, ...]) -> bool:
    return any(is_keyword_scope(s) for s in scopes)


# What a name may be given, and which role in the text justifies it.
_NAME_SCOPES = {"entity.name": "declared", "support.type": "type", "keyword.other.unit": "unit",
                "support.function": "function", "variable.language": "value",
                "constant.language.halt": "halt", "keyword.operator.temporal": "formula"}
# The scope each terminal of the lexer must have (keywords and names are handled apart).
TERMINAL_SCOPE = {
    "COMMENT": "comment.line", "BLOCK_COMMENT": "comment.block", "STRING": "string.quoted.double",
    "CMP": "keyword.operator.comparison", "ASSIGN": "keyword.operator.assignment",
    "PLUS": "keyword.operator.arithmetic", "MINUS": "keyword.operator.arithmetic",
    "STAR": "keyword.operator.arithmetic", "SLASH": "keyword.operator.arithmetic",
    "PERCENT": "keyword.operator.arithmetic", "_ARROW": "keyword.operator.arrow",
    "_DOTDOT": "keyword.operator.range", "DOT": "punctuation.accessor",
    "LPAR": "punctuation.section.parens", "RPAR": "punctuation.section.parens",
    "LBRACE": "punctuation.section.braces", "RBRACE": "punctuation.section.braces",
    "LSQB": "punctuation.section.brackets", "RSQB": "punctuation.section.brackets",
    "COMMA": "punctuation.separator.comma", "COLON": "punctuation.separator.colon",
}


@cache
def code_scoped(scopes: tuple[str, ...]) -> bool:
    """Whether `scopes` say code (a keyword, number, name...), which no comment or string holds."""
    return keywordish(scopes) or any(has(scopes, x) for x in
                                     ("constant.numeric", "invalid", "entity.name", "support", "variable"))


def number_scope(text: str) -> str:
    low = text.lower()
    if low.startswith("0b"):
        return "constant.numeric.integer.binary"
    if low.startswith("0x"):
        return "constant.numeric.integer.hexadecimal"
    if "." in low or "e" in low:
        return "constant.numeric.float.decimal"
    return "constant.numeric.integer.decimal"


# ---- lexing, with the lexer's errors turned into regions ------------------------------------

@dataclass
class Region:
    start: int
    end: int
    kind: str  # illegal | string (unterminated) | comment (unterminated)


def lex(text: str):
    """The lexer's tokens of `text`, and the regions it could not lex: a character it refuses
    (lexed past as a blank), a string left open (to the end of its line), a block comment left
    open (to the end of the file)."""
    import lark

    masked = text
    regions: list[Region] = []
    while True:
        tokens = []
        _COMMENTS.clear()
        try:
            for tok in lark_lexer().lex(masked):
                tokens.append(tok)
            error = None
        except lark.exceptions.UnexpectedCharacters as e:
            error = e.pos_in_stream
        tokens = sorted(tokens + _COMMENTS, key=lambda t: t.start_pos)
        for a, b in zip(tokens, tokens[1:]):
            if a.type == "SLASH" and b.type == "STAR" and b.start_pos == a.end_pos:
                regions.append(Region(a.start_pos, len(text), "comment"))
                return [t for t in tokens if t.start_pos < a.start_pos], regions
        if error is None:
            return tokens, regions
        if masked[error] == '"':
            eol = masked.find("\n", error)
            eol = len(masked) if eol < 0 else eol
            regions.append(Region(error, eol, "string"))
        else:
            eol = error + 1
            regions.append(Region(error, eol, "illegal"))
        masked = masked[:error] + " " * (eol - error) + masked[eol:]


REFUSED = {"illegal": "_ILLEGAL", "string": "_OPEN_STRING", "comment": "_OPEN_COMMENT"}


def lex_with_refusals(text: str):
    """lex(), with each refused region in the token stream as a token of its own (of a type in
    REFUSED), so that no role is given across it."""
    from lark import Token

    tokens, regions = lex(text)
    tokens = sorted(tokens + [Token(REFUSED[r.kind], text[r.start:r.end], start_pos=r.start, end_pos=r.end)
                              for r in regions], key=lambda t: t.start_pos)
    return tokens, regions


# ---- the check --------------------------------------------------------------------------------

@dataclass
class Problem:
    path: str
    line: int
    col: int
    message: str

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.col}: error: {self.message}"


def _blank_between(text: str, a, b) -> bool:
    gap = text[a.end_pos:b.start_pos]
    return gap != "" and gap.strip(" \t\f\r") == ""


_DECLARING = {"CONTROLLER", "CONST", "PARAM", "EFFECTOR", "RECEPTOR", "MEMORY", "VIRTUAL", "TASK",
              "REACTION", "_AS", "REQUIRE"}
_TYPED = {"PARAM", "RECEPTOR", "MEMORY", "VIRTUAL"}
_COMMENTS_AND_OPEN = ("COMMENT", "BLOCK_COMMENT", "_OPEN_COMMENT")


def roles(text: str, tokens) -> dict[int, set[str]]:
    """For each name token (by index), the roles its place gives it (declared, type, unit,
    function, value, halt): what the grammar is expected to scope it as."""
    words = language_words()
    keywords = keyword_terminals()
    sig = [i for i, t in enumerate(tokens) if t.type not in _COMMENTS_AND_OPEN]
    roles: dict[int, set[str]] = {i: set() for i, t in enumerate(tokens) if t.type == "NAME"}

    # A declaring word names what follows it, keyword or not, unless it is itself so named
    # (in 'const const x' the second 'const' is the name).
    # So does a dot the word right after it (in 'x.const y' 'const' is a component).
    named: set[int] = set()  # positions in sig of the words a declaring word or a dot names
    for k, i in enumerate(sig[:-1]):
        nxt = tokens[sig[k + 1]]
        if (tokens[i].type == "DOT" and sig[k + 1] == i + 1 and tokens[i].end_pos == nxt.start_pos
                and (nxt.type == "NAME" or nxt.type in keywords)):
            named.add(k + 1)
        elif (tokens[i].type in _DECLARING and k not in named and sig[k + 1] == i + 1
                and (nxt.type == "NAME" or nxt.type in keywords) and _blank_between(text, tokens[i], nxt)):
            named.add(k + 1)
            if nxt.type == "NAME":
                roles[sig[k + 1]].add("declared")
            # 'KIND NAME : TYPE' on one line, with no comment in it
            if (tokens[i].type in _TYPED and k + 3 < len(sig) and sig[k + 3] == i + 3
                    and tokens[i + 2].type == "COLON" and tokens[i + 3].type == "NAME"
                    and str(tokens[i + 3]) in words["type"]):
                roles[i + 3].add("type")

    for i in (i for i, t in enumerate(tokens) if t.type == "NAME"):
        if tokens[i].start_pos in formula_positions(text):
            roles[i].add("formula")

    in_partition = False
    for k, i in enumerate(sig):
        tok = tokens[i]
        prev = tokens[sig[k - 1]] if k > 0 else None
        nxt = tokens[sig[k + 1]] if k + 1 < len(sig) else None
        if tok.type == "PARTITION":
            in_partition = True
        elif tok.type == "RBRACE":
            in_partition = False
        if tok.type != "NAME":
            continue
        value = str(tok)
        # a subspace: its name first on its line, or after '{' or ';', then ':'
        if (in_partition and nxt is not None and nxt.type == "COLON"
                and (prev is None or prev.type in ("LBRACE", "_SEP"))
                and text[prev.end_pos if prev else 0:tok.start_pos].strip(" \t\f\r") == ""
                and text[tok.end_pos:nxt.start_pos].strip(" \t\f\r") == ""):
            roles[i].add("declared")
        if value in words["halt"] and prev is not None and prev.type == "HALT" \
                and k - 1 not in named and _blank_between(text, prev, tok):
            roles[i].add("halt")
        after_dot = prev is not None and prev.type == "DOT" and prev.end_pos == tok.start_pos
        if value in words["function"] and not after_dot:
            roles[i].add("function")
        if value in words["value"] and not after_dot:
            roles[i].add("value")

    # The unit: the last word of a period statement (which only a block comment carries
    # past its line), followed by nothing but comments (block comments that end on its line).
    for k, i in enumerate(sig):
        if tokens[i].type != "PERIOD" or k in named:
            continue
        j = k + 1
        while j < len(sig) and tokens[sig[j]].type != "_SEP":
            j += 1
        last = sig[j - 1]
        unit = tokens[last]
        stop = sig[j] if j < len(sig) else len(tokens)
        if (j - 1 > k and j - 1 not in named and unit.type == "NAME" and str(unit) in words["unit"]
                and all(tokens[x].type == "COMMENT" or (tokens[x].type == "BLOCK_COMMENT"
                                                        and "\n" not in str(tokens[x]))
                        for x in range(last + 1, stop))):
            roles[last].add("unit")
    return roles


def check_text(grammar: TextMateGrammar, text: str, path: str = "<text>") -> list[Problem]:
    """Every disagreement between the grammar's scopes and the lexer's tokens in `text`."""
    scopes = char_scopes(grammar, text)
    tokens, regions = lex_with_refusals(text)
    problems: list[Problem] = []
    line_starts = [0] + [i + 1 for i, c in enumerate(text) if c == "\n"]

    def where(pos: int) -> tuple[int, int]:
        import bisect

        ln = bisect.bisect_right(line_starts, pos) - 1
        return ln + 1, pos - line_starts[ln] + 1

    def report(pos: int, message: str) -> None:
        problems.append(Problem(path, *where(pos), message))

    def each_char(start: int, end: int):
        for p in range(start, end):
            if text[p] not in " \t\f\r\n":
                yield p

    def require(start: int, end: int, what: str, test, message: str) -> None:
        for p in each_char(start, end):
            if not test(scopes[p]):
                report(p, f"{what}: {message} (has {' '.join(scopes[p][1:]) or 'no scope'})")
                return

    keyword_types = keyword_terminals()
    roles_ = roles(text, tokens)
    for i, tok in enumerate(tokens):
        s, e, t = tok.start_pos, tok.end_pos, tok.type
        if t in REFUSED.values():
            continue
        what = repr(str(tok)) if len(str(tok)) <= 20 else repr(str(tok)[:17] + "...")
        if t in keyword_types:
            require(s, e, f"keyword {what}", lambda sc: keywordish(sc) and not has(sc, "comment")
                    and not has(sc, "string"), "not scoped as a keyword")
        elif t == "NAME":
            expected = roles_[i]
            for p in each_char(s, e):
                sc = scopes[p]
                got = {role for prefix, role in _NAME_SCOPES.items() if has(sc, prefix)}
                for role in sorted(expected - got):
                    report(p, f"name {what} is {'a ' + role if role != 'declared' else 'declared'} "
                           f"here but not scoped so (has {' '.join(sc[1:]) or 'no scope'})")
                for role in sorted(got - expected):
                    report(p, f"name {what} is scoped as {role} but is not one here")
                bad = [x for x in sc[1:] if not x.startswith("meta.")
                       and not any(x == pre or x.startswith(pre + ".") for pre in _NAME_SCOPES)]
                if bad:
                    report(p, f"name {what} has the scope {bad[0]}")
                break  # one character speaks for the name
        elif t == "NUMBER":
            want = number_scope(str(tok))
            require(s, e, f"number {what}", lambda sc: has(sc, want), f"not scoped {want}")
        elif t == "_SEP":
            if str(tok) == ";":
                require(s, e, "';'", lambda sc: has(sc, "punctuation.terminator"),
                        "not scoped punctuation.terminator")
        elif t in TERMINAL_SCOPE:
            want = TERMINAL_SCOPE[t]
            require(s, e, f"{t.lower()} {what}", lambda sc: has(sc, want), f"not scoped {want}")
            if t in ("COMMENT", "BLOCK_COMMENT", "STRING"):
                for p in each_char(s, e):
                    sc = scopes[p]
                    if code_scoped(sc):
                        report(p, f"{t.lower()} {what} has a scope of code inside it: "
                               f"{' '.join(sc[1:])}")
                        break
        else:
            report(s, f"the lexer's terminal {t} has no expected scope; add it to TERMINAL_SCOPE "
                   "in editors/textmate/check_scopes.py")
    wants = {"illegal": "invalid.illegal", "string": "string.quoted.double", "comment": "comment.block"}
    for r in regions:
        require(r.start, r.end, f"unterminated {r.kind}" if r.kind != "illegal" else "an illegal character",
                lambda sc: has(sc, wants[r.kind]), f"not scoped {wants[r.kind]}")
    # Nothing outside the lexer's refusals is invalid.
    refused = set()
    for r in regions:
        refused.update(range(r.start, r.end))
    for p, sc in enumerate(scopes):
        if p not in refused and has(sc, "invalid"):
            report(p, f"scoped invalid, but the lexer takes {text[p]!r} here")
            break
    for w in grammar.warnings:
        problems.append(Problem(path, 1, 1, f"the grammar stalls: {w}"))
    grammar.warnings.clear()
    return problems


def check_file(grammar: TextMateGrammar, path: Path) -> list[Problem]:
    shown = str(path)
    data = Path(path).read_bytes()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as e:
        return [Problem(shown, 1, 1, f"not UTF-8 (byte {e.start}); nothing checked")]
    return check_text(grammar, text, shown)


def word_classes(grammar: TextMateGrammar) -> dict[str, frozenset[str]]:
    """The words the grammar gives each class of scope, found by tokenising, in the place each
    class takes, every word its regexes spell (so it sees what a regex says, however written)."""
    sources: list[str] = []

    def collect(node) -> None:
        if isinstance(node, dict):
            for k, v in node.items():
                if k in ("match", "begin", "end") and isinstance(v, str):
                    sources.append(v)
                else:
                    collect(v)
        elif isinstance(node, list):
            for v in node:
                collect(v)

    collect(grammar.raw)
    candidates = set()
    for src in sources:
        candidates.update(re.findall(r"[A-Za-z_][A-Za-z0-9_]*", re.sub(r"\\.", " ", src)))
    places = {"keyword": ("{}", lambda sc: keywordish(sc) and not has(sc, "keyword.operator.temporal")),
              "formula": ("{}", lambda sc: has(sc, "keyword.operator.temporal")),
              "function": ("{}", lambda sc: has(sc, "support.function")),
              "value": ("{}", lambda sc: has(sc, "variable.language")),
              "type": ("receptor x : {}", lambda sc: has(sc, "support.type")),
              "unit": ("period 2 {}", lambda sc: has(sc, "keyword.other.unit")),
              "halt": ("halt {}", lambda sc: has(sc, "constant.language.halt"))}
    out = {}
    for cls, (template, test) in places.items():
        found = set()
        for word in candidates:
            line = template.format(word)
            start = line.rindex(word)
            tokens = grammar.tokenize_lines([line])[0]
            if all(test(sc) for s, e, sc in tokens if s < start + len(word) and e > start) and \
                    any(s <= start < e for s, e, _ in tokens):
                found.add(word)
        out[cls] = frozenset(found)
    return out


def default_files() -> list[Path]:
    files = sorted(ROOT.glob("examples/**/*.react")) + sorted(ROOT.glob("tests/**/*.react"))
    return [f for f in files if f.is_file()]


def main(argv: list[str] | None = None) -> int:
    import argparse

    ap = argparse.ArgumentParser(prog="check_scopes.py", description=__doc__.split("\n\n")[0])
    ap.add_argument("--grammar", type=Path, default=GRAMMAR, help="the grammar (default: %(default)s)")
    ap.add_argument("files", nargs="*", type=Path, help="spec files (default: every example and test spec)")
    args = ap.parse_args(argv)
    try:
        grammar = TextMateGrammar(args.grammar)
        grammar.check()
    except OSError as e:
        print(f"{args.grammar}: error: {e.strerror}", file=sys.stderr)
        return 1
    except ValueError as e:  # not JSON
        print(f"{args.grammar}: error: not a JSON grammar: {e}", file=sys.stderr)
        return 1
    except KeyError as e:
        print(f"{args.grammar}: error: the grammar has no {e}", file=sys.stderr)
        return 1
    except GrammarError as e:
        print(f"{args.grammar}: error: {e}", file=sys.stderr)
        return 1
    bad = 0
    words = language_words()
    for cls, got in word_classes(grammar).items():
        if got != words[cls]:
            bad += 1
            missing, extra = sorted(words[cls] - got), sorted(got - words[cls])
            print(f"{args.grammar}: error: the {cls} words differ from the language's: "
                  f"missing {missing}, extra {extra}", file=sys.stderr)
    files = args.files or default_files()
    for f in files:
        try:
            problems = check_file(grammar, f)
        except OSError as e:
            print(f"{f}: error: {e.strerror}", file=sys.stderr)
            bad += 1
            continue
        for p in problems:
            print(p, file=sys.stderr)
        bad += len(problems)
    print(f"{len(files)} files checked, {bad} problem{'s' if bad != 1 else ''}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
