"""Golden tests of the emitted C: tests/golden/<case>/spec.react compiles to exactly the
<name>.h and <name>.c beside it. `pytest --update-golden` rewrites them for review.

Each case is compiled with the case directory as the working directory and SPEC =
`spec.react`, so the #line directives name `spec.react` and the files are the same on
every machine."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from reactc.compilation import Compilation, Options

ROOT = Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "tests" / "golden"
CASES = sorted(p.name for p in GOLDEN.iterdir() if (p / "spec.react").is_file())


def compile_case(case: str, out: Path, monkeypatch: pytest.MonkeyPatch, line: bool = True) -> dict[str, bytes]:
    """Compile tests/golden/<case>/spec.react into out; every written file, by name."""
    with monkeypatch.context() as m:
        m.chdir(GOLDEN / case)
        comp = Compilation.of("spec.react", Options(line_directives=line), report=False)
        assert comp.ok
        comp.write(out)
    return {p.name: p.read_bytes() for p in sorted(out.iterdir())}


def controller_files(files: dict[str, bytes]) -> dict[str, bytes]:
    """The controller's own .h and .c (not main.c, not the Makefile)."""
    return {n: b for n, b in files.items() if n.endswith((".h", ".c")) and n != "main.c"}


def test_at_least_eight_cases() -> None:
    assert len(CASES) >= 8, CASES


@pytest.mark.parametrize("case", CASES)
def test_golden(case: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, update_golden: bool) -> None:
    got = controller_files(compile_case(case, tmp_path / "out", monkeypatch))
    assert len(got) == 2, sorted(got)
    case_dir = GOLDEN / case
    if update_golden:
        for stale in case_dir.glob("*.[ch]"):
            if stale.name not in got:
                stale.unlink()
        for name, data in got.items():
            (case_dir / name).write_bytes(data)
        return
    expected = {p.name: p.read_bytes() for p in case_dir.glob("*.[ch]")}
    assert sorted(expected) == sorted(got), "golden files missing: run pytest --update-golden"
    for name, data in got.items():
        if data != expected[name]:
            exp_lines = expected[name].decode().split("\n")
            got_lines = data.decode().split("\n")
            first = next((i for i, (a, b) in enumerate(zip(exp_lines, got_lines)) if a != b),
                         min(len(exp_lines), len(got_lines)))
            pytest.fail(f"{case}/{name} differs from line {first + 1}:\n"
                        f"  expected: {exp_lines[first] if first < len(exp_lines) else '<EOF>'}\n"
                        f"  got:      {got_lines[first] if first < len(got_lines) else '<EOF>'}\n"
                        "review and run pytest --update-golden if intended")


@pytest.mark.parametrize("case", CASES)
def test_reproducible(case: str, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Compiling twice gives the same bytes for every file, and nothing carries a time."""
    first = compile_case(case, tmp_path / "a", monkeypatch)
    second = compile_case(case, tmp_path / "b", monkeypatch)
    assert first == second
    assert sorted(first) == sorted(["Makefile", "main.c"] + list(controller_files(first)))
    stamp = re.compile(rb"\b(19|20)\d\d-\d\d-\d\d\b|\b\d\d:\d\d:\d\d\b|"
                       rb"\b(Mon|Tue|Wed|Thu|Fri|Sat|Sun)\b|\b(Jan|Feb|Mar|Apr|May|Jun|Jul|Aug|Sep|Oct|Nov|Dec) ")
    for name, data in first.items():
        assert not stamp.search(data), f"{name} looks timestamped: {stamp.search(data)}"


def test_golden_conveyor_is_the_example() -> None:
    assert (GOLDEN / "conveyor" / "spec.react").read_bytes() == \
        (ROOT / "examples" / "conveyor" / "conveyor.react").read_bytes()


def _golden_c(case: str) -> str:
    (c_file,) = [p for p in (GOLDEN / case).glob("*.c")]
    return c_file.read_text()


def test_cases_cover_the_three_classifiers() -> None:
    """The bits partition is a switch, the real intervals a tree, the mixed one a chain."""
    sw = _golden_c("bits_switch")
    assert re.search(r"switch \(s->v\.v\) \{\n    case 0:\n        return RC_S0_idle;", sw)
    tree = _golden_c("real_tree")
    assert re.search(r"if \(s->r\.dist < 1\.0\) \{\n        if \(s->r\.dist < 0\.25\) \{", tree)
    chain = _golden_c("mixed_chain")
    assert "return RC_S0_burn; /* otherwise */" in chain
    assert "rc_halt(s, GUARD_HALT_ERROR, 1);" in chain
    assert 'case 1:\n        return "thermometer failed";' in chain


def test_line_directives_name_the_spec_as_given() -> None:
    c = _golden_c("conveyor")
    assert '#line 54 "spec.react"\n        s->e.conveyor += s->p.w * RC_DT;' in c
    assert '#line 1 "' not in c or '#line 1 "spec.react"' in c
    for case in CASES:
        for m in re.finditer(r'#line \d+ "([^"]*)"', _golden_c(case)):
            assert m.group(1) in ("spec.react", next((GOLDEN / case).glob("*.c")).name)


def test_names_and_text_survive() -> None:
    """Keywords, macros and runtime symbols are mangled; hostile text is escaped."""
    c = _golden_c("names_text")
    h = (GOLDEN / "names_text" / "rt_.h").read_text()
    assert "rt__status rt__step(rt__state *s, const rt__inputs *in," in h
    for field in ("int_", "double_", "s_", "time__", "K_tol", "RC_K_tol_", "RC_DT_", "INT64_MIN_", "in_",
                  "main__", "char_"):
        assert re.search(rf"\b{field};", h), field
    assert "s->m.K_tol = (double)RC_K_tol;" in c and "s->m.RC_DT_ = RC_DT;" in c
    assert "s->m.RC_K_tol_ = (double)RC_K_tol;" in c
    # two reactions whose task_reaction names would collide get distinct functions
    assert "static bool rc_r0_b_c(" in c and "static bool rc_r2_b_c(" in c
    assert ('"*/ \\"quoted\\" \\\\ back \\?\\?= slash \\?\\?/ na\\303\\257ve \\342\\234\\223"') in c
    assert '"tab\\011and \\?\\?( \\?\\?) \\?\\?< \\?\\?> \\?\\?\' \\?\\?! \\?\\?- end"' in c
    # every comment closes where it should: no spec text ends one early
    for comment in re.findall(r"/\*.*?\*/", c, flags=re.S):
        assert "/*" not in comment[2:]
    assert "??/\n" not in c
