"""`reactc fmt`: the one canonical layout of a spec. docs/fmt.md gives the rules.

The spec is parsed by the grammar's own LALR parser, once more with every token kept in
the tree (Lark's keep_all_tokens); the comments the grammar ignores are found between
those tokens with the grammar's own comment terminals. A comment belongs to the code
token before it when it starts on that token's line, else to the code token after it
(or to the end of the file). The printer walks the
tree and writes every token again, in order: it chooses the line breaks (the tree's
items, the author's breaks inside an expression, a break a comment needs) and the
spaces, and each comment goes out with its token. A last pass over the lines aligns the
arrows of a partition's rules and the trailing comments of a run of lines.

The result is checked before it is returned: it lexes and parses to the same tokens and
the same comments as the input, or the formatter refuses it as a bug of its own."""

from __future__ import annotations

import bisect
import re
from collections import defaultdict
from dataclasses import dataclass, field
from functools import cache
from itertools import count

from lark import Token, Tree

from .diagnostics import DiagnosticError, Diagnostics
from .grammar import braced_rules, expression_rules, lark_parser_all_tokens
from .parser import parse
from .source import Source

INDENT = 2  # spaces per level of braces
CONTINUATION = 4  # extra indent of a broken line outside any expression
COMMENT_GAP = 2  # spaces before a trailing comment, at least

_NO_SPACE_BEFORE = frozenset({"RPAR", "RSQB", "COMMA", "DOT"})
_GLUE_AFTER = frozenset({"LPAR", "LSQB", "DOT"})


@dataclass(frozen=True)
class _Comment:
    text: str
    start: int  # offset in the source
    line: int
    end_line: int
    is_line: bool  # a // comment, which runs to the end of its line


@cache
def _comment_pattern() -> re.Pattern[str]:
    """The grammar's two comment terminals, as one regex."""
    term = {t.name: t.pattern.to_regexp() for t in lark_parser_all_tokens().terminals}
    return re.compile(f"(?P<line>{term['COMMENT']})|{term['BLOCK_COMMENT']}")


def _comments(text: str, code: list[Token]) -> list[_Comment]:
    """The comments between the code tokens. Between two tokens there is nothing but
    blanks, line ends, ';' and comments, so there a '/' can only start a comment."""
    newlines = [m.start() for m in re.finditer("\n", text)]
    bounds = [0] + [x for t in code for x in (t.start_pos, t.end_pos)] + [len(text)]
    out = []
    for lo, hi in zip(bounds[::2], bounds[1::2]):
        for m in _comment_pattern().finditer(text, lo, hi):
            line = bisect.bisect_left(newlines, m.start()) + 1
            end_line = bisect.bisect_left(newlines, m.end() - 1) + 1
            is_line = m.group("line") is not None
            body = m.group().rstrip() if is_line else m.group().replace("\r\n", "\n")
            out.append(_Comment(body, m.start(), line, end_line, is_line))
    return out


def _tokens(tree: Tree) -> list[Token]:
    """The tree's tokens in source order, without the statement separators."""
    out: list[Token] = []
    stack: list[Tree | Token | None] = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, Token):
            if node.type != "_SEP":
                out.append(node)
        elif node is not None:
            stack.extend(reversed(node.children))
    return out


@dataclass
class _Attached:
    """Where each comment goes: after code token i (on its line), before token i, or at the end."""

    before: dict[int, list[_Comment]] = field(default_factory=lambda: defaultdict(list))
    after: dict[int, list[_Comment]] = field(default_factory=lambda: defaultdict(list))
    tail: list[_Comment] = field(default_factory=list)


def _attach(code: list[Token], comments: list[_Comment]) -> _Attached:
    starts = [t.start_pos for t in code]
    line_end = {i: t.end_line for i, t in enumerate(code)}  # where the chain after token i ends
    out = _Attached()
    for c in comments:
        i = bisect.bisect_left(starts, c.start)
        if i > 0 and c.line == line_end[i - 1]:
            out.after[i - 1].append(c)
            line_end[i - 1] = c.end_line
        elif i < len(code):
            out.before[i].append(c)
        else:
            out.tail.append(c)
    return out


# ---- the lines the printer makes ---------------------------------------------------------

@dataclass
class _Line:
    """One output line. Its parts change only through add, insert, pop and replace, which
    keep its width and its line breaks counted: the printer asks for them at every token,
    and summing the parts each time made a long line quadratic."""

    indent: int
    # (kind, text, where): kind is code, comment or pad; where, a comment's offset in the source
    parts: list[tuple[str, str, int]] = field(default_factory=list)
    comment: str | None = None  # the trailing comment
    blank: bool = False  # a blank line comes before it
    key: tuple | None = None  # lines of one run share it; None: never aligned
    box: int | None = None  # the block a comment-only line is in
    only_comment: bool = False
    comment_col: int | None = None
    chars: int = 0  # of the parts
    breaks: int = 0  # line ends inside the parts (a block comment's)

    def _count(self, text: str, sign: int) -> None:
        self.chars += sign * len(text)
        self.breaks += sign * text.count("\n")

    def add(self, kind: str, text: str, where: int = -1) -> None:
        self.parts.append((kind, text, where))
        self._count(text, 1)

    def insert(self, k: int, kind: str, text: str, where: int = -1) -> None:
        self.parts.insert(k, (kind, text, where))
        self._count(text, 1)

    def pop(self) -> tuple[str, str, int]:
        part = self.parts.pop()
        self._count(part[1], -1)
        return part

    def replace(self, k: int, kind: str, text: str, where: int = -1) -> None:
        self._count(self.parts[k][1], -1)
        self.parts[k] = (kind, text, where)
        self._count(text, 1)

    def width(self) -> int:
        return self.indent + self.chars

    def multiline(self) -> bool:
        return self.breaks > 0

    def render(self) -> str:
        head = " " * self.indent + "".join(t for _, t, _ in self.parts)
        if self.comment is None:
            return head
        if self.only_comment:
            return " " * self.indent + self.comment
        gap = COMMENT_GAP if self.comment_col is None else self.comment_col - len(head)
        return head + " " * gap + self.comment


# Where a blank line of the source is kept, by the kind of line start: before the first
# leading comment, between comments, before the token after comments, before the token alone.
_BLANKS = {
    "first": (False, True, True, False),  # the first item of a block (or of the file)
    "item": (True, True, True, True),
    "close": (True, True, False, False),  # the '}' of a block with items
    "close_empty": (False, True, False, False),
    "cont": (False, False, False, False),  # a broken line inside an item
}


@dataclass
class _Start:
    """How the next token starts a line: its indent and run key, and its comments' place."""

    indent: int
    key: tuple | None
    comment_indent: int
    box: int | None
    kind: str


@dataclass
class _Root:
    """An expression being printed: the column it starts at and its open parentheses."""

    col: int | None = None
    parens: list[int] = field(default_factory=list)


class _Printer:
    def __init__(self, code: list[Token], attached: _Attached):
        self.index = {id(t): i for i, t in enumerate(code)}
        self.at = attached
        self.lines: list[_Line] = []
        self.cur: _Line | None = None
        self.start: _Start | None = None
        self.last = 0  # the source line where the last printed token or comment ends
        self.glue = False  # the next token follows without a space
        self.pad_to: int | None = None  # the next token starts at this column (at least one space)
        self.roots: list[_Root] = []
        self.item_indent = 0

    def begin(self, start: _Start) -> None:
        self.start = start
        self.item_indent = start.indent

    # -- lines
    def _flush(self) -> None:
        if self.cur is None:
            return
        trailing = []
        while self.cur.parts and self.cur.parts[-1][0] == "comment":
            trailing.insert(0, self.cur.pop()[1].strip())
        if self.cur.comment is not None:
            trailing.append(self.cur.comment)
        self.cur.comment = " ".join(trailing) if trailing else None
        if self.cur.comment is not None and "\n" in self.cur.comment:
            self.cur.key = None  # a trailing block comment of several lines is not aligned
        self.lines.append(self.cur)
        self.cur = None

    def _comment_lines(self, comments: list[_Comment], indent: int, box: int | None, kind: str) -> None:
        blank_first, blank_between = _BLANKS[kind][0], _BLANKS[kind][1]
        groups: list[list[_Comment]] = []
        for c in comments:
            if groups and c.line == groups[-1][-1].end_line:
                groups[-1].append(c)
            else:
                groups.append([c])
        for k, group in enumerate(groups):
            allowed = blank_first if k == 0 else blank_between
            line = _Line(indent, comment=" ".join(c.text for c in group), only_comment=True, box=box,
                         blank=allowed and group[0].line - self.last >= 2)
            self.lines.append(line)
            self.last = group[-1].end_line

    def _continuation(self) -> _Start:
        root = self.roots[-1] if self.roots else None
        if root is not None and root.col is not None:
            col = root.parens[-1] if root.parens else root.col
        else:
            col = self.item_indent + CONTINUATION
        return _Start(col, None, col, None, "cont")

    def _breaks_here(self, tok: Token) -> bool:
        """The author broke the line before tok inside an expression: the break is kept."""
        root = self.roots[-1] if self.roots else None
        return root is not None and root.col is not None and tok.line > self.last

    # -- tokens
    def separator(self, sep: Token) -> None:
        """The ';' between two items of a one-line block, before the comments that follow
        the item in the source ahead of it, after those behind it."""
        assert self.cur is not None
        parts = self.cur.parts
        k = len(parts)
        while k > 0 and parts[k - 1][0] == "comment" and parts[k - 1][2] > sep.start_pos:
            k -= 1
        self.cur.insert(k, "code", ";")
        self.glue = False

    def token(self, tok: Token, space: bool, glue_after: bool = False, arrow: int | None = None) -> None:
        i = self.index[id(tok)]
        before = self.at.before.get(i, [])
        own = [c for c in before if c.end_line < tok.line]
        inline = [c for c in before if c.end_line >= tok.line]
        start, self.start = self.start, None
        if start is None and (self.cur is None or own or self.cur.comment is not None or self._breaks_here(tok)):
            start = self._continuation()
        if start is not None:
            self._flush()
            if own:
                self._comment_lines(own, start.comment_indent, start.box, start.kind)
            blank_ok = _BLANKS[start.kind][2 if own else 3]
            first = inline[0].line if inline else tok.line  # where the new line's text starts
            self.cur = _Line(start.indent, key=start.key, blank=blank_ok and first - self.last >= 2)
        line = self.cur
        fresh = not line.parts
        if inline:  # spaced as if they followed the token before them, as they will once formatted
            line.add("code", ("" if fresh or self.glue else " ") + " ".join(c.text for c in inline))
            self.glue = False
        if not line.parts:
            spacing = ""
        elif fresh:  # after the comments that start the line
            spacing = " "
        elif self.pad_to is not None:
            spacing = " " * max(1, self.pad_to - line.width())
        else:
            spacing = " " if space and not self.glue else ""
        self.pad_to = None
        if arrow is not None and line.parts and not line.multiline():
            line.add("pad", str(arrow))
            spacing = ""
        root = self.roots[-1] if self.roots else None
        if root is not None and root.col is None:
            root.col = line.width() + len(spacing)
        line.add("code", spacing + str(tok))
        if root is not None:
            if tok.type == "LPAR":
                root.parens.append(line.width())
            elif tok.type == "RPAR" and root.parens:
                root.parens.pop()
        self.last = tok.end_line
        self.glue = glue_after
        for c in self.at.after.get(i, []):
            if c.is_line:
                line.comment = c.text
            else:
                line.add("comment", ("" if self.glue else " ") + c.text, c.start)
                self.glue = False
            self.last = c.end_line

    def finish(self) -> list[_Line]:
        self._flush()
        if self.at.tail:
            self._comment_lines(self.at.tail, 0, 0, "item")
        _align_arrows(self.lines)
        _align_comments(self.lines)
        return self.lines


def _align_arrows(lines: list[_Line]) -> None:
    """Each pad marker becomes the spaces that put its rule's '->' in its partition's column."""
    widths: dict[str, list[int]] = defaultdict(list)
    for line in lines:
        w = line.indent
        for kind, text, _ in line.parts:
            if kind == "pad":
                widths[text].append(w)
            w += len(text)
    col = {tag: max(ws) + 1 for tag, ws in widths.items()}
    for line in lines:
        w = line.indent
        for k, (kind, text, _) in enumerate(line.parts):
            if kind == "pad":
                line.replace(k, "code", " " * (col[text] - w))
                text = line.parts[k][1]
            w += len(text)


def _align_comments(lines: list[_Line]) -> None:
    """The trailing comments of a run of lines start in one column: two spaces after the
    longest line of the run that has one. A run is the lines of one block (at top level,
    of one kind of declaration) that follow each other; a blank line, a line of another
    block or a continued line ends it, a comment-only line of the same block or a line
    without a comment does not."""
    run: list[_Line] = []
    key: tuple | None = None

    def close() -> None:
        lined = [ln for ln in run if ln.comment is not None and not ln.multiline()]
        if lined:
            col = max(ln.width() for ln in lined) + COMMENT_GAP
            for ln in lined:
                ln.comment_col = col

    for line in lines:
        if line.only_comment:
            if line.blank or key is None or line.box != key[0]:
                close()
                run, key = [], None
            continue
        if line.blank or line.key is None or line.key != key:
            close()
            run, key = [], line.key
        if key is not None:
            run.append(line)
    close()


# ---- the walk over the tree ------------------------------------------------------------------

@dataclass
class _Partition:
    pred_col: int
    tag: int


class _Walker:
    def __init__(self, printer: _Printer, comment_starts: list[int]):
        self.p = printer
        self.comment_starts = comment_starts
        self.boxes = count(1)
        self.indent = 0
        self.key: tuple | None = None
        self.partition: _Partition | None = None

    def spec(self, tree: Tree) -> None:
        items = [c for c in tree.children if isinstance(c, Tree)]
        for k, item in enumerate(items):
            kind = "controller" if item.data == "header" else str(item.data)
            self.key = (0, kind)
            self.p.begin(_Start(0, self.key, 0, 0, "item" if k else "first"))
            self.node(item)

    def tok(self, t: Token, rule: str, space: bool = True, arrow: int | None = None) -> None:
        space = space and not (t.type in _NO_SPACE_BEFORE or (t.type == "LPAR" and rule == "call")
                               or (t.type == "COLON" and rule in ("subspace", "otherwise", "require"))
                               or (t.type == "LSQB" and rule == "interval"))
        glue = t.type in _GLUE_AFTER or (rule == "neg" and t.type == "MINUS")
        self.p.token(t, space, glue, arrow)

    def node(self, n: Tree) -> None:
        kids = [c for c in n.children if c is not None]
        rule = str(n.data)
        first_line = None
        i = 0
        while i < len(kids):
            c = kids[i]
            if isinstance(c, Token):
                if c.type == "LBRACE" and rule in braced_rules():  # a rule that holds a braced list of items
                    j = next(k for k in range(i + 1, len(kids)) if isinstance(kids[k], Token)
                             and kids[k].type == "RBRACE")
                    self.container(rule, c, kids[i + 1:j], kids[j])
                    i = j + 1
                    continue
                if c.type == "_SEP":
                    pass
                elif c.type == "_ARROW" and rule in ("subspace", "otherwise") and self.partition is not None:
                    on_first = self.p.cur is first_line
                    self.tok(c, rule, arrow=self.partition.tag if on_first else None)
                else:
                    self.tok(c, rule)
                    if c.type == "COLON" and rule in ("subspace", "otherwise") and self.partition is not None:
                        self.p.pad_to = self.partition.pred_col
                        first_line = self.p.cur
            elif c.data in expression_rules():  # inside it, an author's line break is kept
                self.root(c)
            else:
                self.node(c)
            i += 1

    def root(self, n: Tree) -> None:
        self.p.roots.append(_Root())
        self.expr(n)
        self.p.roots.pop()

    def expr(self, n: Tree) -> None:
        """The expression's tokens, in order; without recursion, as parentheses may nest deep."""
        stack: list[tuple[Tree | Token | None, str]] = [(n, "")]
        while stack:
            node, rule = stack.pop()
            if isinstance(node, Token):
                self.tok(node, rule)
            elif node is not None:
                stack.extend((c, str(node.data)) for c in reversed(node.children))

    def _has_comments(self, open_: Token, close: Token) -> bool:
        k = bisect.bisect_left(self.comment_starts, open_.end_pos)
        return k < len(self.comment_starts) and self.comment_starts[k] < close.start_pos

    def container(self, rule: str, open_: Token, inner: list, close: Token) -> None:
        if rule == "components":
            items = [t for t in inner if isinstance(t, Token) and t.type == "NAME"]
        else:
            items = [t for t in inner if isinstance(t, Tree)]
        after = {id(t): inner[k + 1] for k, t in enumerate(inner[:-1])}  # by identity: a Token == its text
        self.tok(open_, rule)
        if not items and not self._has_comments(open_, close):
            self.tok(close, rule, space=False)
            return
        if open_.line == close.line:  # a block written on one line stays on one line
            for t in inner:
                if isinstance(t, Tree):
                    self.node(t)
                elif t.type == "_SEP":
                    self.p.separator(t)
                else:
                    self.tok(t, rule)
            self.tok(close, rule)
            return
        owner, outer, saved_partition = self.key, self.indent, self.partition
        box = next(self.boxes)
        self.indent += INDENT
        self.key = (box,)
        self.partition = None
        if rule == "partition":
            names = [len(str(r.children[0])) for r in items if r.data in ("subspace", "otherwise")]
            if names:
                self.partition = _Partition(self.indent + max(names) + 2, box)
        for k, item in enumerate(items):
            self.p.begin(_Start(self.indent, self.key, self.indent, box, "item" if k else "first"))
            if isinstance(item, Token):  # a component name, and the ',' after it
                self.tok(item, rule)
                nxt = after.get(id(item))
                if isinstance(nxt, Token) and nxt.type == "COMMA":
                    self.tok(nxt, rule)
            else:
                self.node(item)
        self.indent, self.key, self.partition = outer, owner, saved_partition
        self.p.begin(_Start(outer, owner, outer + INDENT, box, "close" if items else "close_empty"))
        self.tok(close, rule)


@dataclass(frozen=True)
class _Parsed:
    tree: Tree
    code: list[Token]
    comments: list[_Comment]

    def fingerprint(self) -> tuple[list[tuple[str, str]], list[str]]:
        """What formatting must keep: the tokens the parser saw and the comments. The
        separators count, but not whether one is a ';' or a line end, nor those between the
        names of an effector's components, which may be left out."""
        tokens = []
        stack: list[tuple[Tree | Token | None, str]] = [(self.tree, "start")]
        while stack:
            node, rule = stack.pop()
            if isinstance(node, Token):
                if node.type != "_SEP":
                    tokens.append((node.type, str(node)))
                elif rule != "components":
                    tokens.append((node.type, ""))
            elif node is not None:
                stack.extend((c, str(node.data)) for c in reversed(node.children))
        return tokens, [c.text for c in self.comments]


def _read(text: str) -> _Parsed:
    tree = lark_parser_all_tokens().parse(text)
    code = _tokens(tree)
    return _Parsed(tree, code, _comments(text, code))


def _layout(parsed: _Parsed) -> str:
    printer = _Printer(parsed.code, _attach(parsed.code, parsed.comments))
    _Walker(printer, [c.start for c in parsed.comments]).spec(parsed.tree)
    out: list[str] = []
    for line in printer.finish():
        if line.blank and out:
            out.append("")
        out.append(line.render())
    return "\n".join(out) + "\n"


def format_source(text: str, path: str = "<stdin>") -> str:
    """text in the canonical layout. A spec with syntax errors raises DiagnosticError with
    the parser's diagnostics (what `reactc check` prints for them); the formatted text of
    a spec without is returned whatever the checker would say of it."""
    source = Source(path, text)
    diags = Diagnostics()
    if parse(source, diags) is None or diags.has_errors:
        raise DiagnosticError(source, diags)
    parsed = _read(text)
    out = _layout(parsed)
    if _read(out).fingerprint() != parsed.fingerprint():
        raise AssertionError(f"reactc fmt changed the tokens or the comments of {path}")
    return out
