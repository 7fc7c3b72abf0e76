"""The Vim syntax (editors/vim): its word lists are the language's, and, where vim is
installed, it highlights every token of the examples and golden specs as the lexer reads it:
keywords, comments, strings, numbers, declared names, types, units, builtins."""

from __future__ import annotations

import bisect
import re
import shutil
import subprocess

import pytest

from .scopes import ROOT, load, valid_specs

cs = load()
VIM = ROOT / "editors" / "vim"
SYNTAX = VIM / "syntax" / "react.vim"

KEYWORD_GROUPS = {"reactDeclaration", "reactModifier", "reactConditional", "reactControl",
                  "reactKeyword", "reactLogical", "reactBoolean"}
CLASS_GROUP = {"function": "reactBuiltin", "value": "reactBuiltinVar", "type": "reactType",
               "halt": "reactHaltKind", "formula": "reactTemporal"}
_OPTIONS = {"contained", "transparent", "skipwhite", "skipnl", "skipempty", "fold", "display",
            "extend", "conceal", "concealends", "oneline", "keepend", "excludenl"}


def vim_keywords() -> dict[str, set[str]]:
    """The words of each group's ':syntax keyword' lines in the syntax file."""
    text = re.sub(r"\n\s*\\", " ", SYNTAX.read_text())  # join continuation lines
    groups: dict[str, set[str]] = {}
    for line in text.splitlines():
        parts = line.split()
        if len(parts) >= 3 and parts[0] in ("syn", "syntax") and parts[1] == "keyword":
            words = {w for w in parts[3:] if "=" not in w and w not in _OPTIONS}
            groups.setdefault(parts[2], set()).update(words)
    return groups


def test_the_vim_word_lists_are_the_languages():
    groups = vim_keywords()
    words = cs.language_words()
    keyword_lists = [groups.get(g, set()) for g in sorted(KEYWORD_GROUPS)]
    assert set().union(*keyword_lists) == words["keyword"]
    assert sum(map(len, keyword_lists)) == len(words["keyword"])  # each in one group
    for cls, group in CLASS_GROUP.items():
        assert groups[group] == words[cls], group
    assert set(groups) == KEYWORD_GROUPS | set(CLASS_GROUP.values()) | {"reactTodo"}


def words_in_place() -> str:
    """Every word of every class, in the place its class is highlighted in."""
    words = cs.language_words()
    lines = [f"task t {{ {w} }}" for w in sorted(words["keyword"])]
    lines += [f"period 2 {u} // the unit" for u in sorted(words["unit"])]
    lines += [f"receptor r : {t}" for t in sorted(words["type"])]
    lines += [f"then halt {h}" for h in sorted(words["halt"])]
    lines += [f"virtual v = {f}(x) + a.{f}" for f in sorted(words["function"])]
    lines += [f"virtual v = {v} + robot.{v}" for v in sorted(words["value"])]
    lines += ["require r1: once[0 s, inf) x > 0 since historically y", "require r2: prev always eventually x",
              "require r3: subspace == A"]
    return "\n".join(lines) + "\n"


_OPERATORS = {"CMP", "ASSIGN", "PLUS", "MINUS", "STAR", "SLASH", "PERCENT", "_ARROW", "_DOTDOT"}
_ROLE_GROUPS = {"declared": {"reactDeclName", "reactSubspace"}, "type": {"reactType"},
                "unit": {"reactUnit"}, "function": {"reactBuiltin"}, "value": {"reactBuiltinVar"},
                "halt": {"reactHaltKind"}, "formula": {"reactTemporal"}}


def expectations(text: str):
    """(offset, the groups allowed there, what it is) for every character worth checking."""
    tokens, regions = cs.lex_with_refusals(text)
    assert not regions
    roles = cs.roles(text, tokens)
    keywords = cs.keyword_terminals()
    for i, tok in enumerate(tokens):
        s, e, t = tok.start_pos, tok.end_pos, tok.type
        what = f"{t} {str(tok)[:20]!r}"
        if t in keywords:
            yield s, KEYWORD_GROUPS, what
        elif t == "NAME":
            allowed = set().union(*(_ROLE_GROUPS[r] for r in roles[i])) if roles[i] \
                else {"", "reactComponent"}
            yield s, allowed, what
        elif t == "NUMBER":
            group = "reactFloat" if cs.number_scope(str(tok)).startswith("constant.numeric.float") \
                else "reactNumber"
            yield s, {group}, what
            yield e - 1, {group}, what
        elif t in ("COMMENT", "BLOCK_COMMENT", "STRING"):
            allowed = {"COMMENT": {"reactComment", "reactTodo"},
                       "BLOCK_COMMENT": {"reactBlockComment", "reactTodo"},
                       "STRING": {"reactString", "reactEscape"}}[t]
            # its ends, and the start of every word in it (where a keyword would show)
            inside = {s, e - 1} | {s + m.start() for m in re.finditer(r"(?<![A-Za-z0-9_])\w", str(tok))}
            for p in sorted(inside):
                if text[p] not in " \t\r\n":
                    yield p, allowed, what
        elif t in _OPERATORS:
            yield s, {"reactOperator"}, what


_DRIVER = r"""
let s:files = readfile('{files}')
let s:out = []
let s:cur = -1
for s:p in readfile('{positions}')
  let [s:f, s:l, s:c] = map(split(s:p), 'str2nr(v:val)')
  if s:f != s:cur
    execute 'edit ' . fnameescape(s:files[s:f])
    let s:cur = s:f
    call add(s:out, 'filetype ' . &filetype)
  endif
  call add(s:out, '=' . synIDattr(synID(s:l, s:c, 1), 'name'))
endfor
call writefile(s:out, '{out}')
qall!
"""


@pytest.mark.skipif(shutil.which("vim") is None, reason="vim is not installed (`make test` installs it with apt where it may)")
def test_vim_highlights_every_token_as_the_lexer_reads_it(tmp_path):
    words = tmp_path / "words.react"
    words.write_text(words_in_place())
    files = [*valid_specs(), words]
    checks, positions = [], []
    for n, f in enumerate(files):
        text = f.read_text(encoding="utf-8")
        starts = [0] + [i + 1 for i, c in enumerate(text) if c == "\n"]
        for offset, allowed, what in expectations(text):
            line = bisect.bisect_right(starts, offset) - 1
            col = len(text[starts[line]:offset].encode()) + 1  # vim counts bytes
            positions.append(f"{n} {line + 1} {col}")
            checks.append((f"{f.relative_to(ROOT) if f.is_relative_to(ROOT) else f.name}:{line + 1}:"
                           f"{offset - starts[line] + 1}", allowed, what))
    (tmp_path / "files").write_text("\n".join(map(str, files)) + "\n")
    (tmp_path / "positions").write_text("\n".join(positions) + "\n")
    driver = tmp_path / "driver.vim"
    driver.write_text(_DRIVER.format(files=tmp_path / "files", positions=tmp_path / "positions",
                                     out=tmp_path / "out"))
    r = subprocess.run(["vim", "-es", "-N", "-u", "NONE", "-i", "NONE", "--cmd", f"set rtp^={VIM}",
                        "-c", "filetype on", "-c", "syntax on", "-c", f"source {driver}"],
                       capture_output=True, text=True, timeout=60, stdin=subprocess.DEVNULL)
    out = (tmp_path / "out").read_text().splitlines() if (tmp_path / "out").exists() else []
    assert out, f"vim wrote nothing (exit {r.returncode}): {r.stdout} {r.stderr}"
    filetypes = [line.split(" ", 1)[1] for line in out if line.startswith("filetype ")]
    assert filetypes == ["react"] * len(files)  # ftdetect/react.vim
    groups = [line[1:] for line in out if line.startswith("=")]
    assert len(groups) == len(checks)
    wrong = [f"{where}: {what} is {group or 'not highlighted'}, not {' or '.join(sorted(allowed))}"
             for (where, allowed, what), group in zip(checks, groups) if group not in allowed]
    assert not wrong, "\n".join(wrong[:30])
    assert len(checks) > 10000  # every example and golden spec was looked at
