"""check_scopes.py's tokeniser against the real engine: VS Code's vscode-textmate over
Oniguruma (vscode-oniguruma), on every spec and on random text, scope for scope. So what the
Python checks prove of the grammar holds in the editors. Needs node and npm; the two packages
are installed once into .cache/editors-node (outside git), and the test is skipped when npm
cannot fetch them."""

from __future__ import annotations

import json
import os
import random
import subprocess

import pytest

from .npm import cached_packages
from .scopes import ROOT, load, spec_files

pytestmark = pytest.mark.editors

cs = load()
PACKAGES = {"vscode-textmate": "9.4.0", "vscode-oniguruma": "2.0.1"}
SCRIPT = ROOT / "tests" / "editors" / "tm_tokenize.js"


@pytest.fixture(scope="session")
def node_modules():
    return cached_packages("editors-node", PACKAGES)


def engine_tokens(node_modules, files):
    env = dict(os.environ, NODE_PATH=str(node_modules))
    r = subprocess.run(["node", str(SCRIPT), str(cs.GRAMMAR), *map(str, files)], capture_output=True,
                       text=True, env=env, timeout=120)
    assert r.returncode == 0, r.stderr
    return json.loads(r.stdout)


def per_char(line: str, tokens, utf16: bool) -> list[tuple[str, ...] | None]:
    """The scopes of each character of `line` (JavaScript counts in UTF-16 code units)."""
    units = []  # the character each UTF-16 unit belongs to
    for i, c in enumerate(line):
        units += [i] * (2 if utf16 and ord(c) > 0xFFFF else 1)
    out: list[tuple[str, ...] | None] = [None] * len(line)
    for start, end, scopes in tokens:
        for u in range(start, end):
            out[units[u] if utf16 else u] = tuple(scopes)
    return out


def compare(grammar, node_out, files) -> list[str]:
    diffs = []
    for f in files:
        text = f.read_text(encoding="utf-8")
        lines = [ln[:-1] if ln.endswith("\r") else ln for ln in text.split("\n")]
        ours = grammar.tokenize_lines(lines)
        theirs = node_out[str(f)]
        assert len(theirs) == len(lines)
        for n, (line, a, b) in enumerate(zip(lines, ours, theirs), start=1):
            pa, pb = per_char(line, a, utf16=False), per_char(line, b, utf16=True)
            if pa != pb:
                col = next(i for i in range(len(line)) if pa[i] != pb[i])
                diffs.append(f"{f}:{n}:{col + 1}: python {pa[col]}, vscode-textmate {pb[col]}")
    return diffs


def test_the_engine_scopes_every_spec_as_the_checker_does(node_modules):
    grammar = cs.TextMateGrammar()
    files = spec_files()
    diffs = compare(grammar, engine_tokens(node_modules, files), files)
    assert not diffs, "\n".join(diffs[:20])


# Pieces of text that meet at every kind of edge: words glued to numbers, comments and strings
# opened and not closed, blanks the lexer skips and blanks it refuses, characters beyond ASCII.
PIECES = ["period", "partition", "const", "controller", "receptor", "halt", "ok", "error", "as", "main",
          "reaction", "if", "then", "otherwise", "steps", "from", "x", "V1", "_1", "1_", "xs", "real", "int",
          "abs", "time", "x.abs", "2ms", "ms", "s", "0b01", "0x1F", "1.5e3", "12", "..", "...", ".", "->", "-",
          "=", "==", "+=", "!=", "%", "!", "@", ":", ";", ",", "{", "}", "(", ")", "[", "]", "/*", "*/", "//",
          "//*", "*//", "/**/", '"', '"a\\"b"', "\\", " ", "  ", "\t", "\f", "\x0b", "\xa0", "\u00e9", "\U0001d49c",
          "\n", "\r\n"]


def test_the_engine_agrees_on_random_text(node_modules, tmp_path):
    rng = random.Random(20240611)
    files = []
    for k in range(300):
        text = "".join(rng.choice(PIECES) + (" " if rng.random() < 0.5 else "")
                       for _ in range(rng.randint(5, 60)))
        f = tmp_path / f"r{k}.react"
        f.write_text(text, encoding="utf-8", newline="")
        files.append(f)
    grammar = cs.TextMateGrammar()
    diffs = compare(grammar, engine_tokens(node_modules, files), files)
    assert not diffs, "\n".join(diffs[:20])
    assert not grammar.warnings
