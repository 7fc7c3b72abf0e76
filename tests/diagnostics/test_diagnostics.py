"""Diagnostics tests: spec files in tests/diagnostics/ carry their expected diagnostics inline.

Convention (clox style, one rule per file). A comment on a line states what the checker
must report, and several may follow each other on one line:

    memory x : real = 1     // error: already declared
    task go {               // error: has no main reaction // note: mark the goal
    memory x : real = 0     // see: the memory 'x' is declared here

  // error: TEXT      an error whose headline is on THIS line and whose message contains TEXT
  // warning: TEXT    the same for a warning
  // note: TEXT       a diagnostic on this line has a note containing TEXT (e.g. the witness)
  // see: TEXT        some diagnostic has a note that points at THIS line and contains TEXT
                      (the "first declared here" of a duplicate)
  // error@+2: TEXT   any of the above, about the line 2 below (or @-1 above) this comment;
                      for places where a comment cannot go (an unterminated string or comment)
  // allow-warnings   warnings the file does not list are tolerated
  // real: float      the file is checked as `reactc check --real float` checks it

Every expectation must be met, and every error (and every warning, unless the file says
allow-warnings) must be expected: a file with no expectations must check clean. All
spans must lie inside the file. A few cases also go through the `reactc` command to pin
the exact rendered format and the exit codes. Inputs that cannot be written as a
readable file (binary junk, 10 MB, deep nesting) are generated at the bottom.
"""

from __future__ import annotations

import random
import re
from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

from reactc.driver import front_end
from reactc.diagnostics import Diagnostics, render_all
from reactc.grammar import lark_parser
from reactc.source import Source

ROOT = Path(__file__).resolve().parents[2]
CASES = ROOT / "tests" / "diagnostics"
SPEC_FILES = sorted(CASES.glob("*.react"))

_EXPECT = re.compile(r"//\s*(error|warning|note|see)(?:@([+-]\d+))?:\s*(.*?)\s*(?=//|$)")


@dataclass(frozen=True)
class Expect:
    kind: str  # error | warning | note | see
    line: int  # the line it is about
    text: str
    written_at: int  # the line the comment is on


def real_of(text: str) -> str:
    """The arithmetic a case is checked in: `// real: float`, else double."""
    return "float" if re.search(r"//\s*real:\s*float", text) else "double"


def expectations(text: str) -> tuple[list[Expect], bool]:
    out = []
    for n, line in enumerate(text.split("\n"), start=1):
        for m in _EXPECT.finditer(line):
            offset = int(m.group(2)) if m.group(2) else 0
            out.append(Expect(m.group(1), n + offset, m.group(3), n))
    return out, "// allow-warnings" in text


def _met(e: Expect, diags: Diagnostics) -> bool:
    if e.kind in ("error", "warning"):
        return any(d.severity == e.kind and d.span.line == e.line and e.text in d.message
                   for d in diags.items)
    if e.kind == "note":
        return any(d.span.line == e.line and any(e.text in n.message for n in d.notes)
                   for d in diags.items)
    return any(n.span is not None and n.span.line == e.line and e.text in n.message
               for d in diags.items for n in d.notes)


def assert_spans_inside(source: Source, diags: Diagnostics) -> None:
    lines = source.text.split("\n")
    for d in diags.items:
        spans = [d.span] + [n.span for n in d.notes if n.span is not None]
        for sp in spans:
            assert 1 <= sp.line <= len(lines), f"{d.message!r}: line {sp.line} outside the file"
            assert 1 <= sp.col <= len(lines[sp.line - 1]) + 1, \
                f"{d.message!r}: column {sp.col} outside line {sp.line}"


# Lark's names for tokens must never reach a user: RBRACE, _SEP, __ANON_0, $END ...
_TOKEN_NAMES = {t.name for t in lark_parser().terminals} | {"$END"}


def assert_words_not_tokens(diags: Diagnostics) -> None:
    for d in diags.items:
        for msg in [d.message] + [n.message for n in d.notes]:
            assert "__ANON" not in msg and "$END" not in msg, msg
            unquoted = re.sub(r"'[^']*'", "", msg)
            leaked = sorted(set(re.findall(r"[A-Z_][A-Z0-9_]+", unquoted)) & _TOKEN_NAMES)
            assert not leaked, f"token names {leaked} in {msg!r}"


@pytest.mark.parametrize("path", SPEC_FILES, ids=[p.stem for p in SPEC_FILES])
def test_spec_file(path: Path) -> None:
    fe = front_end(str(path), real_of(path.read_text()))
    source, diags, model = fe.source, fe.diags, fe.model
    rendered = render_all(source, diags)
    expected, allow_warnings = expectations(source.text)
    missing = [e for e in expected if not _met(e, diags)]
    assert not missing, "expected but not reported:\n" + "\n".join(
        f"  line {e.line}: {e.kind}: {e.text}" for e in missing) + "\nreported:\n" + rendered
    for d in diags.items:
        if d.severity == "warning" and allow_warnings:
            continue
        covered = any(e.kind == d.severity and e.line == d.span.line and e.text in d.message
                      for e in expected)
        assert covered, f"unexpected {d.severity} on line {d.span.line}: {d.message}\n{rendered}"
    assert_spans_inside(source, diags)
    assert_words_not_tokens(diags)
    # a spec with errors yields no model; one without errors yields one
    assert (model is None) == diags.has_errors


def test_every_rule_file_expects_something() -> None:
    """A case file that expects nothing must say so by its name (accept_*, *_sound, ...)."""
    silent = [p.name for p in SPEC_FILES if not expectations(p.read_text())[0]]
    assert all(re.search(r"accept|sound|covers", n) for n in silent), silent


def test_examples_check_clean(reactc) -> None:
    for path in sorted((ROOT / "examples").rglob("*.react")):
        fe = front_end(str(path))
        source, diags, model = fe.source, fe.diags, fe.model
        assert not diags.items, render_all(source, diags)
        assert model is not None


# ---- the rendered format and exit codes, through the command -------------------------

@pytest.fixture
def reactc(reactc):
    """The command in this process (tests/conftest.py), from the checkout unless told."""
    return lambda *args, cwd=ROOT: reactc(*args, cwd=cwd)


def test_cli_renders_error_source_caret_and_located_note(reactc) -> None:
    rel = "tests/diagnostics/names_duplicate.react"
    done = reactc("check", rel)
    assert done.returncode == 1
    lines = done.stderr.splitlines()
    i = lines.index(f"{rel}:6:8: error: 'x' is already declared")
    assert lines[i + 1] == "  memory x : real = 1          // error: 'x' is already declared"
    assert lines[i + 2] == "         ^"
    assert lines[i + 3] == f"{rel}:5:8: note: the memory 'x' is declared here"
    assert done.stdout == ""


def test_cli_caret_spans_the_token(reactc) -> None:
    rel = "tests/diagnostics/names_undefined.react"
    done = reactc("check", rel)
    assert done.returncode == 1
    lines = done.stderr.splitlines()
    i = lines.index(f"{rel}:8:17: error: undefined name 'dsit'")
    assert lines[i + 1].startswith("      step { m += dsit }")
    assert lines[i + 2] == "  " + " " * 16 + "^~~~"
    assert lines[i + 3] == "note: did you mean 'dist'?"


def test_cli_witness_notes_of_a_gap(reactc) -> None:
    rel = "tests/diagnostics/partition_gap_boundary.react"
    done = reactc("check", rel)
    assert done.returncode == 1
    head = f"{rel}:7:3: error: the partition of task 'go' does not cover every reading"
    lines = done.stderr.splitlines()
    i = lines.index(head)
    assert lines[i + 1].startswith("    partition {")
    assert lines[i + 2] == "    ^" + "~" * (len(lines[i + 1]) - 5)  # a multi-line span: to the end
    assert lines[i + 3] == "note: witness: d = 0.3 lies in no subspace"
    assert f"{rel}:8:5: note: nearest subspace: near" in lines[i + 4:]
    assert f"{rel}:9:5: note: nearest subspace: far" in lines[i + 4:]


def test_cli_syntax_error_format(reactc) -> None:
    rel = "tests/diagnostics/syntax_missing_colon.react"
    done = reactc("check", rel)
    assert done.returncode == 1
    assert done.stderr.splitlines()[:3] == [
        f"{rel}:3:10: error: unexpected 'real'; expected ':'",
        "  memory x real = 0              // error: unexpected 'real'; expected ':'",
        "           ^~~~",
    ]


def test_cli_exit_codes(reactc) -> None:
    ok = reactc("check", "examples/conveyor/conveyor.react")
    assert (ok.returncode, ok.stderr) == (0, "")
    assert ok.stdout.strip() == "examples/conveyor/conveyor.react: ok (3 tasks)"
    warned = reactc("check", "tests/diagnostics/partition_empty_otherwise.react")
    assert warned.returncode == 0 and ": warning: 'otherwise' subspace rest is empty" in warned.stderr
    assert "ok (1 task" in warned.stdout and "1 warning" in warned.stdout
    both = reactc("check", "examples/conveyor/conveyor.react", "tests/diagnostics/reactions_no_steps.react")
    assert both.returncode == 1 and "reaction 'r' has no steps" in both.stderr
    missing = reactc("check", "tests/diagnostics/no_such_file.react")
    assert missing.returncode == 2
    assert missing.stderr.startswith("reactc: error: cannot read tests/diagnostics/no_such_file.react")
    assert "Traceback" not in missing.stderr
    assert reactc("check").returncode == 2          # no spec named
    assert reactc("check", "--bogus", "x.react").returncode == 2
    assert reactc().returncode == 2                 # no command
    assert reactc("--version").returncode == 0


def test_cli_directory_is_a_usage_error(tmp_path: Path, reactc) -> None:
    done = reactc("check", str(tmp_path))
    assert done.returncode == 2 and "cannot read" in done.stderr and "Traceback" not in done.stderr


# ---- inputs that are no spec at all --------------------------------------------------

HEAD = "controller t\nperiod 10 ms\neffector m\n"          # lines 1-3
TASK = "task go { main reaction r { step { m += 1 } } }\n"


def _bad_inputs() -> dict[str, tuple[bytes, int | None, str | None]]:
    """name -> (file content, expected error line or None if accepted, message text)."""
    rng = random.Random(20240611)
    junk = bytes(rng.randrange(256) for _ in range(4000))
    junk_no_nul = bytes(rng.randrange(1, 256) for _ in range(4000))
    printable_junk = "".join(rng.choice("{}()[];:=+-*/<>!.,\"'#@$\\ \n\tabcXYZ019") for _ in range(4000))
    pad = ("// " + "x" * 96 + "\n") * (10 * 1024 * 1024 // 100)
    return {
        "empty": (b"", 1, "empty spec"),
        "only_whitespace": (b"  \n\n\t \n", 1, "empty spec"),
        "only_comments": (b"// nothing\n/* here */\n", 2, "unexpected end of file; expected 'controller'"),
        "binary_junk_with_nul": (junk, junk[: junk.index(0)].count(b"\n") + 1, "NUL bytes"),
        "binary_junk": (junk_no_nul, None, ""),
        "printable_junk": (printable_junk.encode(), None, ""),
        "nul_in_spec": ((HEAD + TASK + "const a = 1\x00\n").encode(), 5, "NUL bytes"),
        "non_utf8_name": ((HEAD + TASK).encode() + b"const \xe9t\xe9 = 1\n", 5, "not valid UTF-8"),
        "non_utf8_first_byte": (b"\xff\xfe" + (HEAD + TASK).encode(), 1, "not valid UTF-8"),
        "non_utf8_in_comment": ((HEAD + TASK).encode() + b"// caf\xe9\n", None, None),
        "latin1_letter_in_name": ((HEAD + TASK + "const caf\u00e9 = 1\n").encode(), 5,
                                  "unexpected character"),
        "ten_megabytes_of_comment": ((HEAD + TASK + pad).encode(), None, None),
        "ten_megabyte_line": ((HEAD + "const a = " + "x" * (10 * 1024 * 1024) + "y +\n").encode(),
                              None, ""),
        "parentheses_10000_deep": ((HEAD + "const a = " + "(" * 10000 + "1" + ")" * 10000 + "\n"
                                    + TASK).encode(), None, None),
        "parentheses_10000_unclosed": ((HEAD + "const a = " + "(" * 10000 + "1\n" + TASK).encode(),
                                       None, ""),
        "minus_10000_deep": ((HEAD + "const a = " + "-" * 10000 + "1\n" + TASK).encode(), 4,
                             "nested too deeply"),
        "not_10000_deep": ((HEAD + "virtual a = " + "not " * 10000 + "true\n" + TASK).encode(), 4,
                           "nested too deeply"),
        # a left-deep sum 20 times deeper than Python's recursion limit: a pass that recursed
        # over it before the depth check would raise
        "sum_of_20000_terms": ((HEAD + "const a = " + " + ".join(["1"] * 20_000) + "\n" + TASK).encode(),
                               4, "nested too deeply"),
        "if_chain_5000": ((HEAD + "const a = " + "if true then 1 else " * 5000 + "0\n" + TASK).encode(),
                          4, "nested too deeply"),
    }


BAD = _bad_inputs()


@pytest.mark.parametrize("name", list(BAD))
def test_bad_input_gives_a_located_error(name: str, tmp_path: Path) -> None:
    content, line, text = BAD[name]
    path = tmp_path / f"{name}.react"
    path.write_bytes(content)
    fe = front_end(str(path))   # must not raise
    source, diags, model = fe.source, fe.diags, fe.model
    rendered = render_all(source, diags)
    assert_spans_inside(source, diags)
    assert_words_not_tokens(diags)
    if text is None:
        assert not diags.items and model is not None, rendered[:2000]
        return
    assert diags.errors and model is None, f"{name} was accepted"
    if line is not None:
        first = min(diags.errors, key=lambda d: (d.span.line, d.span.col))
        assert first.span.line == line and text in first.message, rendered[:2000]


@pytest.mark.parametrize("name", ["ten_megabyte_line", "minus_10000_deep"])
def test_rendered_report_of_a_long_line_stays_short(name: str, tmp_path: Path) -> None:
    """render() cuts a long source line to 200 characters; the caret line under it must
    be cut too, or one error prints megabytes of '~'."""
    path = tmp_path / f"{name}.react"
    path.write_bytes(BAD[name][0])
    fe = front_end(str(path))
    source, diags, _ = fe.source, fe.diags, fe.model
    longest = max(len(s) for s in render_all(source, diags).split("\n"))
    assert longest <= 300, f"a rendered line of {longest} characters"


def _partition_with_sum(n: int, real: bool) -> str:
    s = " + ".join(["x"] * n)
    ty = "real" if real else "int [0 .. 3]"
    return (f"controller t\nperiod 10 ms\neffector m\nreceptor x : {ty}\n"
            f"task go {{\n  partition {{\n    A: {s} < 1 -> continue\n    B: otherwise -> fix\n  }}\n"
            f"  main reaction r {{ step {{ m += 1 }} }}\n"
            f"  reaction fix {{ step {{ m = {s} }} }}\n}}\n")


@pytest.mark.parametrize("real", [False, True], ids=["enumerated", "z3"])
@pytest.mark.parametrize("n", [60, 99, 150, 250, 400])
def test_long_predicates_are_checked_or_refused_where_they_stand(n: int, real: bool, tmp_path: Path) -> None:
    """Found by this suite: a 250-term sum in a predicate raised SyntaxError, 400 terms
    RecursionError. Now up to the depth limit it is checked; beyond, a located error."""
    path = tmp_path / "long.react"
    path.write_text(_partition_with_sum(n, real))
    fe = front_end(str(path))
    source, diags, model = fe.source, fe.diags, fe.model
    if n < 100:
        assert not diags.items and model is not None, render_all(source, diags)
    else:
        assert [d.span.line for d in diags.errors] == [7], render_all(source, diags)
        assert "nested too deeply" in diags.errors[0].message
        assert diags.errors[0].span.col == 8


def _open_braces_walk(text: str, end: int) -> list[int]:
    """The open braces by a walk over every character, skipping what _SKIPPED matches."""
    from reactc.syntax_errors import _SKIPPED

    skip = {m.start(): m.end() for m in _SKIPPED.finditer(text, 0, end)}
    stack: list[int] = []
    i = 0
    while i < end:
        if i in skip:
            i = skip[i]
            continue
        if text[i] == "{":
            stack.append(i)
        elif text[i] == "}" and stack:
            stack.pop()
        i += 1
    return stack


@given(st.text(alphabet='{}"/*\\\n a', max_size=60), st.integers(0, 60))
def test_open_braces_skip_comments_and_strings_as_a_walk_does(text: str, end: int) -> None:
    from reactc.syntax_errors import _open_braces

    end = min(end, len(text))
    assert _open_braces(text, end) == _open_braces_walk(text, end)

