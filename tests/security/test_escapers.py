"""Each escaping function of reactc.cnames, on arbitrary text: its output dropped into a
minimal C file (a string literal, a char array, a comment) compiles under the strictest
flags with gcc and clang, and into a Makefile (a comment, a variable) runs with make
without executing anything; and the text comes back where it is shown."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from reactc.cnames import (BIDI, C_STRING_MAX, _utf8, c_char_array, c_comment, c_string,
                           fits_one_literal, make_comment, make_value)
from reactc.facts import strict_cflags

STRICT = [*strict_cflags(), "-Woverlength-strings"]
COMPILERS = [cc for cc in ("gcc", "clang") if shutil.which(cc)]
SETTINGS = settings(max_examples=25, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])

# Any code point, lone surrogates included, and bytes as os.fsdecode gives them (a path).
any_char = st.characters(blacklist_categories=())
from_bytes = st.binary(max_size=40).map(lambda b: b.decode("utf-8", errors="surrogateescape"))
tricky = st.sampled_from(["*/", "/*", "\\", "??/", "??=", "\0", "\n", "\r\n", '"', "'", "?",
                          "$(shell touch PWNED)", "\n$(shell touch PWNED)\nall:\n\ttouch PWNED",
                          "#", "\\#", "$$", "%", ";", "\t", "\u2028", "\x85", "\x7f", "\x1b[31m",
                          *sorted(BIDI), "\ud800", "\udcff", "\ufeff", "\\\n"])
pieces = st.one_of(st.text(any_char, max_size=12), from_bytes, tricky)
texts = st.lists(pieces, max_size=8).map("".join)
batches = st.lists(texts, min_size=1, max_size=12)

SPECIAL = ["x */ int evil; /*", "a\nint evil;", "end \\", "end ??/", "\0nul", "\u202eevil\u202c",
           "\u2066isolate\u2069", "a" * (C_STRING_MAX + 10), "é" * 3000, "?" * 5000]


def compile_c(src: str, tmp: Path, cc: str, run: bool = False) -> bytes:
    c = tmp / "t.c"
    c.write_text(src, encoding="ascii")  # the escapers write ASCII only into C
    exe = tmp / "t"
    done = subprocess.run([cc, *STRICT, str(c), "-o", str(exe)], capture_output=True, text=True)
    assert done.returncode == 0 and done.stderr == "", done.stderr[:3000]
    return subprocess.run([str(exe)], capture_output=True, check=True).stdout if run else b""


def printing_program(inits: list[str]) -> str:
    """A program that prints each array's bytes (but the final NUL) in hex, one per line."""
    decls = "".join(f"static const char s{i}[] = {x};\n" for i, x in enumerate(inits))
    calls = "".join(f"    dump(s{i}, sizeof s{i} - 1);\n" for i in range(len(inits)))
    return ("#include <stdio.h>\n" + decls +
            "static void dump(const char *p, size_t n)\n{\n    size_t i;\n"
            "    for (i = 0; i < n; i++)\n        printf(\"%02x\", (unsigned)(unsigned char)p[i]);\n"
            "    printf(\"\\n\");\n}\n\nint main(void)\n{\n" + calls + "    return 0;\n}\n")


def check_c_string(batch: list[str], tmp: Path) -> None:
    """Short texts as literals, long ones as char arrays, as lower.c_text chooses."""
    inits = [c_string(t) if fits_one_literal(t) else c_char_array(t) for t in batch]
    inits += [c_char_array(t) for t in batch]
    want = [_utf8(t).hex() for t in batch] * 2
    for cc in COMPILERS:
        out = compile_c(printing_program(inits), tmp, cc, run=True)
        assert out.decode().split("\n")[:-1] == want


@pytest.mark.skipif(not COMPILERS, reason="no C compiler")
@SETTINGS
@given(batch=batches)
@example(batch=SPECIAL)
def test_c_string_compiles_and_round_trips(batch: list[str], tmp_path: Path) -> None:
    check_c_string(batch, tmp_path)


def test_c_string_is_ascii_and_one_line() -> None:
    for t in SPECIAL:
        s = c_string(t)
        assert s.isascii() and "\n" not in s and "??" not in s
    assert _utf8("\udcff") == b"\xff"  # a byte os.fsdecode made a surrogate is that byte
    assert not fits_one_literal("a" * (C_STRING_MAX + 1)) and fits_one_literal("a" * C_STRING_MAX)


def comment_program(batch: list[str]) -> str:
    """Each comment on its own line, then a declaration the main function needs: a comment
    that ended early or swallowed the next line breaks the build."""
    lines = [f"/* {c_comment(t)} */\nstatic const int a{i} = 1; /* {c_comment(t)}*/\n"
             for i, t in enumerate(batch)]
    total = " + ".join(f"a{i}" for i in range(len(batch)))
    return "".join(lines) + f"int main(void)\n{{\n    return {total} == {len(batch)} ? 0 : 1;\n}}\n"


def shown(t: str) -> bool:
    """Text a comment shows unchanged: nothing it must escape or replace."""
    return (len(t) <= 160 and not any(s in t for s in ("*/", "/*", "\\", "??"))
            and all(c.isprintable() and c not in BIDI for c in t))


@pytest.mark.skipif(not COMPILERS, reason="no C compiler")
@SETTINGS
@given(batch=batches)
@example(batch=SPECIAL)
def test_c_comment_compiles_and_stays_one_comment(batch: list[str], tmp_path: Path) -> None:
    src = comment_program(batch)
    for cc in COMPILERS:
        c = tmp_path / "t.c"
        c.write_text(src, encoding="utf-8")
        done = subprocess.run([cc, *STRICT, str(c), "-o", str(tmp_path / "t")], capture_output=True, text=True)
        assert done.returncode == 0 and done.stderr == "", done.stderr[:3000]
        assert subprocess.run([str(tmp_path / "t")]).returncode == 0
    for t in batch:
        out = c_comment(t)
        assert "\n" not in out and "*/" not in out and "/*" not in out and not out.endswith("\\")
        if shown(t):
            assert out == " ".join(t.split())


@given(t=texts)
def test_c_comment_shows_plain_text(t: str) -> None:
    plain = "".join(c for c in t if c.isprintable() and c not in BIDI and c not in "*/\\?")[:160]
    assert c_comment(plain) == " ".join(plain.split())


def run_make(makefile: str, tmp: Path) -> str:
    d = tmp / "mk"
    if d.exists():
        shutil.rmtree(d)
    d.mkdir()
    (d / "Makefile").write_text(makefile, encoding="utf-8")
    done = subprocess.run(["make", "-s", "--no-print-directory", "-C", str(d), "-R", "-r"],
                          capture_output=True, text=True)
    assert sorted(p.name for p in d.iterdir()) == ["Makefile"], "make created a file"
    assert done.returncode == 0 and done.stderr == "", done.stderr
    return done.stdout


@SETTINGS
@given(batch=batches)
@example(batch=SPECIAL[:7] + ["$(shell touch PWNED)", "x\n$(shell touch PWNED)", "x\nall:\n\ttouch PWNED",
                              "/opt/x;touch PWNED", "`touch PWNED`", "/usr/lib/reactc-0.1/runtime", "/tmp/ü/a@b+c"])
def test_make_comment_and_value(batch: list[str], tmp_path: Path) -> None:
    """A comment line never becomes more than a comment; a variable holds its value exactly
    (or make_value refuses it), in make and in a recipe's shell, and runs nothing."""
    lines, values = [], []
    for i, t in enumerate(batch):
        lines.append(f"# from {make_comment(t)}\n")
        try:
            v = make_value(t)
        except ValueError:
            continue
        lines.append(f"V{i} ?= {v}\n")
        values.append(i)
    recipe = "".join(f"\t@printf '[%s]\\n' $(V{i})\n" for i in values) or "\t@:\n"
    body = "".join(lines) + ".PHONY: all\nall:\n" + recipe + "".join(f"$(info [$(V{i})])\n" for i in values)
    out = run_make(body, tmp_path)
    shown = [f"[{batch[i]}]" for i in values]
    assert out.split("\n")[:-1] == shown + shown  # as make reads it, then as the shell does
    for t in batch:
        assert "\n" not in make_comment(t) and not make_comment(t).endswith("\\")
